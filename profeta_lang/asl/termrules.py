"""The rules of the ``.asl`` grammar that make terms: formulas, arithmetic, literals, variables, lists.

A mixin of :class:`~.build.Builder`, which holds what these read: the
clause's variables (``scope``), the functions known (``functions``) and
``_span``. Every method takes Lark's ``meta`` and the rule's children.
"""

from __future__ import annotations

from typing import Any

from lark import Token, Transformer, v_args

from ..engine.asl.terms import (
    FALSE,
    TRUE,
    AnnotVar,
    Arith,
    Formula,
    Partial,
    Struct,
    Var,
)
from .errors import BuildError, Unsupported
from .values import _Annots, _Args, _Namespace, _Tail, number, string

__all__ = ["TermRules", "is_internal"]


def is_internal(functor: str) -> bool:
    """Jason's test: a functor with a dot (``.print``, ``mylib.act``), unless quoted."""
    return "." in functor and not functor.startswith("'")


@v_args(meta=True)
class TermRules(Transformer):
    """Terms from the tree: the part of the builder (a Lark transformer) that knows no plans."""

    scope: dict
    functions: dict

    # ------------------------------------------------------------ formulas and arithmetic

    def or_(self, meta, c):
        return Formula("|", (c[0], c[1]))

    def and_(self, meta, c):
        return Formula("&", (c[0], c[1]))

    def not_(self, meta, c):
        return Formula("not", (c[0],))

    def relation(self, meta, c):
        return Formula(c[1], (c[0], c[2]))

    def relop(self, meta, c):
        return str(c[0])

    def _arith(op: str):  # noqa: N805 (a factory used in the class body)
        def build(self, meta, c):
            return Arith(op, (c[0], c[-1]))  # (`div` and `mod` are kept tokens between the two)

        build.__name__ = op
        return build

    add, sub, mul, fdiv = _arith("+"), _arith("-"), _arith("*"), _arith("/")
    idiv, imod, pow = _arith("div"), _arith("mod"), _arith("**")
    del _arith

    def neg(self, meta, c):
        x = c[0]
        if type(x) in (int, float):
            return -x
        return Arith("neg", (x,))

    def number(self, meta, c):
        return number(str(c[0]))

    def string(self, meta, c):
        return string(str(c[0]))

    string_item = string

    def function(self, meta, c):
        # A literal where a value goes: Jason's arithmetic functions (`math.abs(X)`, `.length(L)`) are computed.
        t = c[0]
        if type(t) is Struct and not t.annots and not t.neg and len(t.args) in self.functions.get(t.functor, ()):
            return Arith(t.functor, t.args)
        return t

    # ------------------------------------------------------------ literals

    def lit(self, meta, c):
        pred = c[-1]
        if len(c) == 2:
            pred = Struct(c[0].prefix + pred.functor, pred.args, pred.annots)
        return pred

    def neg_lit(self, meta, c):
        pred = self.lit(meta, c)
        if is_internal(pred.functor):
            raise BuildError(f"an internal action cannot be negated: `~{pred.functor}`", self._span(meta))
        return Struct(pred.functor, pred.args, pred.annots, True)

    def var_lit(self, meta, c):
        if len(c) == 2 and c[0].prefix:
            raise Unsupported("a variable in a namespace (`ns::X`)", self._span(meta))
        return c[-1]

    def neg_var_lit(self, meta, c):
        raise Unsupported("a negated variable (`~X`)", self._span(meta))

    def true_lit(self, meta, c):
        return TRUE

    def false_lit(self, meta, c):
        return FALSE

    def namespace(self, meta, c):
        name = str(c[0])
        # `default::b` is b; another namespace is kept in the functor, as Jason prints it (`family::brother`).
        return _Namespace("" if name == "default" else name + "::")

    def var_namespace(self, meta, c):
        raise Unsupported("a variable as a namespace (`NS::b`)", self._span(meta))

    def this_namespace(self, meta, c):
        raise Unsupported("the file's own namespace (`::b`)", self._span(meta))

    def pred(self, meta, c):
        functor = c[0]
        args: tuple = ()
        annots: Any = ()
        for x in c[1:]:
            if type(x) is _Args:
                args = x.value
            else:
                annots = x.value
        if annots and is_internal(functor):
            raise BuildError(f"an internal action has no annotations: `{functor}`", self._span(meta))
        return Struct(functor, args, annots)

    def functor(self, meta, c):
        return str(c[0])

    def args(self, meta, c):
        return _Args(tuple(c))

    def annots(self, meta, c):
        return _Annots(c[0])

    def _var(self, name: str) -> Var:
        if name == "_" or (name[0] == "_" and not name[1].isdigit()):
            return Var(name)  # Jason makes each `_` and `_Name` a variable apart
        v = self.scope.get(name)
        if v is None:
            v = self.scope[name] = Var(name)
        return v

    def var(self, meta, c):
        v = self._var(str(c[0]))
        if len(c) > 1:
            return AnnotVar(v, c[1].value)
        return v

    # ------------------------------------------------------------ lists

    def empty_list(self, meta, c):
        return ()

    def list(self, meta, c):
        if c and type(c[-1]) is _Tail:
            items, tail = tuple(c[:-1]), c[-1].value
            if type(tail) is tuple:
                return items + tail
            if type(tail) is Partial:
                return Partial(items + tail.items, tail.tail)
            return Partial(items, tail)
        return tuple(c)

    def list_tail(self, meta, c):
        x = c[0]
        if type(x) is Token:
            x = self._var(str(x))
        return _Tail(x)
