"""``profeta graph x.asl`` / ``project.mas2j``: the sources read for the goal graph (:mod:`profeta_lang.views.asl_graph`)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..core.errors import ProfetaSyntaxError, Severity
from ..core.report import render
from .output import count, plural, stderr

__all__ = ["goal_graphs"]


def goal_graphs(path: str) -> list | None:
    """One goal graph per source of ``path`` (a ``.mas2j``: each agent's source once); None when it does not load (said)."""
    from ..asl import parse_file, parse_mas2j, parse_term
    from ..views.asl_graph import goal_graph

    if not Path(path).is_file():
        stderr(f"profeta: no such file: {path}")
        return None
    diagnostics: list = []
    sources: list[tuple[str, Any, tuple]] = []
    if Path(path).suffix == ".mas2j":
        result = parse_mas2j(path)
        diagnostics.extend(result.diagnostics)
        project = result.project
        seen: dict[str, int] = {}
        for spec in project.agents if project is not None else ():
            parsed = parse_file(spec.source, project.source_path)
            diagnostics.extend(parsed.diagnostics)
            if parsed.program is None:
                continue
            goals: tuple = ()
            if spec.goals.strip():
                try:
                    value = parse_term("[" + spec.goals + "]", f"{spec.name}'s goals")
                    goals = tuple(value) if type(value) is tuple else (value,)
                except ProfetaSyntaxError:
                    pass  # said by `profeta check`/`run`; the graph shows the file's own goals
            if spec.source in seen and not goals:
                continue  # the same source again: one graph for it
            seen[spec.source] = len(sources)
            sources.append((f"{spec.name} ({Path(spec.source).name})", parsed.program, goals))
    else:
        parsed = parse_file(path)
        diagnostics.extend(parsed.diagnostics)
        if parsed.program is not None:
            sources.append((Path(path).name, parsed.program, ()))
    errors, _ = count(diagnostics)
    if errors:
        for d in diagnostics:
            if d.severity is Severity.ERROR:
                stderr(render(d))
        stderr(f"profeta: {path}: no diagram: {plural(errors, 'error')}")
        return None
    return [goal_graph(name, program, goals) for name, program, goals in sources]
