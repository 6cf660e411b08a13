"""``profeta graph``: a program's stage diagram, as Mermaid or Graphviz DOT."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .commands import EXIT_LOAD, EXIT_OK, EXIT_USAGE, command
from .load import IMPORT_HELP, load_program
from .output import stderr

__all__ = ["cmd_graph"]


def _configure_graph(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE.pfa", help="the program (or Jason's x.asl / project.mas2j: its goal graph)")
    p.add_argument("--format", choices=("mermaid", "dot"), default=None,
                   help="output format (default: from the -o file's extension, else mermaid)")
    p.add_argument("-o", "--output", metavar="FILE", action="append", default=None,
                   help="write to FILE instead of stdout (.dot/.gv: Graphviz DOT; anything else: Mermaid, "
                        "unless --format says); give it twice for both: -o stages.mmd -o stages.dot")
    p.add_argument("--import", dest="run_imports", action="store_true", help=IMPORT_HELP)


@command("graph", "write the stage diagram of a .pfa program, or the goal graph of .asl agents (Mermaid or Graphviz DOT)",
         _configure_graph)
def cmd_graph(args: argparse.Namespace) -> int:
    path = args.file
    if Path(path).suffix in (".asl", ".mas2j"):
        from ..views.asl_graph import to_dot, to_mermaid
        from .graph_asl import goal_graphs

        graph = goal_graphs(path)
    else:
        from ..views.graph import stage_graph, to_dot, to_mermaid

        program = load_program(path, "{path}: no diagram: {errors}", warnings=False, run_imports=args.run_imports)
        graph = stage_graph(program) if program is not None else None
    if graph is None:
        return EXIT_LOAD

    def text_for(target: str | None) -> str:
        fmt = args.format
        if fmt is None:
            fmt = "dot" if target and Path(target).suffix in (".dot", ".gv") else "mermaid"
        return to_dot(graph, Path(path).stem) if fmt == "dot" else to_mermaid(graph)

    if not args.output:
        sys.stdout.write(text_for(None))
        return EXIT_OK
    for target in args.output:
        try:
            Path(target).write_text(text_for(target), encoding="utf-8")
        except OSError as exc:
            stderr(f"profeta: cannot write {target}: {exc.strerror or exc}")
            return EXIT_USAGE
    return EXIT_OK
