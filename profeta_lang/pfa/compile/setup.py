"""The set-up lines of a program: sensors, initial beliefs and initial goals."""

from __future__ import annotations

import difflib
import inspect
from typing import Any

from ...core import ir
from ...core.ir import DeclKind
from ...core.terms import Var
from ..syntax import tree as S
from .model import KIND_WORDS, Unit, atom_name_of, kind_of_class

#: The declaration each performative's name needs (for the hint of an undeclared one).
ACCEPT_KIND = {"tell": "belief", "untell": "belief", "ask": "belief", "signal": "reactor", "achieve": "goal"}


class SetupLines:
    """Part of :class:`~.compiler.Compiler`: ``sensor``, ``believe``, ``achieve`` and ``PROFETA.*`` lines."""

    def _setup(self, st: Any, unit: Unit) -> None:
        if isinstance(st, S.Accept):
            return self._accept(st)
        if isinstance(st, S.Ros2):
            return self._ros2_emit(st, unit)
        if isinstance(st, S.ProfetaCall):
            method = st.method
            if method in ("start", "run"):
                self.warning(
                    f"`PROFETA.{method}()` is not needed in a .pfa file; this line is ignored",
                    st.span,
                    "`profeta run FILE.pfa` starts and runs the program",
                )
                return
            if method in ("assert_belief", "add_belief", "achieve", "add_sensor"):
                if len(st.args) != 1 or not isinstance(st.args[0], S.Call):
                    self.fail(f"`PROFETA.{method}` takes one belief, goal or sensor: `PROFETA.{method}(name(...))`", st.span)
                call = st.args[0]
                if method == "achieve":
                    return self._setup(S.AchieveLine(call, call.span), unit)
                if method == "add_sensor":
                    return self._setup(S.SensorLine(call, call.span), unit)
                return self._setup(S.Believe(call, call.span), unit)
            self.fail(
                f"`PROFETA.{method}` is not available in a .pfa file",
                st.span,
                "use `believe b(...)`, `achieve g(...)` or `sensor S(...)`",
            )
        if isinstance(st, S.SensorLine):
            call = st.call
            cls = unit.namespace.get(call.name)
            ent = self.entities.get(call.name)
            if kind_of_class(cls) != DeclKind.SENSOR:
                cls = ent.cls if ent is not None and ent.kind == DeclKind.SENSOR else None
            if cls is None:
                if ent is not None:
                    self.fail(f"`{call.name}` is {KIND_WORDS[ent.kind]}, not a sensor", call.name_span, None, "kind")
                close = difflib.get_close_matches(
                    call.name, [n for n, e in self.entities.items() if e.kind == DeclKind.SENSOR], n=1
                )
                self.fail(
                    f"unknown sensor `{call.name}`",
                    call.name_span,
                    f"did you mean `{close[0]}`?" if close else "sensors are Python classes: import the module that defines it",
                    "undeclared",
                )
            args = tuple(self.value_of(a, {}, unit) for a in call.args)
            try:
                inspect.signature(cls).bind(*args)
            except TypeError as exc:
                self.fail(f"`{call.name}(...)`: {exc}", call.name_span, "see the sensor's __init__ in its Python module", "arity")
            except ValueError:
                pass  # no signature to check
            self.setup.append(ir.SensorSpec(cls.__name__, cls, args, call.span))
            return
        if isinstance(st, S.Believe):
            call = st.call
            ent = self.entity_for(call, {}, "believe")
            if not ent.is_belief:
                self.fail(
                    f"`{call.name}` is {KIND_WORDS[ent.kind]}; `believe` takes a belief",
                    call.name_span,
                    f"to pursue a goal at start write `achieve {call.name}(...)`" if ent.kind == DeclKind.GOAL else None,
                    "kind",
                )
            atom = self.atom_of(call, ent, {}, unit)
            self._require_ground(atom, call, "an initial belief")
            self.setup.append(ir.InitialBelief(atom, ent.belief_kind))
            return
        if isinstance(st, S.AchieveLine):
            call = st.call
            ent = self.entity_for(call, {}, "trigger")
            if ent.kind != DeclKind.GOAL:
                self.fail(
                    f"`{call.name}` is {KIND_WORDS[ent.kind]}; `achieve` takes a goal",
                    call.name_span,
                    f"for an initial belief write `believe {call.name}(...)`" if ent.is_belief else None,
                    "kind",
                )
            atom = self.atom_of(call, ent, {}, unit)
            self._require_ground(atom, call, "an initial goal")
            self.setup.append(ir.InitialGoal(atom))

    def _accept(self, st: S.Accept) -> None:
        """``accept tell pallet/2 ...``: each item names a declared entity of the right kind and arity (R23)."""
        for performative, item in st.items:
            ent = self.entities.get(item.name)
            if ent is None:
                close = self._accepted_like(item.name, performative == "achieve")
                self.error(f"`accept {performative} {item.name}/...`: `{item.name}` is not declared",
                           item.span, f"did you mean `{close}`?" if close else
                           f"declare it first: `{ACCEPT_KIND[performative]} {item.name}/{item.arity}`",
                           "undeclared")
                continue
            wanted_goal = performative == "achieve"
            if wanted_goal != (ent.kind == DeclKind.GOAL) or not (wanted_goal or ent.is_belief):
                self.error(f"`accept {performative} {item.name}`: `{item.name}` is {KIND_WORDS[ent.kind]}; "
                           f"{performative} takes {'a goal' if wanted_goal else 'a belief'}", item.span, None, "kind")
                continue
            if item.arity is None or item.arity < 0:
                self.error(f"`accept {performative} {item.name}` needs its arity: `{item.name}/N`", item.span, None, "arity")
                continue
            if ent.arity is not None and ent.arity != item.arity:
                self.error(f"`{item.name}` takes {ent.arity} argument{'s' if ent.arity != 1 else ''}, "
                           f"but it is accepted with {item.arity}", item.span,
                           f"see its declaration at {ent.span}" if ent.span else None, "arity")
                continue
            self.setup.append(ir.Accept(performative, atom_name_of(ent.cls), item.arity, st.senders, item.span))

    def _accepted_like(self, name: str, goal: bool) -> str | None:
        """The declared name closest to a misspelled ``name`` of an accept line: of its kind first (a goal or a belief)."""
        fitting = [n for n, e in self.entities.items() if (e.kind == DeclKind.GOAL) == goal and (goal or e.is_belief)]
        close = difflib.get_close_matches(name, fitting, n=1, cutoff=0.75) or difflib.get_close_matches(
            name, list(self.entities), n=1, cutoff=0.75)
        return close[0] if close else None

    def _require_ground(self, atom: ir.Atom, call: S.Call, what: str) -> None:
        for arg, node in zip(atom.args, call.args):
            if type(arg) is Var:
                self.fail(
                    f"{what} takes constants only; \"{arg.name}\" is a variable",
                    getattr(node, "span", call.span),
                    None,
                    "ground",
                )

