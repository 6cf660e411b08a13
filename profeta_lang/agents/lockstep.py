"""One virtual clock for a fleet of agents in several processes: lock-step rounds over Zenoh (R34).

``profeta run --lockstep a,b,c,d --listen/--connect ... a.pfa`` on every
agent of the fleet: the first name leads. The leader's process runs a
:class:`~profeta_lang.agents.system.System` whose members are its own engine
and one :class:`Member` per other agent, in the listed order, so every
decision of the run (who runs when, whether a round follows at once, where
the one clock jumps, when the run ends) is ``System.run``'s own: a member's
cycle sends "go" to its agent's process and waits for its "done", which
carries what ``System.run`` reads of an engine (halted, work queued, the next
timer, the sensors, the exit status).

Messages still travel between the agents directly; Zenoh keeps their order per
key and sender only, and a message and its sender's "done" go on different
keys. So the receiving side holds every message back (:meth:`Lockstep._deliver`)
and hands it to its engine only at the moment it would have arrived in one
process: "done" says how many messages the agent sent to each other agent
(a broadcast counts for each receiver), and "go" lists, in the order those
cycles ran, how many the receiver must have from each sender before its cycle
(it waits for them), and who left the fleet (halted) in between. One sender's
messages are put in the order of their ids (``sender:n``). Presence is the
fleet list's, as on the in-process bus: an agent that reads ``peer(...)``
gets ``+peer`` for the others at its start, in the listed order, and
``-peer`` when one halts, in turn; Zenoh's liveliness only tells whether a
process is still there (one whose token goes in the middle of a run ends the
run for all, :class:`LockstepError`, naming it).

Clock messages are JSON, published under ``<fleet>/clock/from/<name>`` only
and read from ``<fleet>/clock/**``: ``lead`` (the leader's fleet list, until
every follower is ready), ``ready`` (a follower that sees the whole fleet,
until the first go), ``go``, ``done``, ``end`` (the run's outcome line and
exit status, for all) and ``bye`` (a follower took the end).
"""

from __future__ import annotations

import json
import threading
import time
from typing import Any, Callable

from ..core.messages import Message
from ..engine.running import RUNNING
from .zenoh import ZenohTransport

__all__ = ["Conductor", "Lockstep", "LockstepError", "Member"]

#: How often a follower says it is ready until the leader starts, in seconds.
_READY_EVERY = 0.2
#: After how many seconds of waiting for the fleet a follower or the leader says who is missing.
_NOTE_AFTER = 5.0
#: The slice of every wait: between slices a stop, a lost peer and the wall-clock limit are looked at.
_SLICE = 0.1


class LockstepError(RuntimeError):
    """The fleet cannot go on (a process gone, a different fleet list, nobody came): its one-line reason."""


