"""The compiled form of a plan's body steps: opcodes, and recipes that substitute a step's arguments (R14).

Each body step becomes a tuple ``(opcode, IR step, args, recipe, ...)``
(:func:`compile_step`); a recipe is None when the arguments hold no variable,
else a function of the bindings, specialised on where the variables are.
The generated code (:mod:`~profeta_lang.engine.codegen`) writes most
arguments out itself and calls a recipe only where it cannot.
"""

from __future__ import annotations

import operator
from typing import Any

from ..core import ir
from ..core.messages import ANY
from ..core.terms import Var

__all__ = ["Op", "Unground", "arg_recipe", "open_arg_recipe", "substitute", "compile_step", "own_action"]


class Op:
    """Opcodes of compiled body steps (plain ints: the dispatch is on the hot path)."""

    ACTION = 0
    ADD = 1
    DEL = 2
    ACHIEVE = 3
    DROP = 4
    SET_STAGE = 5
    STATEMENT = 6
    WAIT = 7


class Unground(Exception):
    """A body argument is an unbound variable or ``_`` (R14)."""

    def __init__(self, var: str, position: int):
        super().__init__(var, position)
        self.var = var
        self.position = position


def arg_recipe(args: tuple) -> Any:
    """None when ``args`` hold no variable (reuse them as they are), else ``subst(bindings) -> args``.

    The function does what :func:`substitute` does, specialised on where the
    variables are; on a missing binding it lets :func:`substitute` raise.
    """
    if not any(type(a) is Var for a in args):
        return None
    if any(type(a) is Var and a.name == "_" for a in args):
        return lambda bindings: substitute(args, bindings)  # raises Unground (R14)
    if all(type(a) is Var for a in args):
        names = tuple(a.name for a in args)
        if len(names) == 1:
            (only,) = names

            def one(bindings: dict) -> tuple:
                try:
                    return (bindings[only],)
                except KeyError:
                    return substitute(args, bindings)

            return one
        get = operator.itemgetter(*names)

        def each(bindings: dict) -> tuple:
            try:
                return get(bindings)
            except KeyError:
                return substitute(args, bindings)

        return each
    positions = tuple((i, a.name) for i, a in enumerate(args) if type(a) is Var)

    def mixed(bindings: dict) -> tuple:
        out = list(args)
        try:
            for i, name in positions:
                out[i] = bindings[name]
        except KeyError:
            return substitute(args, bindings)
        return tuple(out)

    return mixed


def open_arg_recipe(args: tuple) -> Any:
    """Like :func:`arg_recipe`, but an unbound variable (or ``_``) becomes the wildcard ``ANY``, not a failure.

    For the built-ins that send messages: an ``ask`` leaves arguments open
    (the action itself refuses them in the other performatives, R14).
    """
    if not any(type(a) is Var for a in args):
        return None
    positions = tuple((i, a.name) for i, a in enumerate(args) if type(a) is Var)

    def open_args(bindings: dict) -> tuple:
        out = list(args)
        for i, name in positions:
            out[i] = bindings.get(name, ANY) if name != "_" else ANY
        return tuple(out)

    return open_args


def substitute(args: tuple, bindings: dict) -> tuple:
    """``args`` with every variable replaced by its binding; raises :class:`Unground` (R14)."""
    out = []
    for i, a in enumerate(args):
        if type(a) is Var:
            try:
                if a.name == "_":
                    raise KeyError
                out.append(bindings[a.name])
            except KeyError:
                raise Unground(a.name, i) from None
        else:
            out.append(a)
    return tuple(out)


def own_action(step: tuple) -> tuple:
    impl = step[1].impl
    return (step[0], step[1], step[2], step[3], impl.__new__(impl), step[5])


def compile_step(step: ir.Step, namespace: dict) -> tuple:
    if isinstance(step, ir.ActionCall):
        impl = step.impl
        proto = impl.__new__(impl)
        is_async = getattr(impl, "_profeta_async", False)
        recipe = open_arg_recipe(step.atom.args) if getattr(impl, "_profeta_open_args", False) else arg_recipe(step.atom.args)
        return (Op.ACTION, step, step.atom.args, recipe, proto, is_async)
    if isinstance(step, ir.AddBelief):
        return (Op.ADD, step, step.atom.args, arg_recipe(step.atom.args), step.atom.name, step.kind)
    if isinstance(step, ir.DelBelief):
        return (Op.DEL, step, step.atom.args, arg_recipe(step.atom.args), step.atom.name, step.kind)
    if isinstance(step, ir.Achieve):
        return (Op.ACHIEVE, step, step.atom.args, arg_recipe(step.atom.args), step.atom.name)
    if isinstance(step, ir.DropGoal):
        return (Op.DROP, step, step.atom.args, arg_recipe(step.atom.args), step.atom.name)
    if isinstance(step, ir.SetStage):
        args = (step.stage,)
        return (Op.SET_STAGE, step, args, arg_recipe(args))
    if isinstance(step, ir.Statement):
        return (Op.STATEMENT, step, None)  # the generated code runs it (codegen)
    if isinstance(step, ir.Wait):  # the engine's Waits._wait reads the rest off the IR node
        proto = None if step.action is None else step.action.impl.__new__(step.action.impl)
        return (Op.WAIT, step, None, None, proto)
    raise TypeError(f"not a plan step: {step!r}")
