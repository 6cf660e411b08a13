"""``profeta check``: the findings of .pfa and .asl files (or folders of them), as text, in colour or as JSON."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from ..core.errors import Diagnostic, Severity
from ..core.report import render
from .commands import EXIT_FINDINGS, EXIT_OK, command
from .load import IMPORT_HELP, given_sources
from .output import count, diag_json, plural, render_coloured, stderr

__all__ = ["cmd_check"]


def _configure_check(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="FILE", help=".pfa or .asl files (or folders of them) to check")
    p.add_argument("--format", choices=("text", "json"), default="text", help="output format (default: text)")
    p.add_argument("--werror", action="store_true", help="treat warnings as errors (exit 1)")
    p.add_argument("--no-warnings", action="store_true", help="report errors only")
    p.add_argument("--import", dest="run_imports", action="store_true", help=IMPORT_HELP)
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
