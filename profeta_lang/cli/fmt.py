"""``profeta fmt``: .pfa files rewritten in canonical layout, or (``--check``) the ones that would change."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..core.errors import Severity
from ..core.report import render
from .commands import EXIT_FINDINGS, EXIT_LOAD, EXIT_OK, command
from .output import stderr

__all__ = ["cmd_fmt"]


def _configure_fmt(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="FILE", help=".pfa files to format in place")
    p.add_argument("--check", action="store_true", help="only report the files that would change (exit 1)")
    p.add_argument("--diff", action="store_true",
                   help="as --check, showing each change as a unified diff instead of the file's name")


@command("fmt", "rewrite .pfa files in canonical layout", _configure_fmt)
def cmd_fmt(args: argparse.Namespace) -> int:
    from ..pfa.syntax.fmt import format_text
    from ..pfa.syntax.source import BOM, read_source

    status = EXIT_OK
    for path in args.files:
        text, problems = read_source(path)
        errors = [d for d in problems if d.severity is Severity.ERROR]
        if text is None:
            for d in errors:
                stderr(render(d) if d.span is not None else f"profeta: {d.message}")
            stderr(f"profeta: {path} not formatted")
            status = EXIT_LOAD
            continue
        bom = BOM if Path(path).read_bytes()[:3] == BOM.encode("utf-8") else ""
        formatted, diags = format_text(text, path)
        if formatted is None:
            for d in diags:
                stderr(render(d))
            stderr(f"profeta: {path} not formatted: it does not parse")
            status = max(status, EXIT_LOAD) if status != EXIT_FINDINGS else EXIT_LOAD
            continue
        if formatted == text:
            continue
        if args.diff:
            sys.stdout.writelines(_diff(path, text, formatted))
            status = status or EXIT_FINDINGS
        elif args.check:
            sys.stdout.write(f"{path}: would be reformatted\n")
            status = status or EXIT_FINDINGS
        else:
            Path(path).write_text(bom + formatted, encoding="utf-8")  # a BOM the file had stays
            sys.stdout.write(f"{path}: reformatted\n")
    return status


def _diff(path: str, text: str, formatted: str) -> list[str]:
    """What formatting would change in ``path``, as a unified diff (every line ending in a newline)."""
    import difflib  # (only for --diff: not loaded by every command)

    lines = difflib.unified_diff(text.splitlines(keepends=True), formatted.splitlines(keepends=True),
                                 f"{path}", f"{path} (formatted)")
    # A last line without its newline would run into the next file's header.
    return [line if line.endswith("\n") else line + "\n" for line in lines]
