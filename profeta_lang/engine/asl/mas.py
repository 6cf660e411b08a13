"""A system of Jason agents: their clock, their messages, their environment, and the loop that runs them.

Agents run in turn, one reasoning cycle each, in the order they were added:
deterministic on a virtual clock. The system is idle when no agent has an
event, a message or a running intention; then, with intentions waiting for
a time (``.wait(500)``) or events planned (``.at``), the clock moves to the
first of them (a virtual clock jumps, a real one sleeps); with none, the run
ends (Jason would idle for ever; ``.stopMAS`` ends it sooner).

Messages follow Jason's performatives: ``tell``/``untell`` add and remove
beliefs with ``source(sender)``, ``achieve``/``unachieve`` post and drop
goals, ``askOne``/``askAll`` are answered from the receiver's beliefs and
rules, ``tellHow``/``askHow`` pass plans. A receiver takes one message a
cycle.

Agents outside the system (``.pfa`` agents on the same bus, agents in other
processes over Zenoh) are reached through a *gateway* (:attr:`AslSystem.gateway`,
:class:`profeta_lang.asl.bridge.Bridge`): a message to a name the system does
not hold goes there, and what comes back is put in a mailbox here (R32). The
system can then be a member of a :class:`profeta_lang.agents.system.System`,
which runs it a round at a time (:meth:`AslSystem.round`) on the clock it
shares with the ``.pfa`` agents.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from ...core.clock import Clock, RealClock
from ...core.gcpause import gc_frozen
from . import actions, ahead, hot, kqml, lone
from . import goals as _goals  # noqa: F401  (goals, and meta through kqml, register their actions into actions' tables)
from .agent import AslAgent, Event, PlanFailed
from .intentions import add_source
from .program import AslProgram
from .schedule import Rounds, run_alone
from .stdlib.annots import nest_source
from .terms import Struct, to_text
from .unify import unify

__all__ = ["AslSystem", "Message"]

#: With a wall-time limit, how many cycles one agent runs alone before the loop looks at the time.
_ALONE_CHUNK = 1000


@dataclass(slots=True)
class Message:
    """A message between agents: Jason's ``sender``, ``performative``, ``content``, message id and the id it answers."""

    sender: str
    receiver: str
    performative: str
    content: Any
    msg_id: str
    in_reply_to: str | None = None


def _stdlib() -> dict:
    from .stdlib import REGISTRY

    return dict(REGISTRY)


