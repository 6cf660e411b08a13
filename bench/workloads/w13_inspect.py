"""W13: the default forklift scenario (as W8) with the inspector attached and its page open, on virtual time.

The run goes unpaced (``speed=0``) while a client reads what the page reads,
the overview and the agent's state, ten times a second over HTTP, as the page
does while it follows a run. Reports the run's wall time beside the same run
without an inspector (W8's), the fastest of three each, their ratio and the peak memory; the inspector
holds the last ``buffer`` cycles, so the memory stays bounded whatever the
run's length.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import threading
import time
import urllib.request
from pathlib import Path

from .common import clocked, quiet
from .w8_forklift import _reset_world

ROOT = Path(__file__).resolve().parents[2]


def ours(runs: int = 3, buffer: int = 1000) -> dict:
    """The forklift without and with the inspector (its page polled), ``runs`` times each, alternated; the
    fastest of each (a shared host's noise is larger than the difference measured)."""
    from profeta_lang.core.clock import VirtualClock
    from profeta_lang.engine import Engine, RunResult
    from profeta_lang.inspect import Inspector
    from profeta_lang.inspect.server import serve
    from profeta_lang.pfa import load_program

    path = ROOT / "programs" / "forklift.pfa"
    os.environ.pop("PROFETA_SCENARIO", None)
    times: dict[str, float] = {}
    for inspected in (False, True) * runs:
        _reset_world()
        with contextlib.redirect_stdout(io.StringIO()) as out:
            program = load_program(str(path))
            engine = Engine(VirtualClock(), reporter=quiet)
            engine.load(program)
            if not inspected:
                run_s, outcome = clocked(lambda: engine.run(wall_timeout=120))
                cycles = engine.cycle
            else:
                inspector = Inspector(engine, programs={engine.name: str(path)}, buffer=buffer, speed=0)
                served = serve(inspector, port=0)
                stop = threading.Event()
                reads = [0]
                poller = threading.Thread(target=_poll, args=(served.url, engine.name, stop, reads), daemon=True)
                try:
                    poller.start()
                    started = time.perf_counter()
                    inspector.start()
                    outcome = inspector.wait(timeout=120)
                    run_s = time.perf_counter() - started
                finally:
                    stop.set()
                    poller.join(timeout=5)
                    inspector.close()
                    served.close()
        value = getattr(outcome, "value", outcome)
        if value != RunResult.HALTED.value or engine.exit_status != 0:
            raise AssertionError(f"the forklift run ended {outcome} with status {engine.exit_status}:\n"
                                 f"{out.getvalue()[-2000:]}")
        key = "inspected" if inspected else "plain"
        times[key] = min(times.get(key, run_s), run_s)
    return {
        "seconds": times["inspected"],
        "plain_s": times["plain"],
        "ratio": times["inspected"] / times["plain"],
        "cycles": cycles,
        "reads": reads[0],
        "buffer": buffer,
        "runs": runs,
    }


def _poll(url: str, agent: str, stop: threading.Event, reads: list) -> None:
    """Read the overview and the agent's state ten times a second, as the page does while following a run."""
    base, _, query = url.partition("?")
    base = base.rstrip("/")
    suffix = f"?{query}" if query else ""
    opener = urllib.request.build_opener(urllib.request.ProxyHandler({}))  # loopback: never through a proxy
    while not stop.is_set():
        for route in ("/api/overview", f"/api/state/{agent}"):
            try:
                with opener.open(base + route + suffix, timeout=5) as answer:
                    json.loads(answer.read())
                    reads[0] += 1
            except OSError:
                pass
        stop.wait(0.1)
