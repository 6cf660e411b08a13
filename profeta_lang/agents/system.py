"""A multi-agent system in one process: several engines, one clock, one bus (R23).

:class:`System` steps its agents in turn, one cycle each, in the order they
were added, in one thread; messages go over a
:class:`~profeta_lang.agents.bus.LocalBus`, so a message sent by an agent is
applied at its receiver's next cycle. When no agent has anything to do, the
shared clock moves to the first moment one of them will (a polling period,
a timer, an AsyncSensor's period); on a
:class:`~profeta_lang.core.clock.VirtualClock` that is a jump, and a run is the
same every time.

``profeta run r1=forklift.pfa r2=forklift.pfa dispatcher.pfa`` runs one
(the name before ``=``, else the file's stem, names the agent).

A system can also hold *members* that are not engines (:meth:`System.add_member`):
Jason's agents of ``.asl`` files (an :class:`~profeta_lang.engine.asl.mas.AslSystem`),
stepped one round each in every round of the system, after the engines, on
the same clock (R32).
"""

from __future__ import annotations

import threading
import time
from collections import deque
from typing import Any

from ..core.clock import Clock, VirtualClock
from .bus import LocalBus
from .dozing import DOZE_AFTER, DOZE_FROM, doze, insert, is_idle, wake_all, wake_up
from ..engine.lazyevent import set_from_handler
from ..engine.machine import Engine, RunResult
from ..engine.running import RUNNING

__all__ = ["System"]


