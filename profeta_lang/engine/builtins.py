"""Built-in actions and the ``start`` reactor (docs/semantics.md, "Built-ins").

Every program can use these without declaring them, in both front ends.
"""

from __future__ import annotations

import sys
from typing import Any

from ..core.entities import Action, Belief, BeliefChange, Reactor
from ..core.errors import PlanFailure
from ..core.ir import ActionCall, SetStage, Span, Trigger, Wait
from ..core.terms import Var, to_term

__all__ = [
    "start",
    "action_failed",
    "ask_failed",
    "stopping",
    "sensor_failing",
    "show",
    "show_line",
    "halt",
    "fail",
    "nop",
    "wait_seconds",
    "after",
    "every",
    "cancel_timer",
    "send",
    "broadcast",
    "peer",
    "source",
    "set_stage",
    "wait",
    "BUILTIN_ACTIONS",
    "BUILTIN_BELIEFS",
]


class start(Reactor):
    """Asserted by ``set_stage`` (R08): triggers a stage's start-up plan."""

    __slots__ = ()


class action_failed(Reactor):
    """``action_failed(Name, Args, Error)``: an AsyncAction raised (R19).

    ``Name`` is the action's name, ``Args`` the tuple of its arguments,
    ``Error`` the exception as ``"Type: message"``. Raised at the next cycle
    after the failure, on every clock: ``+action_failed("move_to", "_", "E") >> [...]``.
    """

    __slots__ = ()


class ask_failed(Reactor):
    """``ask_failed(To, Name, Reason)``: this agent's ``ask`` of ``Name`` to ``To`` got no answer (R35).

    ``Reason`` is ``"refused"`` (``To`` does not accept that ask), ``"timeout"``
    (no answer within the engine's ``ask_timeout`` seconds) or
    ``"unreachable"`` (no agent ``To`` when it was sent, or ``To`` left before
    answering): ``+ask_failed("P", "pallet", "Why") >> [...]``.
    """

    __slots__ = ()


class stopping(Reactor):
    """``stopping(Why)``: the agent stops; its plans run before anything closes (R37).

    Raised once when the engine shuts down, before the sensor threads stop
    and the ``stop()`` hooks (R20) run: ``+stopping("Why") >> [ drive(0, 0) ]``
    publishes a zero velocity while the ROS 2 node is still open. ``Why`` is
    ``"halt"``, ``"interrupt"`` (Ctrl-C), ``"terminate"`` (SIGTERM),
    ``"limit"``, ``"idle"``, ``"error"`` or ``"end"``. Its plans run alone
    (no sensor, input or timer meanwhile), within the engine's
    ``stop_time_limit`` seconds (2 by default).
    """

    __slots__ = ()


class sensor_failing(Belief):
    """``sensor_failing(Name)``: the sensor of class ``Name`` raises when polled (R22).

    Asserted at its first failure, retracted when it answers again, so
    ``+sensor_failing("Lidar") >> [stop_robot()]`` and ``-sensor_failing(...)`` react to both.
    """

    __slots__ = ()


class peer(Belief):
    """``peer(Name)``: the agent ``Name`` can be reached (R23); asserted when it joins, retracted when it leaves."""

    __slots__ = ()


class source(Belief):
    """``source(Sender)``: holds, while plans are chosen, for an event a peer's message raised (R23).

    In a context: ``+order("P") / source("S") >> [ ..., send("S", "tell", "taken", "P") ]``.
    """

    __slots__ = ()


def _prefix(action: Action) -> str:
    """What an agent of a system writes before its output (``[r1] ``); nothing for a lone engine.

    Nothing either when standard output writes each agent's prefix itself
    (a system run by ``profeta run``: :mod:`profeta_lang.agents.output`).
    """
    if getattr(sys.stdout, "prefixes_agents", False):
        return ""
    return getattr(action.engine, "output_prefix", "")


