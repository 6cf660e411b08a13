"""The limits of an inspected run (``profeta run --inspect --max-cycles N --until T --timeout S``).

A run under the inspector is paused and resumed; its limits hold for the
whole run: each ``run()`` gets what is left of them.
"""

from __future__ import annotations

from typing import Any

__all__ = ["RunLimits"]


class RunLimits:
    """``max_cycles`` (cycles of an engine, rounds of a System), ``until`` (the clock's time) and
    ``wall_timeout`` (seconds of running, pauses left out), counted over the whole run."""

    def __init__(self, limits: dict | None, clock: Any):
        self.limits = {k: v for k, v in (limits or {}).items() if v is not None}
        self.clock = clock
        self.ran_s = 0.0  # seconds the run has run so far (the run thread adds each stretch)

    def left(self, cycles_run: int, running_for: float = 0.0) -> dict | str:
        """What is left after ``cycles_run`` cycles and ``running_for`` seconds of the current stretch, as
        ``run()``'s keywords; the outcome (``"cycle_limit"``, ``"time_limit"``) when a limit is reached."""
        out: dict = {}
        lim = self.limits
        if "until" in lim:
            if self.clock.now() >= lim["until"]:
                return "time_limit"
            out["until"] = lim["until"]
        if "max_cycles" in lim:
            if cycles_run >= lim["max_cycles"]:
                return "cycle_limit"
            out["max_cycles"] = lim["max_cycles"] - cycles_run
        if "wall_timeout" in lim:
            ran = self.ran_s + running_for
            if ran >= lim["wall_timeout"]:
                return "time_limit"
            out["wall_timeout"] = lim["wall_timeout"] - ran
        return out
