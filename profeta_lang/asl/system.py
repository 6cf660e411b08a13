"""A runnable system from ``.asl`` files or a ``.mas2j`` project: agents parsed, named, given their environment.

One ``.asl`` file is one agent, named by its file's stem (``NAME=file.asl``
names it); a ``.mas2j`` lists its agents (``a #3``: ``a1``, ``a2``, ``a3``, as
Jason names copies), their ``beliefs="..."`` and ``goals="..."``, and the
environment class, here a Python class (:class:`~profeta_lang.engine.asl.environment.Environment`)
named ``module.Class`` and found beside the project file.
"""

from __future__ import annotations

import importlib
import os
import sys
from pathlib import Path
from typing import Any

from ..core.clock import RealClock, VirtualClock
from ..core.errors import Diagnostic, ProfetaSyntaxError, Severity
from ..core.gcpause import gc_paused
from ..core.report import render
from ..engine.asl.environment import Environment
from ..engine.asl.intentions import PlanFailed
from ..engine.asl.mas import AslSystem
from . import parse_file, parse_mas2j, parse_plan, parse_term

__all__ = ["load_system", "attach_parsers"]


def attach_parsers(system: AslSystem) -> AslSystem:
    """Give the system what reads terms, plans and triggers at run time (``.add_plan("...")``, ``.wait("+b")``)."""
    system.parse_plan = parse_plan
    system.parse_term = parse_term
    system.parse_trigger = _parse_trigger
    return system


def _parse_trigger(text: str) -> Any:
    return parse_plan(text.strip() + " <- true").trigger


def load_system(specs: list[tuple[str | None, str]], *, virtual: bool = False, seed: int | None = None,
                out: Any = None, clock: Any = None) -> tuple[AslSystem | None, list[Diagnostic]]:
    """The system of ``specs`` (``(name or None, path)``: ``.asl`` files, or one ``.mas2j``), and the findings.

    ``clock`` is the clock to run on (a mixed system's, R32); by default a
    new one, virtual or real as ``virtual`` says.
    """
    diagnostics: list[Diagnostic] = []
    agents: list[tuple[str, Any, tuple, tuple]] = []
    environment = None
    source_path: list[str] = []
    for name, path in specs:
        if Path(path).suffix == ".mas2j":
            found, env = _project(path, diagnostics, source_path)
            agents.extend(found)
            environment = environment or env
            continue
        result = parse_file(path)
        diagnostics.extend(result.diagnostics)
        if result.program is not None:
            agents.append((name or Path(path).stem, result.program, (), ()))
    if any(d.severity is Severity.ERROR for d in diagnostics):
        return None, diagnostics
    if clock is None:
        clock = VirtualClock() if virtual else RealClock()
    system = AslSystem(clock, out=out, environment=environment, seed=seed)
    attach_parsers(system)
    # .create_agent's files: beside the project (and along its source path), or beside the agents' own files
    homes = [Path(p).resolve().parent for _, p in specs]
    paths = dict.fromkeys(prog.path for _, prog, _, _ in agents if prog.path)  # (each file once: 2,000 agents, one file)
    homes += [Path(path).resolve().parent for path in paths if Path(path).is_file()]
    system.load_agent = _agent_loader(source_path, system, list(dict.fromkeys(homes)))
    # (the collector paused while the agents are made: its full passes would look at every agent made so
    # far again and again, and find nothing to free; 10,000 agents: 5 passes, about half a second)
    with gc_paused():
        for name, program, beliefs, goals in agents:
            system.add_agent(name, program, beliefs=beliefs, goals=goals)
    return system, diagnostics


def _agent_loader(source_path: list[str], system: AslSystem, homes: list[Path]) -> Any:
    """What ``.create_agent`` reads a file with: its errors said, then the action fails.

    A relative file is looked for as Jason's source path has it (SourcePath.fixPath, the project's directory
    its root): in each of ``homes`` (the project's directory, the agents' files' directories), in each
    source directory under them and as given, and last from the current directory.
    """
    dirs = [h / d for h in homes for d in [".", *source_path] if not d.startswith("$")]
    dirs += [Path(d) for d in source_path if not d.startswith("$")]
    search = [str(d) for d in dict.fromkeys(dirs)]

    def load(path: str) -> Any:
        # (joined, not normalised: the path as written stays in code_src, as Jason's does; as given, last)
        if not Path(path).is_absolute():
            path = next((os.path.join(d, path) for d in search if os.path.isfile(os.path.join(d, path))), path)
        result = parse_file(path, search)
        if result.program is None:
            for d in result.diagnostics:
                if d.severity is Severity.ERROR:
                    system.print_line(render(d))
            raise PlanFailed("ia_failed", f"{path} has errors: the agent was not created")
        return result.program
    return load


def _project(path: str, diagnostics: list, source_path: list[str]) -> tuple[list, Any]:
    result = parse_mas2j(path)
    diagnostics.extend(result.diagnostics)
    project = result.project
    if project is None:
        return [], None
    source_path.extend(project.source_path)
    agents = []
    for spec in project.agents:
        parsed = parse_file(spec.source, project.source_path)
        diagnostics.extend(parsed.diagnostics)
        if parsed.program is None:
            continue
        beliefs = _literals(spec.beliefs, spec, "beliefs", diagnostics)
        goals = _literals(spec.goals, spec, "goals", diagnostics)
        names = [spec.name] if spec.copies == 1 else [f"{spec.name}{i}" for i in range(1, spec.copies + 1)]
        for name in names:
            agents.append((name, parsed.program, beliefs, goals))
    environment = None
    if project.environment is not None:
        environment = _environment(project, diagnostics)
    return agents, environment


def _literals(text: str, spec: Any, what: str, diagnostics: list) -> tuple:
    if not text.strip():
        return ()
    try:
        value = parse_term("[" + text + "]", f"{spec.name}'s {what}")
    except ProfetaSyntaxError as exc:
        diagnostics.append(Diagnostic(Severity.ERROR, f"the {what} of agent {spec.name}: {exc.message}", spec.span,
                                      exc.hint))
        return ()
    return tuple(value) if type(value) is tuple else (value,)


def _environment(project: Any, diagnostics: list) -> Environment | None:
    spec = project.environment
    module_name, _, class_name = spec.class_name.rpartition(".")
    where = str(Path(project.path).resolve().parent)
    if where not in sys.path:
        sys.path.insert(0, where)
    try:
        cls = getattr(importlib.import_module(module_name), class_name) if module_name else None
    except Exception as exc:  # a missing module, an error in it: said at the project's line
        diagnostics.append(Diagnostic(Severity.ERROR, f"cannot load the environment {spec.class_name}: "
                                      f"{type(exc).__name__}: {exc}", spec.span,
                                      "the environment is a Python class, `module.Class`, in a module beside the "
                                      "project file (docs/jason.md)"))
        return None
    if not (isinstance(cls, type) and issubclass(cls, Environment)):
        diagnostics.append(Diagnostic(Severity.ERROR, f"{spec.class_name} is no Environment class", spec.span,
                                      "subclass profeta_lang.asl.Environment (docs/jason.md)"))
        return None
    env = cls()
    env.init(tuple(spec.args))
    return env