class show(Action):
    """``show(a, b, ...)``: print ``str()`` of each argument joined by spaces, no newline."""

    def execute(self) -> None:
        sys.stdout.write(_prefix(self) + " ".join(str(a) for a in self.args))
        sys.stdout.flush()


class show_line(Action):
    """``show_line(a, b, ...)``: like ``print(a, b, ...)``, flushed."""

    def execute(self) -> None:
        sys.stdout.write(_prefix(self) + " ".join(str(a) for a in self.args) + "\n")
        sys.stdout.flush()


class halt(Action):
    """``halt()`` or ``halt(N)``: stop the engine at once; ``run()`` returns (R16).

    ``N`` (default 0) becomes the engine's ``exit_status``, the exit code of ``profeta run``.
    """

    def execute(self) -> None:
        self.engine.halt(int(self[0]) if self.args else 0)


class fail(Action):
    """``fail()`` or ``fail("why")``: make the running goal fail (R12)."""

    def execute(self) -> None:
        raise PlanFailure(" ".join(str(a) for a in self.args) if self.args else "fail() called")


class nop(Action):
    """``nop()``: do nothing."""

    def execute(self) -> None:
        return None


class wait_seconds(Action):
    """``wait_seconds(S)``: let S seconds pass on the engine's clock (virtual time in simulations).

    It blocks the whole agent, as in the paper: no sensor is polled and no
    event handled meanwhile. To wait without going blind, use a timer:
    ``after(S, "name")``.
    """

    def execute(self) -> None:
        seconds = float(self[0])
        if not 0 <= seconds < float("inf"):
            raise ValueError(f"wait_seconds needs a finite, non-negative number of seconds, got {self[0]!r}")
        self.engine.clock.sleep(seconds)


class after(Action):
    """``after(S, "name", args...)``: assert ``name(args...)`` in S seconds on the engine's clock (R17).

    Nothing blocks meanwhile: sensors are polled and events handled; the
    belief (a reactor unless ``name`` is declared otherwise) is asserted at
    the start of the first cycle at or after that time. ``cancel_timer("name")``
    cancels it. Deterministic on a virtual clock.
    """

    def execute(self) -> None:
        if len(self.args) < 2:
            raise ValueError('after needs a delay and a belief name: after(2.5, "resume")')
        self.engine.add_timer(_seconds(self[0], "after"), self[1], tuple(self.args[2:]))


class every(Action):
    """``every(S, "name", args...)``: assert ``name(args...)`` every S seconds, the first in S seconds (R17).

    A ticker on the engine's clock; ticks that a long cycle missed are not
    made up (the next comes at the next multiple of S). ``cancel_timer("name")`` stops it.
    """

    def execute(self) -> None:
        if len(self.args) < 2:
            raise ValueError('every needs a period and a belief name: every(1.0, "tick")')
        self.engine.add_timer(_seconds(self[0], "every"), self[1], tuple(self.args[2:]), every=True)


class cancel_timer(Action):
    """``cancel_timer("name")``: cancel every waiting ``after``/``every`` timer of ``name`` (R17)."""

    def execute(self) -> None:
        if len(self.args) != 1:
            raise ValueError('cancel_timer takes the belief name of the timers: cancel_timer("resume")')
        self.engine.cancel_timers(self[0])


class send(Action):
    """``send(To, Performative, Name, args...)``: send a message to the agent named ``To`` (R23).

    ``Performative`` is ``"tell"``, ``"untell"``, ``"achieve"``, ``"signal"``
    or ``"ask"``; ``Name(args...)`` the belief or goal. The arguments must be
    JSON values (strings, numbers, booleans, None, lists, tuples); in an
    ``ask`` an argument may be left unbound (``"X"`` or ``"_"``), to match
    anything in the receiver's KB. A send that reaches nobody is a warning.
    """

    _profeta_open_args = True  # an ask may leave arguments unbound (see steps.open_arg_recipe)

    def execute(self) -> None:
        args = self._args
        if len(args) < 3:
            raise ValueError('send needs an agent, a performative and a name: send("r2", "tell", "ready")')
        self._engine.send_message(args[0], args[1], args[2], args[3:])


