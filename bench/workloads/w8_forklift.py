"""W8: the default forklift scenario (``profeta run programs/forklift.pfa``) on virtual time.

Compiled, loaded and run in-process as ``profeta run`` does; the world's log
goes to a null stream. Reports wall time (compile + run, and run alone),
cycles and cycles per second of wall time.
"""

from __future__ import annotations

import contextlib
import io
import os
from pathlib import Path

from .common import clocked, quiet

ROOT = Path(__file__).resolve().parents[2]


def ours(scenario_runs: int = 1) -> dict:
    """Run the default scenario ``scenario_runs`` times (the world is fresh each time)."""
    from profeta_lang.core.clock import VirtualClock
    from profeta_lang.engine import Engine, RunResult
    from profeta_lang.pfa import load_program

    path = ROOT / "programs" / "forklift.pfa"
    os.environ.pop("PROFETA_SCENARIO", None)
    total = run_total = 0.0
    cycles = 0
    for _ in range(scenario_runs):
        _reset_world()
        with contextlib.redirect_stdout(io.StringIO()) as out:
            compile_s, program = clocked(lambda: load_program(str(path)))
            engine = Engine(VirtualClock(), reporter=quiet)
            engine.load(program)
            run_s, outcome = clocked(lambda: engine.run(wall_timeout=120))
        if outcome is not RunResult.HALTED or engine.exit_status != 0:
            raise AssertionError(f"the forklift run ended {outcome} with status {engine.exit_status}:\n{out.getvalue()[-2000:]}")
        total += compile_s + run_s
        run_total += run_s
        cycles += engine.cycle
    return {
        "seconds": total / scenario_runs,
        "run_s": run_total / scenario_runs,
        "cycles": cycles // scenario_runs,
        "cycles_per_s": cycles / run_total,
        "virtual_s": engine.clock.now(),
    }


def _reset_world() -> None:
    """Forget the world of an earlier run so that the next one starts fresh."""
    import sys

    bindings = sys.modules.get("warehouse.bindings")
    if bindings is not None:
        bindings.reset_world()
