"""A run's log and its end: log lines stamped with simulated time, the end-state check, the summary, the picture.

:class:`RunReport` is mixed into :class:`~warehouse.world.World`; it reads the
world's robot, pallets and scenario, and writes to its ``out``.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field

from .geometry import Point, distance, fmt_num
from .layout import DEPOTS, NODES, PARKING

__all__ = ["Outcome", "RunReport", "format_args"]

#: The robot is parked when this close (m) to ``p`` and still.
PARK_TOLERANCE = 0.1


@dataclass
class Outcome:
    """How a run ended."""

    ok: bool
    problems: list[str] = field(default_factory=list)

    @property
    def exit_status(self) -> int:
        return 0 if self.ok else 1


def format_args(args: tuple) -> str:
    """Arguments as the log shows them: strings quoted, numbers as Python writes them."""
    out = []
    for a in args:
        if isinstance(a, str):
            out.append(f'"{a}"')
        elif isinstance(a, float):
            out.append(repr(a + 0.0))
        else:
            out.append(repr(a))
    return ", ".join(out)


def _stamp(t_ms: int) -> str:
    return f"[{t_ms // 1000:4d}.{t_ms % 1000:03d}]"


class RunReport:
    """The log of a run, and how it ends: :meth:`check`, :meth:`finish` (summary, picture, halt)."""

    def log(self, message: str) -> None:
        """One line of the run's log, stamped with simulated time, flushed."""
        stream = self.out if self.out is not None else sys.stdout
        stream.write(f"{self.prefix}{_stamp(self.t_ms)} {message}\n")
        stream.flush()

    def _xy(self, p: Point) -> str:
        return f"({fmt_num(p.x)}, {fmt_num(p.y)})"

    def _where(self) -> str:
        p = self.motion.pose
        near = self.graph.nearest_node(p.point)
        at = near if distance(p.point, self.graph.nodes[near]) < 0.05 else None
        base = f"{self._xy(p.point)} heading {fmt_num(p.heading, 1)}"
        return f"{at} {base}" if at else base

    def check(self) -> list[str]:
        """What is wrong with the end state: each pallet at its depot, the robot parked."""
        problems = []
        for pallet in self.pallets:
            if not self.mine(pallet):
                continue  # another forklift's (a fleet)
            want = self.scenario.depot_for(pallet.type)
            if pallet.on_forks:
                where = "on the forks"
            elif pallet.station is not None:
                where = f"still at {pallet.station}"
            else:
                d = self.depot_at(pallet.position)
                where = f"at {d}" if d else f"at {self._xy(pallet.position)}"
            if want is None:
                problems.append(f"{pallet.describe()} has no depot in bring_to; it is {where}")
            elif where != f"at {want}":
                problems.append(f"{pallet.describe()} should be at {want} but is {where}")
        p = self.motion.pose.point
        if distance(p, NODES[PARKING]) > PARK_TOLERANCE or not self.motion.idle:
            problems.append(f"robot is not parked at {PARKING}: it is at {self._where()}")
        return problems

    def finish(self, failure: str | None = None) -> Outcome:
        """End the run: print the summary, draw the picture, halt the engine.

        Args:
            failure: why the program gave up (an alarm, the time limit), if it did.
        """
        if self.outcome is not None:
            return self.outcome
        problems = ([failure] if failure else []) + self.check()
        self.outcome = Outcome(not problems, problems)
        self._print_summary()
        if self.svg_path:
            # Imported here, not at the top: svg.py's XML escaping loads urllib (some 30 ms),
            # which a run that draws no picture need not pay.
            from .svg import render_svg

            with open(self.svg_path, "w", encoding="utf-8") as f:
                f.write(render_svg(self))
        sys.stderr.write(f"{self.prefix}wall time: {self._wall.now():.3f} s\n")
        sys.stderr.flush()
        if self._engine is not None:
            self._engine.halt(self.outcome.exit_status)  # profeta run exits with it
        return self.outcome

    def _print_summary(self) -> None:
        assert self.outcome is not None
        lines = [f"---- summary: scenario {self.scenario.name} ----"]
        if self.assigned is not None:
            lines.append(f"assigned to this forklift: {', '.join(sorted(self.assigned)) or 'nothing'}")
        for d in DEPOTS:
            here = [p for p in self.pallets
                    if self.mine(p) and not p.on_forks and p.station is None and self.depot_at(p.position) == d]
            names = ", ".join(f"{p.name} {p.type}" for p in here) or "-"
            lines.append(f"{d}: {len(here)} pallet{'s' if len(here) != 1 else ''} ({names})")
        left = [p.station for p in self.pallets if p.station is not None and self.mine(p)]
        lines.append(f"stations still holding pallets: {', '.join(s for s in left if s) or 'none'}")
        lines.append(f"obstacles met: {self.obstacles_met}")
        lines.append(f"distance driven: {fmt_num(self.motion.odometer)} m")
        lines.append(f"simulated time: {self.t_ms // 1000}.{self.t_ms % 1000:03d} s")
        lines.append(f"robot: {self._where()}")
        if self.outcome.ok:
            lines.append("result: OK (every pallet at its depot, robot parked)")
        else:
            lines.append("result: FAILED")
            lines.extend(f"  - {p}" for p in self.outcome.problems)
        stream = self.out if self.out is not None else sys.stdout
        stream.write("".join(f"{self.prefix}{line}\n" for line in lines))
        stream.flush()
