"""What kind of term a term is, as Jason's ``isAtom``, ``isLiteral``... answer: ``.atom .type`` and the rest.

Jason's classes decide, and they are not always what the names suggest: a
list is a structure but not a literal; ``~b`` is a literal but not an atom;
``a[x]`` is not an atom either (it has annotations); an arithmetic expression
still unevaluated is a number. The predicates below take resolved terms.
"""

from __future__ import annotations

from typing import Any, Callable

from ..terms import Arith, Formula, Partial, PlanTerm, Struct, Var, atom, is_ground
from .collection_terms import AslMap, AslQueue, AslSet
from .registry import each, internal, resolved

__all__ = [
    "is_number", "is_string", "is_list", "is_atom", "is_literal", "is_structure", "is_var", "type_names",
]


def is_number(t: Any) -> bool:
    """``isNumeric``: a number, or an arithmetic expression (Jason's ``ArithExpr`` is a number term)."""
    tt = type(t)
    return tt is int or tt is float or tt is Arith


def is_string(t: Any) -> bool:
    return type(t) is str


def is_list(t: Any) -> bool:
    """``isList``: ``[...]``, with or without a tail."""
    return type(t) is tuple or type(t) is Partial


def is_atom(t: Any) -> bool:
    """``isAtom``: a structure without arguments, annotations or ``~`` (``b``, not ``b(1)``, ``b[x]``, ``~b``)."""
    return type(t) is Struct and not t.args and not t.annots and not t.neg


def is_literal(t: Any) -> bool:
    """``isLiteral``: a structure (``~`` and annotations allowed), also a formula or a plan; not a list."""
    tt = type(t)
    return tt is Struct or tt is Formula or tt is PlanTerm


def is_structure(t: Any) -> bool:
    """``isStructure``: a literal or a list.

    (Jason answers false for an atom read as such, ``.structure(b)``, and its
    own test calls that a bug to fix; here an atom is a structure.)
    """
    return is_literal(t) or is_list(t)


def is_var(t: Any) -> bool:
    return type(t) is Var


def _is_plan_body(t: Any) -> bool:
    return type(t) is PlanTerm


def type_names(t: Any) -> list[str]:
    """The names ``.type(t, T)`` answers, in Jason's order (``type.java``), most primitive first."""
    out = []
    for name, test in _TYPES:
        if test(t):
            out.append(name)
    return out


_TYPES: tuple[tuple[str, Callable], ...] = (
    ("number", is_number), ("atom", is_atom), ("literal", is_literal), ("string", is_string),
    ("list", is_list), ("set", lambda t: type(t) is AslSet), ("map", lambda t: type(t) is AslMap),
    ("structure", is_structure), ("plan", _is_plan_body), ("queue", lambda t: type(t) is AslQueue),
    ("ground", lambda t: type(t) is not Var and is_ground(t)), ("free", is_var),
)


def _register_test(name: str, test: Callable) -> None:
    """``name(X)``: true when ``test`` holds for X (resolved), no bindings made."""

    def action(args: tuple, env: dict, ctx: Any) -> tuple:
        (t,) = resolved(args, env)
        return (env,) if test(t) else ()

    action.__doc__ = f"``{name}(X)``: {test.__doc__ or 'true when X is one'}"
    internal(name, arity=1)(action)


for _name, _test in ((".atom", is_atom), (".number", is_number), (".string", is_string), (".list", is_list),
                     (".literal", is_literal), (".structure", is_structure), (".ground", is_ground)):
    _register_test(_name, _test)


@internal(".type", arity=2)
def type_(args: tuple, env: dict, ctx: Any) -> Any:
    """``.type(X, T)``: T is one of X's type names (number, atom, literal, string, list, set, map, structure, plan,
    queue, ground, free).

    With T unbound it backtracks over all of them, in that order.
    """
    t, kind = resolved(args, env)
    names = type_names(t)
    if type(kind) is not Var:
        return (env,) if type(kind) is Struct and is_atom(kind) and kind.functor in names else ()
    return each(kind, [atom(name) for name in names], env)
