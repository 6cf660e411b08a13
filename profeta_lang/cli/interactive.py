"""``profeta repl`` and ``profeta lsp``: the verbs that hand over to an interactive front end (a prompt, an editor)."""

from __future__ import annotations

import argparse

from .commands import command

__all__ = ["cmd_repl", "cmd_lsp"]


def _configure_repl(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE", nargs="?", default=None,
                   help="the .pfa program, .asl agent or .mas2j project to load (default: none)")
    clock = p.add_mutually_exclusive_group()
    clock.add_argument("--virtual-time", dest="virtual", action="store_true", default=None,
                       help="run on a virtual clock (the default when the program says `option virtual_time = True`, "
                            "and for .asl and .mas2j)")
    clock.add_argument("--real-time", dest="virtual", action="store_false", help="run on the real clock")
    p.add_argument("--record", metavar="FILE", default=None,
                   help="record the session's external input (for `profeta run --replay FILE`; .pfa only)")
    p.add_argument("--seed", type=int, default=None, help="the seed of an .asl agent's random numbers (.random)")


@command("repl", "explore a program (.pfa, .asl, .mas2j) interactively: beliefs, goals, plans, intentions, step by step", _configure_repl)
def cmd_repl(args: argparse.Namespace) -> int:
    from ..repl import main as repl_main

    return repl_main(args.file, virtual=args.virtual, record=args.record, seed=args.seed)


@command("lsp", "run the .pfa language server on stdio (for editors; see docs/editors.md)", lambda p: None)
def cmd_lsp(args: argparse.Namespace) -> int:
    from ..lsp import main as lsp_main

    return lsp_main()
