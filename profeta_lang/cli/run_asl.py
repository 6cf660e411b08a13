"""``profeta run agent.asl`` and ``profeta run project.mas2j``: Jason's AgentSpeak on this project's engine.

One ``.asl`` file is one agent, named by its file's stem (or ``NAME=file.asl``);
several make a system; a ``.mas2j`` project starts the agents it lists. The
run ends at ``.stopMAS``, when nothing is left to do or wait for, at a cycle
limit (``--max-cycles``), a time (``--until``), a wall-clock limit
(``--timeout``, exit status 124 as for a ``.pfa`` program) or on Ctrl-C.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..core.errors import Severity
from ..core.report import render
from .commands import EXIT_INTERRUPTED, EXIT_LIMIT, EXIT_LOAD, EXIT_OK
from .output import count, plural, stderr

__all__ = ["is_asl", "run_asl", "load_asl"]

_SUFFIXES = (".asl", ".mas2j")


def is_asl(path: str) -> bool:
    """True for the files this verb hands to the Jason front end."""
    return Path(path).suffix in _SUFFIXES


def missing_file(specs: list[tuple[str | None, str]]) -> bool:
    """True (and said) when a file of ``specs`` does not exist."""
    for _, path in specs:
        if not Path(path).is_file():
            stderr(f"profeta: no such file: {path}")
            return True
    return False


def load_asl(args: argparse.Namespace, specs: list[tuple[str | None, str]], **load: object) -> object:
    """The Jason agents of ``specs`` (an AslSystem; ``load`` goes to ``load_system``: ``clock``, ``virtual``),
    their findings said; None when a file is missing or has errors."""
    from ..asl import load_system

    if missing_file(specs):
        return None
    system, diagnostics = load_system(specs, seed=getattr(args, "seed", None), **load)
    for d in diagnostics:
        if d.severity is Severity.ERROR or not args.quiet:
            stderr(render(d))
    if system is None:
        errors, _ = count(diagnostics)
        stderr(f"profeta: {specs[0][1]} not run: {plural(errors, 'error')}")
    return system


def run_asl(args: argparse.Namespace, specs: list[tuple[str | None, str]]) -> int:
    """Load and run the ``.asl`` agents or the ``.mas2j`` project of ``specs``; the exit status."""
    from .run_asl_tools import AslRunTools

    if missing_file(specs):  # (before the tools open their files)
        return EXIT_LOAD
    tools = AslRunTools.prepare(args)  # --trace, --trace-json, --record, --replay
    if tools is None:
        return EXIT_LOAD
    system = load_asl(args, specs, virtual=tools.virtual)
    if system is None:
        return EXIT_LOAD
    failed = tools.start(system, specs)
    if failed is not None:
        return failed
    try:
        # (--until-idle is how an .asl run ends anyway: when nothing is left to do or wait for)
        outcome = system.run(max_cycles=tools.max_cycles, until=tools.until,
                             wall_timeout=None if tools.recording is not None else args.timeout)
    except KeyboardInterrupt:
        return tools.finish("interrupted", EXIT_INTERRUPTED)
    except tools.stops() as exc:
        return tools.stopped(exc)
    if outcome == "timeout":  # as a .pfa run's --timeout: said, and the limit's exit status
        stderr("profeta: time limit reached before .stopMAS")
        return tools.finish(outcome, EXIT_LIMIT)
    return tools.finish(outcome, system.exit_status or EXIT_OK)
