"""The ``profeta`` command's entry point: :func:`main` builds the command line from the verbs and runs one.

Verbs are registered in :data:`~.commands.COMMANDS` (name -> (help,
configure, handler)), so new ones plug in without touching the others: each
lives in a module of its own that this one imports (``check``, ``run``,
``graph``, ``compile``, ``repl`` and ``lsp``, ``fmt``, ``inspect``, ``router``). ``run --trace``,
``--trace-json``, ``--record`` and ``--replay`` are described in
``docs/trace.md``, ``repl`` in ``docs/repl.md``; the exit codes are listed in
:mod:`.commands`.
"""

from __future__ import annotations

import argparse
import sys

# Importing a verb's module registers it; the order of these imports is the order in which
# `profeta --help` lists the verbs.
from . import check, run, graph, compile, interactive, fmt, inspect, router  # noqa: F401  # isort: skip
from .commands import COMMANDS, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE
from .load import sources_given
from .output import stderr

__all__ = ["main", "build_parser"]


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("profeta_lang")
    except Exception:
        from .. import __version__

        return __version__


class _VersionAction(argparse.Action):
    """``--version``, the version looked up only when asked for: importlib.metadata costs every other
    command some 30 ms and 4.5 MB of memory (W3a's peak is measured against Jason's, issue 24)."""

    def __init__(self, option_strings: list[str], dest: str = argparse.SUPPRESS, **kwargs: object) -> None:
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS,
                         help="show the version and exit")

    def __call__(self, parser: argparse.ArgumentParser, namespace: object, values: object,
                 option_string: str | None = None) -> None:
        sys.stdout.write(f"profeta {_version()}\n")  # on stdout, as argparse's own version action writes it
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="profeta",
        description="PROFETA: BDI programs for robots. Run, check and format .pfa plan files.",
    )
    parser.add_argument("--version", action=_VersionAction)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (help_text, configure, _handler) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        configure(p)
    return parser


def main(argv: list[str] | None = None, *, sources: dict[str, str] | None = None) -> int:
    """Entry point of the ``profeta`` console script; returns the exit code.

    ``sources`` (for programs that call the CLI, not a flag) maps ``.pfa``
    paths to the text to use instead of those files' content, for every
    command: the reports name the real file, and its includes resolve from
    its folder. ``programs/ros2/forklift_agent.py`` runs ``forklift.pfa``
    with a few lines swapped so.
    """
    with sources_given(sources):
        return _main(argv)


def _main(argv: list[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code) if isinstance(exc.code, int) else EXIT_USAGE
    if not args.command:
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    handler = COMMANDS[args.command][2]
    try:
        return handler(args)
    except KeyboardInterrupt:
        stderr("profeta: interrupted")
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return EXIT_OK


def _entry() -> None:  # pragma: no cover - console script shim
    sys.exit(main())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