class Lockstep(ZenohTransport):
    """One agent's Zenoh session in a lock-step fleet: its messages held back and given in turn, its clock led.

    Args:
        names: the fleet's agents in the order they run; the first leads.
        listen, connect, fleet: as for :class:`~profeta_lang.agents.zenoh.ZenohTransport`.
    """

    def __init__(self, names: list[str], listen: list[str] | tuple = (), connect: list[str] | tuple = (),
                 fleet: str = "profeta", **options: Any):
        super().__init__(listen, connect, fleet, **options)
        self.names = list(names)
        self.leader = self.names[0]
        self._cond = threading.Condition()
        self._held: dict[str, list[tuple[int, Message]]] = {}  # sender -> its messages not yet given
        self._clock_in: list[tuple[str, dict]] = []  # (sender, clock message) for this agent, oldest first
        self._alive: set[str] = set()  # fleet agents whose liveliness token is there
        self._gone: set[str] = set()  # ... and those whose token went
        self.present = list(self.names)  # the agents not yet left, as the in-process bus has them attached
        self.listening = False  # the engine started and reads peer(...): it is told of presence
        self._sent: dict[str, int] = {}  # messages sent to each agent in the running cycle
        self._clock_pub: Any = None
        self._closed = False
        self._conflict: str | None = None  # another agent leads, or the leader has another list: the run cannot start

    # ------------------------------------------------------------ the session

    def attach(self, engine: Any) -> None:
        super().attach(engine)
        me = engine.name
        session = self._session
        # express: not held back to be batched with later puts (each round waits for this one)
        self._clock_pub = session.declare_publisher(f"{self.fleet}/clock/from/{me}", express=True)
        self._keep.append(session.declare_subscriber(f"{self.fleet}/clock/**", self._on_clock))

    def detach(self, engine: Any) -> None:
        """Kept open until :meth:`close`: a halted agent's process still answers the leader until the end."""
        self.present = [n for n in self.present if n != engine.name]

    def close(self) -> None:
        """Close the session (peers see this agent leave)."""
        if not self._closed:
            self._closed = True
            if self._clock_pub is not None:
                self._keep.append(self._clock_pub)
            super().detach(self._engine)

    def _on_clock(self, sample: Any) -> None:
        sender = str(sample.key_expr).rsplit("/", 1)[-1]
        try:
            data = json.loads(sample.payload.to_bytes())
        except ValueError:
            return
        engine = self._engine
        if not isinstance(data, dict) or engine is None or data.get("to") not in (engine.name, "*"):
            return
        with self._cond:
            if data.get("kind") == "lead":  # only looked at, never waited for: not kept
                if sender != self.leader or data.get("fleet") != self.names:
                    given = ",".join(map(str, data.get("fleet") or []))
                    self._conflict = (f"agent {sender} leads a fleet too (its --lockstep {given}): give every agent "
                                      "the same list, its leader first") if sender != self.leader else (
                        f"the leader {sender} was given --lockstep {given}, this agent {','.join(self.names)}: give "
                        "every agent the same list")
            else:
                self._clock_in.append((sender, data))
            self._cond.notify_all()

    def _deliver(self, engine: Any, msg: Message) -> None:
        # Held back until a "go" says it is due (see the module's docstring).
        seq = msg.id.rsplit(":", 1)[-1]
        with self._cond:
            self._held.setdefault(msg.sender, []).append((int(seq) if seq.isdigit() else 0, msg))
            self._cond.notify_all()

    def _announce(self, engine: Any, name: str, joined: bool) -> None:
        # Presence is the fleet list's (presence_for, _take); liveliness says only who is still there.
        if name not in self.names:
            return
        with self._cond:
            if joined:
                self._alive.add(name)
            elif name in self._alive:
                self._gone.add(name)
            self._cond.notify_all()

    def publish(self, **data: Any) -> None:
        """Put one clock message (JSON) under this agent's own key."""
        self._clock_pub.put(json.dumps(data, separators=(",", ":")).encode())

    # ------------------------------------------------------------ what the engine sees

    def presence_for(self, engine: Any) -> None:
        """At the engine's start: ``+peer`` for the agents still there, in the fleet's order (as LocalBus)."""
        if not engine.wants_presence():
            return
        self.listening = True
        for name in self.present:
            if name != engine.name:
                engine.receive(_presence("join", name, engine.name))

    def peers(self, engine: Any) -> list[str]:
        return [n for n in self.present if n != engine.name]

    def send(self, msg: Message) -> bool:
        me = self._engine.name if self._engine is not None else None
        receiver = msg.receiver
        if receiver == me:  # to itself: delivered at once, as on the in-process bus
            self._engine.receive(msg)
            return True
        targets = [n for n in self.present if n != me] if receiver is None else (
            [receiver] if receiver in self.present else [])
        if not targets:
            return False  # nobody to count it for: an agent that left, or no such agent in the fleet
        for name in targets:
            self._sent[name] = self._sent.get(name, 0) + 1
        super().send(msg)
        return True

    # ------------------------------------------------------------ one cycle, as the leader asks

    def run_cycle(self, go: dict, stopping: Callable[[], bool], wall_end: float | None) -> dict:
        """The engine's cycle of a "go": the clock set, the messages due given, one cycle; the "done" to answer."""
        engine = self._engine
        engine.clock.advance_to(float(go["now"]))
        self._take(go.get("deliver", ()), stopping, wall_end)
        RUNNING.engine = engine  # what now() reads (engine/running.py): this thread runs this engine only
        if engine._started:
            engine._cycle()
        else:
            engine.step(advance_time=False)  # starts it: its start() hooks, presence (R20, R23)
        if engine._halted:
            engine.shutdown()  # as System.run does at once (stop() hooks, R20); the session stays open
        timers = engine._timers
        sent, self._sent = self._sent, {}  # (what was sent before the first cycle counts with it)
        return {
            "halted": engine._halted, "work": bool(engine._eq or engine._is), "inbox": bool(engine._inbox),
            "sensors": bool(engine._sensors), "poll": engine.poll_period,
            "timer": timers[0][0] if timers else None, "async": [due for _, due in engine._async_sensors],
            "pending": engine._async_pending, "exit": int(engine.exit_status or 0),
            "listening": self.listening, "sent": sent,
        }

    def _take(self, deliver: Any, stopping: Callable[[], bool], wall_end: float | None) -> None:
        """Give the engine what came since its last cycle, in the order of the cycles that sent it."""
        engine = self._engine
        for sender, count, left in deliver:
            if count:
                self._wait(lambda s=sender, n=count: len(self._held.get(s, ())) >= n, stopping, wall_end,
                           f"{count} message(s) from {sender}")
                with self._cond:
                    held = sorted(self._held.pop(sender), key=lambda item: item[0])
                    if len(held) > count:
                        self._held[sender] = held[count:]
                for _, msg in held[:count]:
                    engine.receive(msg)
            if left and sender in self.present:
                self.present.remove(sender)
                if self.listening:
                    engine.receive(_presence("leave", sender, engine.name))

    # ------------------------------------------------------------ waiting

    def _wait(self, ready: Callable[[], bool], stopping: Callable[[], bool], wall_end: float | None, what: str,
              watch: tuple[str, ...] | None = None) -> None:
        """Wait until ``ready()``, in slices; raise when stopped, past the wall-clock end, or a watched agent went."""
        watch = tuple(self.names) if watch is None else watch
        with self._cond:
            while not ready():
                if self._conflict is not None:
                    raise LockstepError(self._conflict)
                lost = [n for n in watch if n in self._gone]
                if lost:
                    raise LockstepError(f"agent {lost[0]} left the fleet in the middle of the run (its process "
                                        f"ended): the lock-step run ends")
                if stopping():
                    raise KeyboardInterrupt
                if wall_end is not None and time.monotonic() >= wall_end:
                    raise TimeoutError(what)
                self._cond.wait(_SLICE)

    def next_clock(self, sender: str, kinds: tuple[str, ...], stopping: Callable[[], bool], wall_end: float | None,
                   watch: tuple[str, ...] | None = None) -> dict:
        """The next clock message of one of ``kinds`` from ``sender`` (others of its are dropped)."""
        found: list[dict] = []

        def ready() -> bool:
            for i, (who, data) in enumerate(self._clock_in):
                if who == sender and data.get("kind") in kinds:
                    found.append(data)
                    del self._clock_in[i]
                    return True
            return False

        self._wait(ready, stopping, wall_end, f"{'/'.join(kinds)} from {sender}", watch)
        return found[0]

    def wait_for_fleet(self, stopping: Callable[[], bool], wall_end: float | None,
                       note: Callable[[str], None] | None = None) -> None:
        """Wait until every agent of the fleet is seen (its subscribers are declared before its token).

        ``note`` is told once, after a few seconds, who is not seen yet (an agent not started, or not connected).
        """
        others = [n for n in self.names if n != self._engine.name]

        def missing() -> str:
            return ", ".join(n for n in others if n not in self._alive)

        soon = time.monotonic() + _NOTE_AFTER
        for until in ((soon if wall_end is None else min(soon, wall_end)), wall_end):
            try:
                self._wait(lambda: all(n in self._alive for n in others), stopping, until, "the fleet", ())
                return
            except TimeoutError:
                if wall_end is not None and time.monotonic() >= wall_end:
                    raise LockstepError(f"the fleet never came together: {missing()} not seen (start every agent "
                                        "with --lockstep and the same --fleet, and connect each to the others)") from None
                if note is not None:
                    note(f"profeta: waiting for the fleet: {missing()} not seen yet")


