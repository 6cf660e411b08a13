"""Jason's annotation actions: ``.add_annot .add_nested_source``, and ``.copy_term``.

Jason keeps a literal's annotations sorted in the standard order of terms,
each once (``Pred.addAnnot``): an annotation added here goes to its place.
"""

from __future__ import annotations

from typing import Any

from ..terms import Partial, Struct, annot_list, rename
from .order import sort_key
from .registry import internal, one, resolved, wrong
from .types import is_list, is_literal

__all__ = ["add_annot_sorted", "nest_source"]


def add_annot_sorted(t: Struct, annot: Any) -> Struct:
    """``t`` with ``annot`` among its annotations at its place in the standard order (unchanged if there already)."""
    items = list(annot_list(t.annots))
    key = sort_key(annot)
    for i, a in enumerate(items):
        k = sort_key(a)
        if k == key:
            return t
        if key < k:
            items.insert(i, annot)
            break
    else:
        items.append(annot)
    annots = Partial(tuple(items), t.annots.tail) if type(t.annots) is Partial else tuple(items)
    return Struct(t.functor, t.args, annots, t.neg)


def _each_literal(t: Any, change: Any) -> Any:
    """``change`` applied to ``t``, or to each item of the list ``t`` (recursively); other terms as they are."""
    if is_list(t):
        return tuple(_each_literal(x, change) for x in (t.items if type(t) is Partial else t))
    if type(t) is Struct:
        return change(t)
    return t


@internal(".add_annot", arity=3)
def add_annot(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.add_annot(B, A, R)``: R is the literal B with the annotation A (each item, when B is a list)."""
    t, annot, out = resolved(args, env)
    return one(_each_literal(t, lambda s: add_annot_sorted(s, annot)), out, env)


@internal(".add_nested_source", arity=3)
def add_nested_source(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.add_nested_source(B, S, R)``: R is B with its sources nested in ``source(S)``: ``b[source(a)]`` gives ``b[source(S)[source(a)]]``."""
    t, source, out = resolved(args, env)
    return one(_each_literal(t, lambda s: nest_source(s, source)), out, env)


def _is_source(a: Any) -> bool:
    return type(a) is Struct and a.functor == "source" and len(a.args) == 1 and not a.neg


def nest_source(t: Struct, source: Any) -> Struct:
    """``t`` with its ``source(...)`` annotations nested in ``source(source)``, as a message's content gets them."""
    if type(t.annots) is tuple and not t.annots:  # a message's usual content, b(...) with no annotation
        return Struct(t.functor, t.args, (Struct("source", (source,)),), t.neg)
    annots = annot_list(t.annots)
    old = [a for a in annots if _is_source(a) and a.args[0] != Struct("self")]  # Jason nests no source(self)
    nested = Struct("source", (source,))
    for a in old:
        nested = add_annot_sorted(nested, a)
    rest = tuple(a for a in annots if not _is_source(a))
    bare = Struct(t.functor, t.args, Partial(rest, t.annots.tail) if type(t.annots) is Partial else rest, t.neg)
    return add_annot_sorted(bare, nested)


@internal(".copy_term", arity=2)
def copy_term(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.copy_term(T, C)``: C is the literal T with new variables in place of its free ones."""
    t, out = resolved(args, env)
    if not is_literal(t):
        raise wrong(".copy_term", "first argument must be a literal")
    return one(out, rename(t, {}), env)
