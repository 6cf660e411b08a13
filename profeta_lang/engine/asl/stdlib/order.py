"""Jason's standard order of terms (the ``compareTo`` of its term classes), as a sort key.

Read from ``NumberTermImpl``, ``StringTermImpl``, ``ListTermImpl``, ``Atom``,
``SetTermImpl`` and ``VarTerm``: numbers < strings < lists < atoms and
structures < sets, maps, queues < variables.

* numbers by value (``1`` and ``1.0`` are one);
* strings by their quoted text (Jason compares ``toString``, quotes
  included: ``"a"`` sorts after ``"a b"``, as ``"`` is after a space);
* lists item by item, a shorter one first when it is the other's start
  (``[] < [a] < [a,b] < [b]``); a list with an unknown tail after every
  proper list that it starts;
* structures by functor, then positive before ``~``, then argument by
  argument, then fewer arguments first (``a < a(1) < a(1,2) < a(2) < b``),
  then their annotations (kept sorted, as Jason keeps them), item by item;
* sets, maps and queues (:mod:`.collections`) after every structure, by their
  texts (Jason's ``compareTo`` of them is ``toString``'s);
* variables by name, the anonymous ones (``_``) after the named.

``.sort``, ``.min``, ``.max``, ``.union``, ``.intersection`` and
``.difference`` order and compare by it.
"""

from __future__ import annotations

from typing import Any

from ..terms import Arith, Formula, Partial, PlanTerm, Struct, Var, annot_list, to_text

__all__ = ["sort_key", "compare"]


def sort_key(t: Any) -> tuple:
    """A key that orders (resolved) terms as Jason's ``compareTo`` does."""
    tt = type(t)
    if tt is int or tt is float:
        return (0, t)
    if tt is str:
        return (1, '"' + t + '"')
    if tt is tuple:
        return (2, tuple(sort_key(a) for a in t))
    if tt is Partial:
        return (2, tuple(sort_key(a) for a in t.items) + (_tail_key(t.tail),))
    if tt is Struct:
        return (3, t.functor, t.neg, tuple(sort_key(a) for a in t.args), _annots_key(t.annots))
    if tt is Var:
        return (4, t.anonymous, t.name, id(t))
    if tt is Arith or tt is Formula:  # structures in Jason, their operator as functor
        return (3, t.op, False, tuple(sort_key(a) for a in t.args), ())
    if tt is PlanTerm:
        return (3, "{}", False, ((1, t.text),), ())
    own = getattr(t, "order_key", None)  # a set, queue or map (.collections): after the structures
    if own is not None:
        return own()
    return (3, to_text(t), False, (), ())


def _tail_key(tail: Any) -> tuple:
    # After any item's key: an unknown tail is a variable, and a variable sorts after every list.
    return (5, to_text(tail))


def _annots_key(annots: Any) -> tuple:
    key = tuple(sorted(sort_key(a) for a in annot_list(annots)))
    if type(annots) is Partial:
        key += (_tail_key(annots.tail),)
    return key


def compare(a: Any, b: Any) -> int:
    """-1, 0 or 1 as ``a`` sorts before, with or after ``b``."""
    ka, kb = sort_key(a), sort_key(b)
    return (ka > kb) - (ka < kb)
