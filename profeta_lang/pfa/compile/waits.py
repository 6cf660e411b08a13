"""Compiling ``wait(...)`` steps (R24, R25), and checking the names that timers assert (R17).

``wait(+arrived("W"), 30)``, ``wait(-b(...))``, ``wait(go_to("W"), 30)`` and
``wait(2.5)`` become :class:`~profeta_lang.core.ir.Wait` steps; a time written
as a literal must be a positive number of seconds. ``after(S, "name", ...)``,
``every(S, "name", ...)`` and ``cancel_timer("name")`` must name a declared
belief (a reactor, usually) with the arity the timer gives it: a misspelled
timer would otherwise never fire any plan.
"""

from __future__ import annotations

import difflib
from typing import Any

from ...core import ir
from ...core.ir import DeclKind, TriggerKind
from ...core.terms import Var
from ...engine import builtins as pb
from ..syntax import tree as S
from .model import KIND_WORDS, Unit

__all__ = ["WaitSteps", "TIMERS"]

#: The built-in timers, and where in their arguments the name of what they assert is.
TIMERS = {pb.after: 1, pb.every: 1, pb.cancel_timer: 0}

_BELIEF_KINDS = (DeclKind.REACTOR, DeclKind.BELIEF, DeclKind.SINGLETON)


class WaitSteps:
    """Part of :class:`~.compiler.Compiler`: ``wait`` steps and timer names."""

    def wait_step(self, call: S.Call, unit: Unit, env: dict) -> ir.Wait:
        """``wait(...)`` written in a body, as an IR step (R24, R25)."""
        args = call.args
        if not 1 <= len(args) <= 2:
            self.fail(f"`wait` takes one or two arguments, not {len(args)}", call.name_span,
                      'wait(+event(...), seconds), wait(async_action(...), seconds) or wait(seconds)', "arity")
        what = args[0]
        timeout = self._wait_time(args[1], unit, env, "the limit of `wait`") if len(args) == 2 else None
        step = self._wait_of(call, what, timeout, unit, env)
        if type(step.timeout) is Var:  # where the check points at a timeout no step binds
            self.arg_spans[id(step)] = (getattr(args[-1], "span", None),)
        return step

    def _wait_of(self, call: S.Call, what: Any, timeout: Any, unit: Unit, env: dict) -> ir.Wait:
        args = call.args
        if isinstance(what, S.Signed):
            ent = self.entity_for(what.call, env, "wait")
            if not ent.is_belief:
                self.fail(f"`wait({what.sign}{what.call.name}(...))`: `{what.call.name}` is {KIND_WORDS[ent.kind]}; "
                          "wait takes a belief event", what.span,
                          f"to wait for an action's end, write `wait({what.call.name}(...))`"
                          if ent.kind == DeclKind.ACTION else None, "kind")
            atom = self.atom_of(what.call, ent, env, unit)
            kind = TriggerKind.ADD if what.sign == "+" else TriggerKind.DEL
            return ir.Wait(event=ir.Trigger(kind, atom, ent.belief_kind), timeout=timeout, span=call.span)
        if isinstance(what, S.Call):
            ent = self.entity_for(what, env, "wait")
            if ent.is_belief:
                self.fail(f"`wait({what.name}(...))`: `{what.name}` is {KIND_WORDS[ent.kind]}; wait for its event",
                          what.span, f"write `wait(+{what.name}(...))` (asserted) or `wait(-{what.name}(...))` (retracted)",
                          "kind")
            if ent.kind != DeclKind.ACTION:
                self.fail(f"`wait({what.name}(...))`: `{what.name}` is {KIND_WORDS[ent.kind]}; wait takes a belief "
                          "event, an AsyncAction or a number of seconds", what.span, None, "kind")
            if not getattr(ent.cls, "_profeta_async", False):
                self.fail(f"`wait({what.name}(...))`: `{what.name}` is not an AsyncAction, so it has ended before the "
                          "plan goes on", what.span, f"call it without wait: `{what.name}(...)`", "kind")
            atom = self.atom_of(what, ent, env, unit)
            return ir.Wait(action=ir.ActionCall(atom, ent.cls), timeout=timeout, span=call.span)
        if timeout is not None:
            self.fail("a plain `wait` takes one argument, the seconds to let pass", args[1].span,
                      "to wait for an event with a limit, write `wait(+event(...), seconds)`", "arity")
        return ir.Wait(timeout=self._wait_time(what, unit, env, "`wait`"), span=call.span)

    def _wait_time(self, node: Any, unit: Unit, env: dict, what: str) -> Any:
        """A wait's time: a variable, or a positive number of seconds (a constant's value too)."""
        value = self.term_of(node, env, unit)
        if type(value) is Var:
            if value.name == "_":
                self.fail(f"{what} cannot be `_`", getattr(node, "span", None), "give a number of seconds", "kind")
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < float("inf"):
            self.fail(f"{what} needs a positive number of seconds, not {value!r}", getattr(node, "span", None),
                      'a number above 0, or a variable bound before the step ("T")', "kind")
        return value

    def check_timer(self, atom: ir.Atom, cls: type, span: Any) -> None:
        """The name a timer asserts is a declared belief with the timer's arity (R17)."""
        at = TIMERS[cls]
        if len(atom.args) <= at:
            return  # too few arguments: the action says so when it runs
        name = atom.args[at]
        if not isinstance(name, str) or type(name) is Var:
            return  # given by a variable: known when the step runs
        word = cls.__name__
        ent = self.entities.get(name)
        if ent is None:
            declared = [n for n, e in self.entities.items() if e.kind in _BELIEF_KINDS]
            close = difflib.get_close_matches(name, declared, n=1, cutoff=0.6)
            arity = len(atom.args) - at - 1 if cls is not pb.cancel_timer else 0
            self.error(f'`{word}` names "{name}", which is no declared reactor: the timer would assert a belief '
                       "no plan can react to", span,
                       f"did you mean `{close[0]}`?" if close else f"declare it: `reactor {name}/{arity}`", "undeclared")
            return
        if ent.kind not in _BELIEF_KINDS:
            self.error(f'`{word}` names "{name}", which is {KIND_WORDS[ent.kind]}: a timer asserts a belief (a reactor)',
                       span, f"see its declaration at {ent.span}" if ent.span else None, "kind")
            return
        if cls is not pb.cancel_timer and ent.arity is not None and ent.arity != len(atom.args) - at - 1:
            given = len(atom.args) - at - 1
            self.error(f'`{word}` asserts {name} with {given} argument{"s" if given != 1 else ""}, but it takes '
                       f"{ent.arity}", span, f"see its declaration at {ent.span}" if ent.span else None, "arity")
