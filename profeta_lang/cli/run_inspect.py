"""``profeta run --inspect [HOST:]PORT``: the run watched and steered from a web page (docs/inspector.md).

The engine (or the system of several programs) runs in the inspector's own
thread; this one serves nothing itself: it prints the page's address, waits
for the run to end, and then keeps the page open, so that the timeline of a
finished run can still be scrubbed, until Ctrl-C. The page and its server
are :mod:`profeta_lang.inspect` (the ``inspect`` extra).
"""

from __future__ import annotations

import argparse
import time
from typing import Any

from .output import stderr

__all__ = ["add_inspect_options", "inspect_address", "inspector_missing", "is_loopback", "run_inspected", "linger", "EXTRA_HINT"]

#: What to install when the inspector's packages are missing.
EXTRA_HINT = 'pip install "profeta_lang[inspect]"'
DEFAULT_PORT = 8765


def add_inspect_options(p: argparse.ArgumentParser) -> None:
    """The ``--inspect*`` options of ``profeta run``."""
    p.add_argument("--inspect", metavar="[HOST:]PORT", default=None,
                   help="serve a live inspector of the run on a web page at HOST:PORT (HOST 127.0.0.1 unless given; "
                        "PORT 0: any free port); the page stays open after the run until Ctrl-C; "
                        "needs the inspect extra")
    p.add_argument("--inspect-token", metavar="TOKEN", default=None,
                   help="with --inspect: the page and its controls answer only requests that carry TOKEN "
                        "(required for a HOST other than loopback)")
    p.add_argument("--inspect-speed", metavar="FACTOR", type=float, default=1.0,
                   help="with --inspect on a virtual clock: virtual seconds per wall-clock second (default 1; "
                        "0: as fast as it goes)")
    p.add_argument("--inspect-paused", action="store_true",
                   help="with --inspect: start paused before the first cycle (step or resume from the page)")
    p.add_argument("--inspect-buffer", metavar="N", type=int, default=1000,
                   help="with --inspect: how many of the last cycles the timeline keeps (default 1000)")


def inspect_address(text: str) -> tuple[str, int] | str:
    """``[HOST:]PORT`` as (host, port), or the message saying what is wrong with it."""
    host, sep, port = text.rpartition(":")
    if not sep:
        host, port = "127.0.0.1", text
    host = host.strip("[]") or "127.0.0.1"
    if not port.isdigit() or not 0 <= int(port) <= 65535:
        return f"--inspect {text}: expected [HOST:]PORT with PORT a number from 0 to 65535 (--inspect 8765)"
    return host, int(port)


def is_loopback(host: str) -> bool:
    """True for this machine's own addresses (imported when asked: ``profeta run`` stays light without --inspect)."""
    from ..inspect.address import is_loopback as loopback

    return loopback(host)


def inspector_missing() -> bool:
    """True (and said) when the inspect extra is not installed."""
    import importlib.util

    # (looked up, not imported: the web libraries belong to the inspector's server alone)
    if all(importlib.util.find_spec(name) is not None for name in ("starlette", "uvicorn")):
        return False
    stderr(f"profeta: --inspect needs the inspect extra: {EXTRA_HINT}")
    return True


def check_inspect_args(args: argparse.Namespace) -> tuple[str, int] | None:
    """The address of ``--inspect`` when the options make sense together (else said, and None)."""
    where = inspect_address(args.inspect)
    if isinstance(where, str):
        stderr(f"profeta: {where}")
        return None
    if not is_loopback(where[0]) and not args.inspect_token:
        stderr(f"profeta: --inspect {args.inspect}: a page served beyond this machine needs --inspect-token TOKEN "
               "(anyone who can reach it could steer the robot)")
        return None
    if args.inspect_speed < 0:
        stderr("profeta: --inspect-speed must be 0 (unpaced) or more")
        return None
    if args.inspect_buffer < 1:
        stderr("profeta: --inspect-buffer must be at least 1")
        return None
    if inspector_missing():
        return None
    return where


def run_inspected(args: argparse.Namespace, target: Any, programs: dict[str, str], signals: Any,
                  run: dict[str, Any]) -> Any:
    """Run ``target`` (an Engine or a System) under the inspector; the run's outcome (a RunResult), or an
    exit code (int) when the page could not be served.

    ``run`` holds the limits of the run (``max_cycles``, ``until``, ``wall_timeout``, ``stop_when_idle``).
    """
    from ..engine.machine import RunResult
    from ..inspect import Inspector
    from ..inspect.server import InspectError, serve
    from .commands import EXIT_USAGE

    host, port = inspect_address(args.inspect)  # (checked by check_inspect_args)
    inspector = Inspector(target, programs=programs, buffer=args.inspect_buffer, speed=args.inspect_speed,
                          paused=args.inspect_paused, limits=run)
    try:
        served = serve(inspector, host=host, port=port, token=args.inspect_token)
    except InspectError as exc:
        stderr(f"profeta: {exc}")
        return EXIT_USAGE
    stderr(f"profeta: inspector at {served.url}" + (" (paused: step or resume from the page)"
                                                     if args.inspect_paused else ""))
    try:
        outcome = None
        inspector.start()
        try:
            while outcome is None and signals.signum is None:
                outcome = inspector.wait(timeout=0.2)
                if outcome is None and not inspector.running:  # paused: nothing to join, so no busy loop
                    time.sleep(0.1)
        except KeyboardInterrupt:  # the signal handler's way out of a wait: signals.signum says which
            pass
        if signals.signum is not None and not inspector.overview().get("ended"):
            return RunResult.INTERRUPTED  # Ctrl-C or SIGTERM during the run: it stops (below), the page with it
        if signals.signum is None:
            linger(served.url, outcome, signals)
        else:  # the signal came just as the run ended by itself: that end stands
            signals.signum = None
        # (a command from the page may have run it again meanwhile: how it ended last counts)
        return _result(inspector.overview().get("ended") or outcome)
    finally:
        inspector.close()
        served.close()


def linger(url: str, outcome: Any, signals: Any) -> None:
    """The run is over: keep the page (and its timeline) open until Ctrl-C or SIGTERM."""
    signals.disarm()  # (a signal now only marks the end)
    said = getattr(outcome, "value", outcome)
    stderr(f"profeta: the run ended ({str(said).replace('_', ' ')}); the inspector stays open at {url}: "
           "Ctrl-C to leave")
    while signals.signum is None:
        time.sleep(0.1)
    signals.signum = None  # leaving the page is not how the run ended: its own exit status stands


def _result(outcome: Any) -> Any:
    """The inspector's outcome as a RunResult (it may give the enum itself or its value)."""
    from ..engine.machine import RunResult

    if isinstance(outcome, RunResult):
        return outcome
    try:
        return RunResult(outcome)
    except ValueError:
        return RunResult.STOPPED
