"""``profeta check``: the findings of .pfa and .asl files (or folders of them), as text, in colour or as JSON."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from ..core.errors import Diagnostic, Severity
from ..core.report import render
from .commands import EXIT_FINDINGS, EXIT_OK, EXIT_USAGE, command
from .load import IMPORT_HELP, given_sources
from .output import count, diag_json, plural, render_coloured, stderr

__all__ = ["cmd_check"]


def _configure_check(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="FILE", help=".pfa or .asl files (or folders of them) to check")
    p.add_argument("--format", choices=("text", "json"), default="text", help="output format (default: text)")
    p.add_argument("--werror", action="store_true", help="treat warnings as errors (exit 1)")
    p.add_argument("--no-warnings", action="store_true", help="report errors only")
    p.add_argument("--import", dest="run_imports", action="store_true", help=IMPORT_HELP)
    p.add_argument("--ros-graph", action="store_true",
                   help="also compare the types of the `ros2` lines with a running ROS 2 graph (needs the ros2 extra)")
    p.add_argument("--ros-graph-wait", type=float, default=3.0, metavar="SECONDS",
                   help="at most how long --ros-graph waits for the graph to show the lines' names (default: 3)")
    p.add_argument("--color", choices=("auto", "always", "never"), default="auto",
                   help="colour the text output (default: when writing to a terminal)")


def _seen_key(d: Diagnostic) -> tuple:
    """What makes two findings the same one: the same words at the same place of the same file."""
    s = d.span
    where = (str(Path(s.file).resolve()), s.line, s.column) if s is not None else None
    return d.severity, d.message, where, d.code


@command("check", "find mistakes in .pfa and .asl files without running them", _configure_check)
def cmd_check(args: argparse.Namespace) -> int:
    """Report the findings of each file; a file another includes is checked through it (:mod:`profeta_lang.pfa.compile.fragment`)."""
    from ..pfa.compile.fragment import check_file

    everything: list[Diagnostic] = []
    reported: set[tuple] = set()
    through: dict[str, str] = {}
    files: list[str] = []
    for path in args.files:
        if Path(path).is_dir():
            files.extend(str(p) for p in sorted([*Path(path).rglob("*.pfa"), *Path(path).rglob("*.asl")]))
        else:
            files.append(path)
    for path in files:
        if not Path(path).is_file():
            everything.append(Diagnostic(Severity.ERROR, f"no such file: {path}", None, None, "io"))
            continue
        if Path(path).suffix == ".asl":  # Jason's AgentSpeak (docs/jason.md)
            from ..asl.check import check_asl

            for d in check_asl(path):
                seen = _seen_key(d)
                if seen not in reported:
                    reported.add(seen)
                    everything.append(d)
            continue
        checked = check_file(path, run_imports=args.run_imports, overrides=given_sources())
        if checked.includer is not None:
            through[path] = checked.includer
            stderr(f"profeta: {path}: checked as included by {checked.includer}")
        for d in checked.diagnostics:
            seen = _seen_key(d)
            if seen not in reported:  # a finding in an included file, found again when that file is checked
                reported.add(seen)
                everything.append(d)
    if args.ros_graph:
        found = _against_graph(files, args.ros_graph_wait)
        if found is None:
            return EXIT_USAGE
        everything.extend(found)
    if args.no_warnings:
        everything = [d for d in everything if d.severity is Severity.ERROR]
    errors, warnings = count(everything)
    if args.format == "json":
        payload = {
            "files": files,
            "included_by": through,
            "diagnostics": [diag_json(d) for d in everything],
            "errors": errors,
            "warnings": warnings,
        }
        sys.stdout.write(json.dumps(payload, indent=2) + "\n")
    else:
        colour = args.color == "always" or (args.color == "auto" and sys.stdout.isatty() and "NO_COLOR" not in os.environ)
        show = render_coloured if colour else render
        for d in everything:
            sys.stdout.write(show(d) + "\n")
        if everything:
            sys.stdout.write(f"{plural(errors, 'error')}, {plural(warnings, 'warning')}\n")
    sys.stdout.flush()
    if errors or (args.werror and warnings):
        return EXIT_FINDINGS
    return EXIT_OK


def _against_graph(files: list[str], wait: float) -> list[Diagnostic] | None:
    """``--ros-graph``: the ``ros2`` lines of the ``.pfa`` files against the running graph; None when it cannot run."""
    from ..pfa import parse
    from ..pfa.analysis.ros2hints import _ros_missing
    from ..pfa.syntax import tree as S

    if not (wait > 0):
        stderr(f"profeta: --ros-graph-wait is a number of seconds above 0, not {wait:g}")
        return None
    if _ros_missing():
        stderr('profeta: --ros-graph needs ROS 2, which is not installed here: pip install ".[ros2]"')
        return None
    from ..ros2.graph import Declared, check_lines

    lines = []
    for path in files:
        if Path(path).suffix != ".pfa" or not Path(path).is_file():
            continue
        tree, _ = parse(Path(path).read_text(encoding="utf-8"), path)
        for st in tree.statements if tree is not None else ():
            if isinstance(st, S.Ros2) and st.kind != "node" and st.type_name:
                lines.append(Declared(st.kind, st.endpoint.value, st.type_name, st.type_span))
    return check_lines(lines, wait)