class broadcast(Action):
    """``broadcast(Performative, Name, args...)``: send a message to every peer (R23)."""

    _profeta_open_args = True

    def execute(self) -> None:
        if len(self.args) < 2:
            raise ValueError('broadcast needs a performative and a name: broadcast("signal", "hello")')
        self.engine.send_message(None, self[0], self[1], tuple(self.args[2:]))


def _seconds(value: Any, who: str) -> float:
    try:
        seconds = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{who} needs a number of seconds, got {value!r}") from None
    if not 0 <= seconds < float("inf"):
        raise ValueError(f"{who} needs a finite, non-negative number of seconds, got {value!r}")
    return seconds


def set_stage(name: Any, *, span: Span | None = None) -> SetStage:
    """``set_stage("s")`` in a plan body: enter stage ``s`` (R08)."""
    return SetStage(to_term(name), span)


def wait(what: Any, timeout: Any = None, *, span: Span | None = None) -> Wait:
    """``wait(...)`` in a plan body: this intention waits, while the engine goes on with the others (R24, R25).

    * ``wait(+arrived("W"), 30)``: until an event that matches ``+arrived(W)``
      is taken (its bindings flow into the rest of the body), or fail after
      30 s of the engine's clock; ``wait(-b(...))`` waits for a retraction;
      without a limit it waits as long as it takes;
    * ``wait(go_to("W"), 30)``: run the AsyncAction ``go_to`` and wait for its
      end; it fails when the action raises, or after 30 s (then the action's
      ``cancel()`` runs);
    * ``wait(2.5)``: let 2.5 s pass for this intention only (``wait_seconds``
      blocks the whole agent).

    A time is a number of seconds above 0, or a variable bound when the step runs.
    """
    if isinstance(what, BeliefChange):
        belief = what.belief
        return Wait(event=Trigger(what.kind, belief.atom(), belief.kind), timeout=_wait_time(timeout, "the limit of wait"),
                    span=span)
    if isinstance(what, Action):
        if not getattr(type(what), "_profeta_async", False):
            raise TypeError(f"wait({what!r}): {what.name} is not an AsyncAction, so it has ended before the plan goes on; "
                            "call it without wait, or make it an AsyncAction")
        return Wait(action=ActionCall(what.atom(), type(what)), timeout=_wait_time(timeout, "the limit of wait"), span=span)
    if isinstance(what, Belief):
        raise TypeError(f"wait({what!r}): wait for an event, +{what!r} (asserted) or -{what!r} (retracted)")
    if timeout is not None:
        raise TypeError(f"wait({what!r}, {timeout!r}): a plain wait takes one argument, the time to let pass")
    return Wait(timeout=_wait_time(what, "wait"), span=span)


def _wait_time(value: Any, what: str) -> Any:
    """A wait's time as the IR holds it: a variable, or a number of seconds above 0 (checked when written)."""
    if value is None:
        return None
    term = to_term(value)
    if type(term) is Var:
        return term
    if isinstance(term, bool) or not isinstance(term, (int, float)) or not 0 < term < float("inf"):
        raise ValueError(f"{what} needs a positive number of seconds, got {value!r}")
    return term


#: name -> class of every built-in action (the .pfa compiler resolves names here).
BUILTIN_ACTIONS: dict[str, type[Action]] = {
    cls.__name__: cls
    for cls in (show, show_line, halt, fail, nop, wait_seconds, after, every, cancel_timer, send, broadcast)
}

#: name -> (class, arity) of every built-in belief and reactor.
BUILTIN_BELIEFS: dict[str, tuple[type[Belief], int]] = {
    "start": (start, 0),
    "action_failed": (action_failed, 3),
    "ask_failed": (ask_failed, 3),
    "stopping": (stopping, 1),
    "sensor_failing": (sensor_failing, 1),
    "peer": (peer, 1),
    "source": (source, 1),
}
