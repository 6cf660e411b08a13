"""``profeta run --lockstep a,b,c,d --listen/--connect ... a.pfa``: one virtual clock for a fleet of processes (R34).

Every agent of the fleet is started with the same ``--lockstep`` list; the
first name leads (agents/lockstep.py holds the protocol). Without it, a
virtual clock over the network is refused: each process would have a clock of
its own, and an idle one would jump straight to its timeouts.
"""

from __future__ import annotations

import argparse
import signal
import time
from typing import Any

from .commands import EXIT_ABORT, EXIT_INTERRUPTED, EXIT_LIMIT
from .output import stderr
from .run_fleet import VIRTUAL_REFUSAL, over_zenoh

__all__ = ["REFUSAL", "lockstep_names", "lockstep_refusal", "run_lockstep"]

#: What a virtual clock over --listen/--connect without --lockstep is told.
#: (Said where virtual time meets the network: in run_fleet, which the system runner imports too.)
REFUSAL = VIRTUAL_REFUSAL


def lockstep_names(args: argparse.Namespace) -> list[str]:
    """The agents of ``--lockstep a,b,c`` (empty without it)."""
    given = getattr(args, "lockstep", None)
    return [n.strip() for n in given.split(",")] if given else []


def lockstep_refusal(args: argparse.Namespace, name: str, virtual: bool) -> str | None:
    """Why this run's clock and network options cannot go together (one line), or None."""
    names = lockstep_names(args)
    networked = over_zenoh(args)
    if not names:
        return REFUSAL if networked and virtual else None
    if not networked:
        return "profeta: --lockstep goes with --listen/--connect/--router (agents in one process share a clock anyway)"
    if args.virtual is False:
        return "profeta: --lockstep runs the fleet on one virtual clock: leave out --real-time"
    if any(not n for n in names) or len(set(names)) != len(names):
        return f"profeta: --lockstep {args.lockstep}: give each agent's name once, separated by commas"
    if name not in names:
        return f"profeta: --lockstep {args.lockstep} does not name this agent, {name}: list every agent of the fleet"
    return None


def run_lockstep(args: argparse.Namespace, engine: Any, transport: Any, signals: Any, max_cycles: int | None,
                 timeout: float | None) -> int:
    """Lead or follow the fleet's rounds until the leader says the run is over; the exit status."""
    from ..core.faults import describe

    wall_end = None if timeout is None else time.monotonic() + timeout

    def stopping() -> bool:  # a signal came (SIGINT, SIGTERM, the wall-clock alarm...): every wait gives up
        return signals.signum is not None

    try:
        if engine.name == transport.leader:
            return _lead(args, engine, transport, signals, stopping, wall_end, max_cycles, timeout)
        return _follow(engine, transport, signals, stopping, wall_end)
    except Exception as exc:  # noqa: BLE001 - an engine or transport bug: one line, the files still finished
        stderr(f"profeta: runtime abort: {describe(exc)}")
        return EXIT_ABORT
    finally:
        transport.close()


def _lead(args: argparse.Namespace, engine: Any, transport: Any, signals: Any, stopping: Any,
          wall_end: float | None, max_cycles: int | None, timeout: float | None) -> int:
    from ..agents.lockstep import Conductor, LockstepError
    from ..agents.system import System
    from ..engine.machine import RunResult
    from .run_system import fleet_outcome

    conductor = Conductor(transport, engine, stopping, wall_end)
    conductor.note = stderr
    system = System(engine.clock)
    for member in conductor.members:
        system.add(member)
    outcome = None
    try:
        conductor.start()
        # The fleet's rounds are System.run's own: its members are this engine and the other processes.
        outcome = system.run(max_rounds=max_cycles, until=args.until, wall_timeout=timeout)
        line, code = fleet_outcome(outcome, system, max_cycles)
    except LockstepError as exc:
        line, code = f"profeta: {exc}", EXIT_ABORT
    except KeyboardInterrupt:
        outcome = RunResult.INTERRUPTED
        line, code = None, EXIT_INTERRUPTED
    if signals.signum == signal.SIGALRM or (outcome is RunResult.INTERRUPTED and signals.signum is None):
        line, code = "profeta: time limit reached before every agent halted", EXIT_LIMIT
    elif signals.signum is not None:  # SIGINT, SIGTERM: profeta run says it here; the followers are told who
        code = 128 + int(signals.signum)
        conductor.finish(f"profeta: the fleet's leader {engine.name} was stopped: the run ends", code)
        return code
    if line is not None:
        stderr(line)
    conductor.finish(line, code)
    return code


def _follow(engine: Any, transport: Any, signals: Any, stopping: Any, wall_end: float | None) -> int:
    from ..agents.lockstep import LockstepError

    leader = transport.leader
    try:
        transport.wait_for_fleet(stopping, wall_end, note=stderr)
        msg = None
        while msg is None:  # "ready" again and again: the leader may not hear the first ones yet
            transport.publish(kind="ready", to=leader, fleet=transport.names)
            soon = time.monotonic() + 0.2
            try:
                msg = transport.next_clock(leader, ("go", "end"), stopping, soon if wall_end is None else min(soon, wall_end),
                                           (leader,))
            except TimeoutError:
                if wall_end is not None and time.monotonic() >= wall_end:
                    raise
        while msg["kind"] == "go":
            done = transport.run_cycle(msg, stopping, wall_end)
            transport.publish(kind="done", to=leader, seq=msg["seq"], **done)
            msg = transport.next_clock(leader, ("go", "end"), stopping, wall_end, (leader,))
    except LockstepError as exc:
        stderr(f"profeta: {exc}")
        return EXIT_ABORT
    except (TimeoutError, KeyboardInterrupt):
        if signals.signum not in (None, signal.SIGALRM):
            return EXIT_INTERRUPTED  # said by profeta run (signal_exit), with the signal's own status
        stderr("profeta: time limit reached before every agent halted")
        return EXIT_LIMIT
    transport.publish(kind="bye", to=leader)
    if msg.get("line"):
        stderr(msg["line"])
    return int(msg.get("code", 0))
