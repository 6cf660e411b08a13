"""Names plans can use: built-ins, Python classes, declarations; looking them up in a plan."""

from __future__ import annotations

import difflib

from ...core import ir
from ...core.entities import Reactor, make_belief_class, make_goal_class
from ...core.ir import DeclKind, Span
from ...engine import builtins as pb
from ..syntax import tree as S
from .model import (
    BELIEF_KINDS,
    KIND_WORDS,
    Entity,
    PlanError,
    atom_name_of,
    describe_value,
    kind_of_class,
)


class Declarations:
    """Part of :class:`~.compiler.Compiler`: the entity table and everything that reads it."""

    def _install_builtins(self) -> None:
        for name, cls in pb.BUILTIN_ACTIONS.items():
            self.entities[name] = Entity(name, DeclKind.ACTION, None, cls, None, "builtin")
        for name, (cls, arity) in pb.BUILTIN_BELIEFS.items():
            kind = DeclKind.REACTOR if issubclass(cls, Reactor) else DeclKind.BELIEF
            self.entities[name] = Entity(name, kind, arity, cls, None, "builtin")

    def _add_python_entity(self, name: str, cls: type, span: Span | None) -> None:
        kind = kind_of_class(cls)
        if kind is None:
            return
        old = self.entities.get(name)
        if old is None:
            arity = getattr(cls, "arity", None)  # a ROS 2 binding's class knows it (docs/ros2.md)
            arity = arity if isinstance(arity, int) and not isinstance(arity, bool) else None
            self.entities[name] = Entity(name, kind, arity, cls, span, "python")
            return
        if old.cls is cls:
            return
        if old.origin == "pfa" and old.kind == kind and getattr(old.cls, "_pfa_made", False):
            # A declaration in a .pfa file adopts the Python class of the same name.
            old.cls = cls
            return
        if old.origin == "builtin":
            return  # a module re-exporting something else under a built-in name: keep the built-in
        where = f" (declared at {old.span})" if old.span else ""
        self.error(
            f"`{name}` is defined twice: as {KIND_WORDS[old.kind]}{where} and by this import",
            span,
            "rename one of them, or import only the names you need: `from module import a, b`",
        )

    def _declare(self, item: S.DeclItem, kind: DeclKind) -> None:
        name = item.name
        if item.arity is None:
            self.error(
                f"the declaration of `{name}` needs its number of arguments",
                item.span,
                f"write `{name}/N`, for example `{name}/0` or `{name}/2`",
                "decl-arity",
            )
            return
        if item.arity < 0:
            self.error(f"the arity of `{name}` must be a whole number", item.span, f"write `{name}/N`", "decl-arity")
            return
        old = self.entities.get(name)
        if old is not None:
            if old.origin == "builtin":
                self.error(f"`{name}` is a built-in {old.kind.value}; it cannot be declared again", item.span)
                return
            if old.kind != kind:
                where = f" at {old.span}" if old.span else ""
                self.error(
                    f"`{name}` is already {KIND_WORDS[old.kind]}{where}; here it is declared as {KIND_WORDS[kind]}",
                    item.span,
                    None,
                    "decl-conflict",
                )
                return
            if old.arity is not None and old.arity != item.arity:
                self.error(
                    f"`{name}` was declared with {old.arity} argument{'s' if old.arity != 1 else ''}"
                    f"{' at ' + str(old.span) if old.span else ''}; here with {item.arity}",
                    item.span,
                    None,
                    "decl-conflict",
                )
                return
            old.arity = item.arity
            if old.origin != "python":
                old.span = old.span or item.span
            return
        if kind == DeclKind.ACTION:
            self.error(
                f"action `{name}` has no implementation",
                item.span,
                "actions are Python classes: import the module that defines it before declaring its arity",
                "undeclared",
            )
            return
        # `_pfa_made`: no Python class behind it (an import of one adopts that, the language server says so).
        if kind == DeclKind.GOAL:
            cls = make_goal_class(name, _pfa_made=True)
        else:
            cls = make_belief_class(name, BELIEF_KINDS[kind], _pfa_made=True)
        self.entities[name] = Entity(name, kind, item.arity, cls, item.span, "pfa")

    def _unknown(self, name: str, span: Span | None, role: str, arity: int | None = None) -> None:
        close = difflib.get_close_matches(name, list(self.entities), n=1, cutoff=0.75)
        n = "N" if arity is None else str(arity)
        if close:
            hint = f"did you mean `{close[0]}`?"
        elif role in ("trigger +", "trigger -", "context", "believe", "body +", "body -"):
            hint = f"declare it: `belief {name}/{n}` (or `singleton`, `reactor`)"
        elif role == "trigger":
            hint = f"declare it: `goal {name}/{n}`"
        elif role == "sensor":
            hint = "sensors are Python classes: import the module that defines it"
        else:
            hint = f"import the Python module that defines the action, or declare a goal: `goal {name}/{n}`"
        self.error(f"unknown name `{name}`: not a declared belief or goal, nor an imported action", span, hint, "undeclared")

    def entity_for(self, call: S.Call, env: dict, role: str) -> Entity:
        """The entity ``call`` names (a group parameter may hold one)."""
        name = call.name
        if name in env:
            value = env[name]
            kind = kind_of_class(value)
            if kind is None:
                self.fail(
                    f"parameter `{name}` holds {describe_value(value)}, which cannot be called",
                    call.name_span,
                    "pass the name of an action, belief or goal for this parameter",
                )
            ent = self._entity_by_class(value)
            return ent
        ent = self.entities.get(name)
        if ent is None:
            if name in self.groups:
                self.fail(
                    f"`{name}` is a plan group; it can only be instantiated on a line of its own",
                    call.name_span,
                )
            self._unknown(name, call.name_span, role, len(call.args))
            raise PlanError
        return ent

    def _entity_by_class(self, cls: type) -> Entity:
        for ent in self.entities.values():
            if ent.cls is cls:
                return ent
        kind = kind_of_class(cls)
        assert kind is not None
        return Entity(atom_name_of(cls), kind, None, cls, None, "python")

    def _check_arity(self, ent: Entity, n: int, span: Span | None) -> None:
        if ent.arity is not None:
            if n != ent.arity:
                plural = "s" if ent.arity != 1 else ""
                self.fail(
                    f"`{ent.name}` takes {ent.arity} argument{plural}, but {n} {'is' if n == 1 else 'are'} given here",
                    span,
                    f"see its declaration at {ent.span}" if ent.span else None,
                    "arity",
                )
            return
        seen = self.used_arity.get(ent.name)
        if seen is None:
            self.used_arity[ent.name] = (n, span)
        elif seen[0] != n and ent.origin != "builtin":  # built-ins (show_line...) take any number
            self.warning(
                f"`{ent.name}` is used with {n} argument{'s' if n != 1 else ''} here, but with {seen[0]} at "
                f"{seen[1]}",
                span,
                f"declare its arity (`{ent.kind.value} {ent.name}/N`) to make this an error",
                "arity",
            )


    def declarations(self) -> tuple[ir.Declaration, ...]:
        out = []
        for ent in self.entities.values():
            if ent.origin == "builtin":
                continue
            out.append(ir.Declaration(atom_name_of(ent.cls), ent.kind, ent.arity, ent.cls, ent.span))
        return tuple(out)

