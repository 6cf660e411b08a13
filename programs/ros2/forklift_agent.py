"""Program 1 of the PROFETA paper, unchanged, driving the warehouse node over ROS 2.

    python programs/ros2/forklift_agent.py [profeta run options]
    python programs/ros2/forklift_agent.py check      # (or graph): the same program, through profeta check

It reads ``programs/forklift.pfa`` and runs its plans as they are written
there; only the lines that plug the in-process world in (``from warehouse
import *`` and the ``sensor`` lines) are swapped for ``include
"ros2/forklift_ros2.pfa"``, the ROS 2 bindings, and ``include
"ros2/forklift_stop.pfa"``, the stop plan (R37), on the same line numbers.
Then it is ``profeta run`` (Ctrl-C, SIGTERM, ``--timeout``, ``--trace`` work
as usual) on ``programs/forklift.pfa`` with the swapped text in place of the
file's (``profeta_lang.cli.main(sources=...)``): no copy is written, and
every report (errors, warnings, traces, ``check``) names
``programs/forklift.pfa`` at the line the plan has there.
"""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
PROGRAM = HERE.parent / "forklift.pfa"
INCLUDE = f'include "{HERE.name}/forklift_ros2.pfa"'  # from programs/, where forklift.pfa is

#: The stop plan (R37): in the first `sensor` line's place, so that Program 1's plans stay as written.
STOP = f'include "{HERE.name}/forklift_stop.pfa"'

_SWAPS = [
    (re.compile(r"^from warehouse import \*\s*$"), INCLUDE),
    (re.compile(r"^sensor \w+\(\)\s*$"), ""),
]


def ros_program(text: str) -> str:
    """Program 1 with its world swapped for the ROS 2 bindings; plans untouched, lines kept in place."""
    out, swapped = [], 0
    for line in text.splitlines():
        for pattern, replacement in _SWAPS:
            if pattern.match(line):
                if replacement == "" and STOP not in out:
                    replacement = STOP
                line, swapped = replacement, swapped + 1
                break
        out.append(line)
    if INCLUDE not in out:
        raise SystemExit(f"{PROGRAM}: its `from warehouse import *` line is gone; cannot plug ROS 2 in")
    return "\n".join(out) + "\n"


def main(argv: list[str]) -> int:
    from profeta_lang.cli import main as profeta

    command = argv[0] if argv and argv[0] in ("check", "graph") else "run"
    options = argv[1:] if command != "run" else argv
    path = os.path.relpath(PROGRAM) if PROGRAM.is_relative_to(Path.cwd()) else str(PROGRAM)
    return profeta([command, path, *options], sources={path: ros_program(PROGRAM.read_text())})


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