class System:
    """Engines that share a clock and a :class:`LocalBus`, stepped in turn.

    Args:
        clock: the shared clock (a new VirtualClock by default).
        bus: the transport every agent joins (a new :class:`LocalBus` by default; a
            :class:`~profeta_lang.agents.zenoh_bus.ZenohBus` reaches agents in other processes too).
    """

    def __init__(self, clock: Clock | None = None, bus: Any = None):
        self.clock = clock if clock is not None else VirtualClock()
        self.bus = bus if bus is not None else LocalBus()
        self.agents: list[Engine] = []
        self._by_name: dict[str, Engine] = {}  # name -> agent: add and agent() look up, never scan (issue 30)
        self._position: dict[Any, int] = {}  # agent -> its place in the order of stepping
        # Agents with nothing to do are left out of the rounds until input comes (dozing.py).
        self._dozing: dict[Any, Any] = {}  # agent -> its Rouse
        self._roused: deque = deque()  # the Rouses set since they were last looked at (any thread)
        self._round = 0  # rounds run by every run() so far (what a dozing agent's cycle count is made up from)
        self.members: list[Any] = []
        self._stopping = False
        self._wake = threading.Event()
        #: the agent whose cycle runs now, while :meth:`run` steps them (None between agents)
        self.stepping: Engine | None = None

    def add(self, engine: Engine) -> Engine:
        """Add an engine (on this system's clock) and connect it to the bus."""
        if engine.clock is not self.clock:
            raise ValueError(f"agent {engine.name} is on another clock: make it with the system's clock")
        name = engine.name
        if name in self._by_name:
            raise ValueError(f"two agents are named {name!r}: give each its own name (r1=file.pfa)")
        self._by_name[name] = engine
        self._position[engine] = len(self.agents)
        self.agents.append(engine)
        engine.connect(self.bus)
        return engine

    def add_member(self, member: Any) -> Any:
        """Add something that runs in rounds beside the engines (an AslSystem, R32).

        It must have ``round() -> bool`` (one cycle of each of its agents; True
        when it did something), ``has_work()``, ``next_wake() -> float | None``
        (the first time it has something to do), ``stopped`` (True ends the
        whole run, as ``.stopMAS``), ``exit_status`` and ``shutdown()``; it
        must run on this system's clock.
        """
        if member.clock is not self.clock:
            raise ValueError("a member of a system runs on the system's clock")
        self.members.append(member)
        return member

    def agent(self, name: str) -> Engine:
        """The agent named ``name`` (KeyError when there is none)."""
        return self._by_name[name]

    def interrupt(self, frame: Any = None) -> None:
        """For signal handlers: stop every agent, raising out of blocking user code (see Engine.interrupt)."""
        self._stopping = True
        set_from_handler(self._wake)  # never a blocking set in a handler (see Engine.interrupt)
        for a in self.agents:
            a.interrupt(None)
        if self.agents:
            self.agents[0].interrupt(frame)

    def wake(self) -> None:
        """Cut a wait on a real clock short: input came from outside (a message for a member, R32)."""
        self._wake.set()

    def stop(self) -> None:
        """Make :meth:`run` return (from any thread, or a signal handler)."""
        self._stopping = True
        for a in self.agents:
            a.stop()
        self._wake.set()

    def run(self, max_rounds: int | None = None, until: float | None = None, wall_timeout: float | None = None,
            stop_when_idle: bool = True) -> RunResult:
        """Step every agent in turn until all have halted, or a limit, or (by default) nothing can happen.

        A round is one cycle of each agent that has not halted; a halted
        agent is shut down (its peers see ``-peer(name)``).
        """
        wall_end = None if wall_timeout is None else time.monotonic() + wall_timeout
        rounds = 0
        agents = self.agents
        clock = self.clock
        # The agents a round steps, in the system's order, made again only when one halts, joins,
        # dozes or wakes: a round of W9 is two cycles, and rebuilding this list (and asking each
        # agent's `halted` property three times) cost as much as a cycle's input step.
        dozing = self._dozing
        roused = self._roused
        position = self._position
        live = [a for a in agents if not a._halted and a not in dozing]
        known = len(agents)
        members = self.members
        # On this thread the system stands for the agent it steps (System.stepping): a plain
        # attribute set per agent, where setting the thread-local each time cost W9 a few per cent.
        outer = getattr(RUNNING, "engine", None)
        RUNNING.engine = self
        base = self._round  # the system's rounds before this run (round `base + rounds` is this run's `rounds`th)
        now = base
        early = None  # dozing agents woken after their turn in a round: the next round's
        try:
            while True:
                if not live and not members and not dozing and not roused:
                    return RunResult.HALTED
                if self._stopping:
                    return RunResult.STOPPED
                if max_rounds is not None and rounds >= max_rounds:
                    return RunResult.CYCLE_LIMIT
                if (until is not None and clock.now() >= until) or (wall_end is not None and time.monotonic() >= wall_end):
                    return RunResult.TIME_LIMIT
                rounds += 1
                started = clock.now()
                changed = False
                # (Nobody dozes in a run's first rounds, nor in a small system: then `roused` and `dozing`,
                # emptied when a run returns, are empty, and a round does not look at them: W9 +0.5 % instructions.)
                may_doze = known > DOZE_AFTER and rounds > DOZE_FROM
                if may_doze:
                    now = base + rounds
                    while roused:  # input came for dozing agents between rounds: this round steps them
                        agent = wake_up(roused.popleft(), dozing, now)
                        if agent is not None:
                            insert(live, agent, position)
                # A dozing agent whose turn in this round is still to come is put into `live` after the
                # agent being stepped: a list's iterator reads the list as it is at each step, so it comes.
                # (Who halts or dozes leaves `live` after the round.)
                for agent in live:
                    if agent._halted:  # halted by another agent's code earlier in this round
                        continue
                    self.stepping = agent  # what now() reads, whose name its output carries
                    if agent._started:
                        agent._cycle()  # what step(advance_time=False) runs once the agent has started
                    else:
                        agent.step(advance_time=False)
                    if agent._halted:
                        agent.shutdown()
                        changed = True
                    elif may_doze and agent._dozes and is_idle(agent) and doze(agent, now, roused, self._wake, dozing):
                        changed = True
                    while may_doze and roused:  # input for a dozing agent
                        rouse = roused.popleft()
                        later = position[rouse.agent] > position[agent]
                        back = wake_up(rouse, dozing, now if later else now + 1)
                        if back is not None and rouse.since != now:  # (one that dozed in this round is in it)
                            if later:
                                insert(live, back, position)
                            else:
                                early = [back] if early is None else [*early, back]
                if early is not None:
                    for agent in early:
                        insert(live, agent, position)
                    early = None
                self.stepping = None
                busy = alive = False
                if members:  # after the engines: what they sent this round is read in this one
                    alive = True
                    for member in members:
                        if member.round():
                            busy = True
                        if member.stopped:
                            return RunResult.HALTED  # .stopMAS ends the whole run
                    busy = busy or any(m.has_work() for m in members)
                if not busy:
                    for agent in live:
                        if not agent._halted:
                            alive = True
                            if agent._eq or agent._inbox or agent._is:
                                busy = True
                                break
                if may_doze and (dozing or roused):
                    alive = True
                    busy = busy or bool(roused)  # input came for a dozing agent in the members' turn
                if len(agents) != known:  # an agent was added during the round: the next one takes it
                    live = [a for a in agents if not a._halted and a not in dozing]
                    known = len(agents)
                    continue
                if not alive:
                    return RunResult.HALTED
                if changed:
                    live = [a for a in live if not a._halted and a not in dozing]
                if busy:
                    continue  # R16: work waits somewhere, so rounds follow at once
                due = self._next_due(started, live)
                if due is None:
                    pending = any(a._async_pending for a in live)  # (a dozing agent has no action in flight)
                    if (stop_when_idle or clock.virtual) and not pending:
                        return RunResult.IDLE  # nothing can ever happen (on a virtual clock, nothing else can come)
                    due = started + 0.01
                if until is not None:
                    due = min(due, until)
                self._wait_until(due, wall_end)
        except KeyboardInterrupt:
            return RunResult.INTERRUPTED
        finally:
            stepped = self.stepping  # (an interrupt in the middle of a round left it set)
            self.stepping = None
            RUNNING.engine = outer
            self._stopping = False
            self._round = base + rounds
            if dozing or roused:  # every agent back, each with the cycles it would have counted
                wake_all(dozing, roused, self._round, position, stepped)

    def _next_due(self, started: float, live: list) -> float | None:
        """The first time at which some agent of ``live`` (or a member) has something to do, or None when none ever
        will (a dozing agent has no sensor or timer).

        Asked after every round that leaves nothing to do at once (in a fleet, after each message): one
        pass over plain attributes, no list or generator made per agent (a list of times and a generator
        each cost 125 idle agents 0.2 ms a round, W14).
        """
        best = None
        for a in live:
            if a._halted:
                continue
            if a._sensors:
                due = started + a.poll_period
                if best is None or due < best:
                    best = due
            timers = a._timers
            if timers:
                due = timers[0][0]
                if best is None or due < best:
                    best = due
            if a._async_sensors:
                for _, due in a._async_sensors:
                    if best is None or due < best:
                        best = due
        for member in self.members:
            due = member.next_wake()
            if due is not None and (best is None or due < best):
                best = due
        return best

    def _wait_until(self, due: float, wall_end: float | None) -> None:
        clock = self.clock
        if clock.virtual:
            clock.advance_to(due)
            return
        left = due - clock.now()
        if wall_end is not None:
            left = min(left, wall_end - time.monotonic())
        if left > 0:
            self._wake.wait(left)
            self._wake.clear()

    def shutdown(self, reason: str | None = None) -> None:
        """Shut every agent down (their stop plans with ``stopping(reason)``, R37, and stop() hooks, R20)."""
        for a in self.agents:
            a.shutdown(reason)
        for member in self.members:
            member.shutdown()

    def exit_status(self) -> int:
        """The first non-zero exit status among the agents (``halt(N)``), else 0."""
        return next((a.exit_status for a in [*self.agents, *self.members] if a.exit_status), 0)