def _presence(kind: str, peer: str, receiver: str) -> Message:
    return Message(f"{peer}:{kind}", peer, receiver, kind, "peer", (peer,))


# ================================================================ the leader's side


class Conductor:
    """The leader's bookkeeping: what each agent must be given at its next cycle, and the members of its System.

    Args:
        transport: the leader's own :class:`Lockstep`.
        engine: the leader's engine.
        stopping: True once the run is asked to stop (a signal).
        wall_end: the wall-clock end of the run (``time.monotonic()``), or None.
    """

    def __init__(self, transport: Lockstep, engine: Any, stopping: Callable[[], bool], wall_end: float | None):
        self.transport = transport
        self.engine = engine
        self.stopping = stopping
        self.wall_end = wall_end
        self.note: Callable[[str], None] | None = None  # told who is missing while the fleet comes together
        self.due: dict[str, list[list]] = {n: [] for n in transport.names}  # [sender, count, left] in cycle order
        self.members = [Member(n, self) for n in transport.names]
        self._seq = 0

    def start(self) -> None:
        """Wait for every follower's "ready" (with the same fleet list), then the run may begin."""
        transport = self.transport
        transport.wait_for_fleet(self.stopping, self.wall_end, self.note)
        for name in transport.names[1:]:
            ready = None
            while ready is None:  # "lead" again and again: a follower's clock subscriber may come after its token
                transport.publish(kind="lead", to="*", fleet=transport.names)
                soon = time.monotonic() + _READY_EVERY
                try:
                    ready = transport.next_clock(name, ("ready",), self.stopping,
                                                 soon if self.wall_end is None else min(soon, self.wall_end))
                except TimeoutError:
                    if self.wall_end is not None and time.monotonic() >= self.wall_end:
                        raise LockstepError(f"agent {name} never said it was ready") from None
            if ready.get("fleet") != transport.names:
                raise LockstepError(f"agent {name} was given --lockstep {','.join(map(str, ready.get('fleet') or []))}, "
                                    f"the leader {','.join(transport.names)}: give every agent the same list")

    def cycle(self, member: "Member") -> dict:
        """One cycle of ``member``'s agent (here, or in its process); its "done"."""
        transport = self.transport
        deliver, self.due[member.name] = self.due[member.name], []
        self._seq += 1
        go = {"seq": self._seq, "now": self.engine.clock.now(), "deliver": deliver}
        if self.stopping():
            raise KeyboardInterrupt
        if member.name == transport.leader:
            done = transport.run_cycle(go, self.stopping, self.wall_end)
        else:
            transport.publish(kind="go", to=member.name, **go)
            while True:
                done = transport.next_clock(member.name, ("done",), self.stopping, None, (member.name,))
                if done.get("seq") == self._seq:
                    break
        for name in self.due:
            if name == member.name:
                continue
            count = int(done["sent"].get(name, 0))
            if count or done["halted"]:
                self.due[name].append([member.name, count, bool(done["halted"])])
        return done

    def finish(self, line: str | None, code: int) -> None:
        """Tell every follower how the run ended; wait (briefly, whatever stopped the run) for each to take it."""
        transport = self.transport
        transport.publish(kind="end", to="*", line=line, code=code)
        end = time.monotonic() + 2.0
        for name in transport.names[1:]:
            try:
                transport.next_clock(name, ("bye",), lambda: False, end, (name,))
            except (TimeoutError, LockstepError, KeyboardInterrupt):
                pass


