"""``profeta compile``: the Python code a program's plans are compiled to (docs/compile.md)."""

from __future__ import annotations

import argparse
import sys

from .commands import EXIT_LOAD, EXIT_OK, command
from .load import IMPORT_HELP, load_program

__all__ = ["cmd_compile"]


def _configure_compile(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE.pfa", help="the program")
    p.add_argument("--show", action="store_true", help="print the Python code each plan is compiled to, and the event path")
    p.add_argument("--import", dest="run_imports", action="store_true", help=IMPORT_HELP)


@command("compile", "compile a .pfa program's plans to Python (--show prints the code; docs/compile.md)", _configure_compile)
def cmd_compile(args: argparse.Namespace) -> int:
    from ..engine.codegen import compile_program
    from ..engine.codegen.evpath import event_paths_text
    from ..engine.plans import PlanLibrary

    program = load_program(args.file, "{path}: not compiled: {errors}", warnings=False, run_imports=args.run_imports)
    if program is None:
        return EXIT_LOAD
    text, summary = compile_program(program)
    if args.show:
        sys.stdout.write(text)
        library = PlanLibrary()  # the event path is made from the compiled plans, as an engine's run() makes it
        for plan in program.plans:
            library.add(plan)
        sys.stdout.write("\n" + event_paths_text(library))
    sys.stdout.write(summary + "\n")
    return EXIT_OK