class AslSystem:
    """Jason agents that run together (one process, one clock)."""

    def __init__(self, clock: Clock | None = None, *, out: Callable[[str], None] | None = None,
                 environment: Any = None, seed: int | None = None):
        self.clock = clock or RealClock()
        self.agents: dict[str, AslAgent] = {}
        self.environment = environment
        if environment is not None:
            environment.system = self
        self._out = out or (lambda line: print(line, flush=True))
        self.agent_actions = actions.STEP
        self.context_actions = actions.CONTEXT
        self.stdlib = _stdlib()
        self.parse_plan: Callable | None = None
        self.parse_trigger: Callable | None = None
        self.parse_term: Callable | None = None
        self.load_agent: Callable | None = None  # path -> AslProgram (raises PlanFailed), for .create_agent
        self._ids = itertools.count(1)
        self.label_ids = itertools.count(1)  # p__N over every agent (Jason's PlanLibrary counter is static)
        self.label_annots: dict = {}  # a program plan's label annotations, made once for its agents (library.py)
        self._timers: list[tuple[float, int, str, tuple]] = []
        self._stopped = False
        self.seed = seed
        self.exit_status = 0
        self.tracer: Any = None  # an engine/asl/trace.AslTracer given to every agent (trace.attach)
        self.rounds = 0  # the rounds run, each agent one cycle in turn (a recording's length)
        # What reaches agents outside this system (R32): None, or an object with
        # send(sender, receiver, performative, content, msg_id, in_reply_to) -> bool,
        # peers() -> names, drain() -> bool (hands what arrived to the mailboxes), has_pending() and close().
        self.gateway: Any = None
        self._rounds: Rounds | None = None  # the agents due in a round (None: made again, every agent due)
        self._sealed: frozenset[int] | None = None  # while run() runs: the places of agents ahead.py may run ahead

    # ------------------------------------------------------------ agents

    def add_agent(self, name: str, program: AslProgram, *, beliefs: tuple = (), goals: tuple = ()) -> AslAgent:
        """Add an agent running ``program`` (its initial beliefs and goals posted at once)."""
        agent = AslAgent(name, program, self, seed=self.seed)
        self.agents[name] = agent
        self._rounds = None  # (the schedule is made again over the new set of agents)
        if agent.tracer is not None:
            agent.tracer.created(agent)
        agent.start(beliefs, goals)
        return agent

    def create_agent(self, name: str | None, source: str | None, creator: AslAgent | None = None) -> str:
        """``.create_agent(Name, "file.asl")``: a new agent from that file (looked for on the source path); its name."""
        from_file = self.load_agent
        if from_file is None or source is None:
            raise PlanFailed("ia_failed", "this system cannot create agents from files")
        program = from_file(source)
        name = name or Path(source).stem
        base, n = name, 0
        while name in self.agents:  # Jason's names for a second agent of one name: a_1, a_2, ...
            n += 1
            name = f"{base}_{n}"
        self.add_agent(name, program)
        return name

    def kill_agent(self, name: str) -> None:
        """``.kill_agent(Name)``: the agent stops and leaves the system."""
        agent = self.agents.pop(name, None)
        self._rounds = None
        if agent is not None:
            agent.stopped = True

    def agent_names(self) -> list[str]:
        """This system's agents, then the ones its gateway reaches (``.all_names``, ``.broadcast``)."""
        names = list(self.agents)
        if self.gateway is not None:
            names.extend(n for n in self.gateway.peers() if n not in self.agents)
        return names

    # ------------------------------------------------------------ output

    def print(self, agent: AslAgent, text: str) -> None:
        """What ``.print`` writes: ``[agent] text``, as Jason's console shows it."""
        if agent.tracer is not None:
            agent.tracer.printed(agent, text)
        self._out(f"[{agent.name}] {text}")

    def print_line(self, text: str) -> None:
        """A line of the system's own (a file that did not load)."""
        self._out(text)

    def log(self, agent: AslAgent, text: str) -> None:
        """The agent's own messages (a goal with no plan, a failure nothing handles): as Jason logs them."""
        self._out(f"[{agent.name}] {text}")

    # ------------------------------------------------------------ acting

    def act(self, agent: AslAgent, action: Any) -> bool:
        """An environment action: the environment's ``execute_action`` decides; with no environment it fails."""
        if self.environment is None:
            return False
        try:
            return bool(self.environment.execute_action(agent.name, action))
        except Exception as exc:  # the environment's bug: the action fails, the system goes on
            self.log(agent, f"action {to_text(action)} raised {type(exc).__name__}: {exc}")
            return False

    # ------------------------------------------------------------ messages

    def send(self, sender: AslAgent, to: Any, performative: str, content: Any, *, expects_reply: bool = False,
             in_reply_to: str | None = None) -> str:
        """Queue a message in the receiver's mailbox; its id."""
        name = to.functor if type(to) is Struct else str(to)
        msg_id = f"mid{next(self._ids)}"
        receiver = self.agents.get(name)
        if receiver is None:
            gateway = self.gateway  # an agent outside: a .pfa peer, another process (R32)
            if gateway is None or not gateway.send(sender.name, name, performative, content, msg_id, in_reply_to):
                raise PlanFailed("unknown_receiver", f"there is no agent named {name}")
            if sender.tracer is not None:
                sender.tracer.send(sender, Message(sender.name, name, performative, content, msg_id, in_reply_to))
            return msg_id
        msg = Message(sender.name, name, performative, content, msg_id, in_reply_to)
        receiver.mailbox.append(msg)
        self._poke(receiver)
        if sender.tracer is not None:
            sender.tracer.send(sender, msg)
        return msg_id

    def deliver(self, msg: Message) -> bool:
        """Put a message from outside (the gateway's) in its receiver's mailbox; False when there is no such agent."""
        receiver = self.agents.get(msg.receiver)
        if receiver is None:
            return False
        receiver.mailbox.append(msg)
        return True

    def handle_message(self, agent: AslAgent, msg: Message) -> None:
        """What the receiver does with one message, as Jason's ``applyProcMsg``.

        A reply an intention waits for binds its answer. A ``tell``, ``achieve``
        or ``signal`` of a literal is taken at once while the agent has no plan
        of its own for ``+!kqml_received``; any other message becomes the event
        ``+!kqml_received(Sender, Performative, Content, MsgId)``: a plan of the
        agent's own that is relevant and applicable takes it, else (when the
        event is selected) Jason's default plan for it (:mod:`.kqml`).
        """
        if msg.in_reply_to is not None and self._answer(agent, msg):
            return
        if not agent.user_kqml and msg.performative in kqml.AT_ONCE and type(msg.content) is Struct:
            kqml.act(self, agent, msg)
            return
        lit = Struct("kqml_received", (Struct(msg.sender), Struct(msg.performative), msg.content, Struct(msg.msg_id)))
        if agent.waiting:
            agent.wake_on_event("+", "achieve", lit)
        agent.events.append(kqml.MessageEvent(lit, msg))

    def default_plan(self, agent: AslAgent, ev: Any) -> None:
        """A message's ``+!kqml_received`` no plan of the agent's own takes: Jason's default plan (:mod:`.kqml`)."""
        kqml.default_plan(self, agent, ev)

    def reply_false(self, agent: AslAgent, msg: Message) -> None:
        self._reply(agent, msg, "tell", Struct("false"))

    def _reply(self, agent: AslAgent, msg: Message, performative: str, content: Any) -> None:
        asker = self.agents.get(msg.sender)
        if asker is None:
            if self.gateway is not None:  # an ask from outside: answered through the gateway (R32)
                try:
                    self.gateway.send(agent.name, msg.sender, performative, content, f"mid{next(self._ids)}",
                                      msg.msg_id)
                except PlanFailed as exc:
                    self.log(agent, f"cannot answer {msg.sender}: {exc}")
            return
        reply = Message(agent.name, msg.sender, performative, content, f"mid{next(self._ids)}", msg.msg_id)
        asker.mailbox.append(reply)
        if agent.tracer is not None:
            agent.tracer.send(agent, reply)
        self._poke(asker)

    def _answer(self, agent: AslAgent, msg: Message) -> bool:
        """A reply to an ask an intention waits for: bind its answer and let it go on."""
        for it in list(agent.waiting):
            sus = it.waiting
            if sus is None or sus.reply is None or sus.reply[0] != msg.in_reply_to:
                continue
            im = it.stack[-1]
            content = msg.content
            if type(content) is Struct and content != Struct("false"):
                content = nest_source(content, Struct(msg.sender))
            elif type(content) is tuple and msg.performative == "tellHow":  # askHow: plans, source(sender)
                content = kqml.answered_plans(content, Struct(msg.sender))
            elif type(content) is tuple:  # askAll: each answer with its nested source
                content = tuple(nest_source(c, Struct(msg.sender)) if type(c) is Struct else c for c in content)
            e = unify(sus.reply[1], content, im.env)
            agent.waiting.remove(it)
            it.waiting = None
            if e is None:
                agent.fail(it, PlanFailed("ia_failed", f"the answer {to_text(msg.content)} does not unify"))
                return True
            im.env = e
            agent.clear(it)
            return True
        if msg.performative == "tell" and msg.in_reply_to is not None:
            content = msg.content
            if type(content) is Struct and content != Struct("false"):
                agent.add_belief(nest_source(content, Struct(msg.sender)), None)
            return True
        return False

    # ------------------------------------------------------------ time

    def at(self, agent: AslAgent, when: float, pattern: tuple) -> None:
        """Post the event ``pattern`` to ``agent`` at time ``when`` (``.at``)."""
        self._timers.append((when, next(self._ids), agent.name, pattern))
        self._timers.sort(key=lambda t: (t[0], t[1]))

    def call_at(self, when: float, fn: Callable[[], None]) -> None:
        """Call ``fn`` at the first cycle at or after time ``when`` (a goal's hard deadline)."""
        self._timers.append((when, next(self._ids), None, fn))
        self._timers.sort(key=lambda t: (t[0], t[1]))

    def _fire_timers(self) -> bool:
        now = self.clock.now()
        fired = False
        while self._timers and self._timers[0][0] <= now:
            _, _, name, what = self._timers.pop(0)
            if name is None:
                what()
                fired = True
                continue
            op, kind, lit = what
            agent = self.agents.get(name)
            if agent is not None:
                agent.events.append(Event(op, kind, add_source(lit, Struct("source", (Struct("self"),)))))
                fired = True
        return fired

    def next_wake(self) -> float | None:
        times = [a.next_wake() for a in self.agents.values()]
        times = [t for t in times if t is not None]
        if self._timers:
            times.append(self._timers[0][0])
        return min(times) if times else None

    # ------------------------------------------------------------ running

    def stop(self) -> None:
        """``.stopMAS``: the run ends after this cycle."""
        self._stopped = True

    @property
    def stopped(self) -> bool:
        return self._stopped

    def round(self) -> bool:
        """One round from outside :meth:`run` (a member of a mixed system): every agent may take its cycle."""
        rounds = self._schedule()
        rounds.poke_all()  # (events may have reached agents by other ways than send and the gateway)
        return self._round(rounds)

    def _schedule(self) -> Rounds:
        """The rounds' schedule, made again when agents came or went."""
        rounds = self._rounds
        if rounds is None:
            rounds = self._rounds = Rounds(list(self.agents.values()))
            rounds.sealed = self._sealed
        rounds.every = self.environment is not None
        return rounds

    def _round(self, rounds: Rounds) -> bool:
        """What the gateway brought, the timers due, then a cycle of each agent due; True when one did something."""
        gateway = self.gateway
        did = gateway.drain() if gateway is not None else False
        if self._timers and self._fire_timers():
            rounds.poke_all()
        did = rounds.run_round(self) or did
        self.rounds += 1
        return did

    def has_work(self) -> bool:
        """Something for the next round: an agent's event, message or running intention."""
        gateway = self.gateway
        return (gateway is not None and gateway.has_pending()) or any(
            a.has_work() for a in self.agents.values() if not a.stopped)

    def shutdown(self) -> None:
        """The end of a run: the environment's ``stop()``, and the gateway's transports closed."""
        if self.environment is not None:
            self.environment.stop()
        if self.gateway is not None:
            self.gateway.close()

    def run(self, *, max_cycles: int | None = None, until: float | None = None,
            wall_timeout: float | None = None) -> str:
        """Run until ``.stopMAS``, quiescence (nothing left to do or wait for), a cycle limit or a time; why it ended.

        Each round gives a cycle to each agent in turn that may do something
        (:mod:`.schedule`): an idle agent's cycle would do nothing. After
        ``wall_timeout`` seconds of wall time the run ends with ``"timeout"``
        (a wait on a real clock is cut short for it).
        """
        with gc_frozen():  # (the agents, loaded before, are not looked at by each full collection of the run)
            return self._run(max_cycles, until, wall_timeout)

    def _run(self, max_cycles: int | None, until: float | None, wall_timeout: float | None) -> str:
        cycles = 0
        wall_end = None if wall_timeout is None else time.monotonic() + wall_timeout
        # Agents nobody can reach run private cycles ahead of their turns (ahead.py): not where an agent's
        # state is read between two rounds (a cycle budget, a tracer), nor with anything from outside.
        if (max_cycles is None and self.gateway is None and self.environment is None and self.tracer is None
                and ahead.ENABLED and lone.ENABLED and hot.ENABLED):
            self._sealed = ahead.sealed(list(self.agents.values()))
            self._rounds = None  # (made again with them)
        try:
            while not self._stopped:
                if wall_end is not None and time.monotonic() >= wall_end:
                    return "timeout"
                rounds = self._schedule()
                did = self._round(rounds)
                cycles += 1
                alone = rounds.alone() if did and self.gateway is None and not self._timers else None
                if alone is not None and not self._stopped:  # one agent at work: its rounds back to back
                    budget = None if max_cycles is None else max_cycles - cycles
                    if wall_end is not None:  # (back to the loop now and then, to see the time)
                        budget = _ALONE_CHUNK if budget is None else min(budget, _ALONE_CHUNK)
                    n, did = run_alone(self, rounds, alone, budget)
                    cycles += n
                    self.rounds += n
                if max_cycles is not None and cycles >= max_cycles:
                    return "cycles"
                if did:
                    continue
                wake = self.next_wake()
                if wake is None:
                    return "quiet"
                if until is not None and wake > until:
                    return "time"
                if wall_end is not None and not self.clock.virtual:  # (a virtual clock's jump takes no wall time)
                    wake = min(wake, self.clock.now() + max(0.0, wall_end - time.monotonic()))
                self._sleep_until(wake)
                if self._rounds is not None:
                    self._rounds.poke_all()
        finally:
            self._rounds = self._sealed = None
        if self.environment is not None:
            self.environment.stop()
        return "stopped"

    def _poke(self, agent: AslAgent) -> None:
        """Something reached ``agent`` from outside its own cycle: it takes a turn again."""
        if self._rounds is not None:
            self._rounds.poke(agent)

    def _fault(self, agent: AslAgent, exc: Exception) -> None:
        it = agent.current
        self.log(agent, f"internal error ({type(exc).__name__}: {exc}); "
                        f"{'its intention is dropped' if it is not None else 'the cycle is skipped'}")
        if it is not None:
            agent.drop_intention(it)
            agent.current = None

    def _sleep_until(self, t: float) -> None:
        clock = self.clock
        if clock.virtual:
            clock.advance_to(t)
        else:
            clock.sleep(max(0.0, t - clock.now()))