class Member:
    """One agent of the fleet as the leader's System steps it: what ``System.run`` reads of an engine.

    ``System.run`` and ``System._next_due`` read an engine's queues, timers and
    sensors as attributes (for speed, W9); a member holds the values its
    agent's last "done" reported, and its ``_inbox`` is what is due to it.
    """

    _dozes = False  # its agent's cycle runs in another process: stepped every round (agents/dozing.py)

    def __init__(self, name: str, conductor: Conductor):
        self.name = name
        self.clock = conductor.engine.clock
        self._conductor = conductor
        self._halted = False
        self._started = True  # System.run calls _cycle(); the agent's own side starts it at its first
        self._eq = self._is = False
        self._left_inbox = False
        self._listening = False
        self._sensors: tuple = ()
        self._timers: Any = ()
        self._async_sensors: Any = ()
        self._async_pending = 0
        self.poll_period = 0.01
        self.exit_status = 0

    @property
    def halted(self) -> bool:
        return self._halted

    @property
    def _inbox(self) -> bool:
        # What waits in the agent's input queue: messages due, a departure it is told of (presence).
        if self._left_inbox:
            return True
        return any(count or (left and self._listening) for _, count, left in self._conductor.due[self.name])

    def connect(self, bus: Any) -> None:
        """System.add connects its agents to its bus: a member's messages go over Zenoh instead."""

    def step(self, advance_time: bool = False) -> None:
        self._cycle()

    def _cycle(self) -> None:
        done = self._conductor.cycle(self)
        self._halted = bool(done["halted"])
        self._eq = bool(done["work"])
        self._left_inbox = bool(done["inbox"])
        self._listening = bool(done["listening"])
        self._sensors = (True,) if done["sensors"] else ()
        self.poll_period = float(done["poll"])
        self._timers = [[float(done["timer"])]] if done["timer"] is not None else ()
        self._async_sensors = [(None, float(due)) for due in done["async"]]
        self._async_pending = int(done["pending"])
        self.exit_status = int(done["exit"])

    def shutdown(self) -> None:
        """Done by the agent's own side, right after the cycle it halted in (or at the end, the leader's)."""
        if self.name == self._conductor.transport.leader:
            self._conductor.engine.shutdown()

    def stop(self) -> None:
        self._conductor.engine.stop()

    def interrupt(self, frame: Any = None) -> None:
        if self.name == self._conductor.transport.leader:
            self._conductor.engine.interrupt(frame)
