"""Jason's terms (AgentSpeak as Jason 3.3 reads it), their unification and how Jason prints them.

The ``.asl`` front end (:mod:`profeta_lang.asl`) reads a program into these;
the Jason agent (:mod:`.agent`) runs on them. They are not the PEM's terms
(:mod:`profeta_lang.core.terms`, plain Python values matched one way):
AgentSpeak unifies both ways, nests structures, lists and annotations.

* an **atom** ``a`` is a :class:`Struct` without arguments, a **structure**
  ``f(a, X)[annot]`` a :class:`Struct` with them; ``~b`` is one with
  ``neg=True`` (strong negation);
* a **string** ``"abc"`` is a Python ``str``, a **number** an ``int`` or a
  ``float`` (Jason has doubles only: an integral one prints without ``.0``,
  and ``1 == 1.0``);
* a **list** ``[a, b]`` is a Python ``tuple``; ``[a | T]`` with a tail not
  yet known is a :class:`Partial`, which becomes a tuple once its tail is one;
* a **variable** is a :class:`Var`, equal only to itself: the same name in two
  rules (or two uses of one rule) is two variables, as :func:`rename` makes;
* an arithmetic expression (``X + 1``, ``N div 2``) is an :class:`Arith`,
  evaluated when its arguments are numbers (:func:`resolve`);
* a logical formula (``a & not b``, ``X < 3``) is a :class:`Formula`, a term
  as well (``.findall(X, p(X) & X > 1, L)``);
* a plan or plan body between braces (``{ +!g <- a }``) is a :class:`PlanTerm`.

Bindings are a ``dict`` from :class:`Var` to term. :func:`unify` never
changes the dict it is given: it returns a new one (or the same, when it bound
nothing), or ``None`` when the terms do not unify, so a search backtracks by
keeping its old dict.
"""

from __future__ import annotations

import dataclasses
import itertools
from typing import Any

from .arith import FUNCTION_CONTEXT, FUNCTIONS, ArithmeticError_, evaluate, number_text

__all__ = [
    "Var", "AnnotVar", "Struct", "Partial", "Arith", "Formula", "PlanTerm", "atom", "TRUE", "FALSE", "EMPTY",
    "deref", "resolve", "rename", "is_ground", "variables", "ArithmeticError_",
    "to_text", "print_text", "is_atom", "without_annots", "annot_list",
    "FUNCTIONS", "FUNCTION_CONTEXT",
]


class Var:
    """A variable: ``X``, ``_Name``, or the anonymous ``_`` (each ``_`` its own)."""

    __slots__ = ("name",)

    _fresh = itertools.count()

    def __init__(self, name: str = "_"):
        self.name = name

    @property
    def anonymous(self) -> bool:
        return self.name.startswith("_")

    def fresh(self) -> "Var":
        """Another variable of the same name (a renamed copy, :func:`rename`)."""
        return Var(self.name)

    def __repr__(self) -> str:
        return self.name

    # Identity: two Var objects are two variables whatever their names.
    __hash__ = object.__hash__

    def __eq__(self, other: object) -> bool:
        return self is other


#: One tuple object for each key of the belief base and the plans' index (``interned``), stored as their dicts'
#: keys and held by the closures and generated code that look them up: a dict finds a key by identity before it
#: compares it, and two equal tuples are compared item by item at each look-up. (A key made at run time, as
#: ``Struct.key`` makes it, is looked up as before: interning it would cost the hash that it saves a compare of.)
_KEYS: dict[tuple, tuple] = {}
_KEYS_MAX = 100_000  # (beyond, a key is its own: a program that makes functors without end does not grow this)


def interned(key: tuple) -> tuple:
    """The one tuple equal to ``key`` that the belief base and the plans' index use (``key`` itself the first time)."""
    got = _KEYS.get(key)
    if got is None:
        if len(_KEYS) >= _KEYS_MAX:
            return key
        _KEYS[key] = got = key
    return got


class Struct:
    """``functor(args...)[annots]``, negated (``~``) or not; an atom when it has no arguments.

    ``annots`` is a tuple of terms (Jason keeps them as a set: order does not
    matter for equality), or a :class:`Partial` when written with a tail
    (``b[source(S) | T]``).
    """

    __slots__ = ("functor", "args", "annots", "neg", "_hash")

    def __init__(self, functor: str, args: tuple = (), annots: Any = (), neg: bool = False):
        self.functor = functor
        self.args = args
        self.annots = annots
        self.neg = neg
        self._hash = None

    @property
    def arity(self) -> int:
        return len(self.args)

    @property
    def key(self) -> tuple:
        """``(functor, arity, neg)``: what a belief base indexes by."""
        return (self.functor, len(self.args), self.neg)

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if type(other) is not Struct:
            return False
        if self.functor != other.functor or self.neg != other.neg or self.args != other.args:
            return False
        a, b = self.annots, other.annots
        if a == b:
            return True
        if type(a) is tuple and type(b) is tuple:
            return len(a) == len(b) and all(x in b for x in a)
        return False

    def __hash__(self) -> int:
        h = self._hash
        if h is None:  # annotations left out: equal structures may list them in another order
            h = self._hash = hash((self.functor, self.args, self.neg))
        return h

    def __repr__(self) -> str:
        return to_text(self)


def atom(name: str) -> Struct:
    """The atom ``name``."""
    return Struct(name)


TRUE = atom("true")
FALSE = atom("false")
EMPTY: tuple = ()


class Partial:
    """A list ``[items... | tail]`` whose tail is a variable (or not yet a list)."""

    __slots__ = ("items", "tail")

    def __init__(self, items: tuple, tail: Any):
        self.items = items
        self.tail = tail

    def __eq__(self, other: object) -> bool:
        return type(other) is Partial and self.items == other.items and self.tail == other.tail

    def __hash__(self) -> int:
        return hash(("|", self.items))

    def __repr__(self) -> str:
        return to_text(self)


class Arith:
    """An arithmetic expression: ``op`` one of ``+ - * / div mod ** neg`` or a function name."""

    __slots__ = ("op", "args")

    def __init__(self, op: str, args: tuple):
        self.op = op
        self.args = args

    def __eq__(self, other: object) -> bool:
        return type(other) is Arith and self.op == other.op and self.args == other.args

    def __hash__(self) -> int:
        return hash((self.op, self.args))

    def __repr__(self) -> str:
        return to_text(self)


class Formula:
    """A logical formula: ``op`` one of ``& | not`` or a relation (``= == \\== < <= > >= =..``)."""

    __slots__ = ("op", "args")

    def __init__(self, op: str, args: tuple):
        self.op = op
        self.args = args

    def __eq__(self, other: object) -> bool:
        return type(other) is Formula and self.op == other.op and self.args == other.args

    def __hash__(self) -> int:
        return hash((self.op, self.args))

    def __repr__(self) -> str:
        return to_text(self)


class AnnotVar:
    """A variable written with annotations: ``X[a, source(S)]``, ``P[error(E) | R]`` (Jason's VarTerm with annots).

    Added for the ``.asl`` front end: Jason's programs write it in triggers
    (``-!P[error(E)]``) and tests (``.member(L[test], Ls)``, ``_[code_line(N)] = Label``).
    As Jason's unifier does, it unifies with a literal that has those
    annotations (a subset, as a :class:`Struct`'s), binding ``var`` to the
    literal *without* its annotations; resolved, it is the variable's value
    with ``annots`` added. ``var`` is the clause's one :class:`Var` of that name.
    """

    __slots__ = ("var", "annots")

    def __init__(self, var: Var, annots: Any):
        self.var = var
        self.annots = annots

    def __eq__(self, other: object) -> bool:
        return type(other) is AnnotVar and self.var is other.var and self.annots == other.annots

    def __hash__(self) -> int:
        return hash(("AnnotVar", id(self.var)))

    def __repr__(self) -> str:
        return to_text(self)


class PlanTerm:
    """A plan, or a plan body, as a term: ``{ +!g : c <- a; b }`` or ``{ a; b }``.

    ``value`` is the front end's node (a plan or a body); ``text`` how Jason
    prints it. Equal when their texts are.
    """

    __slots__ = ("value", "text", "bare")

    def __init__(self, value: Any, text: str, bare: bool = False):
        self.value = value
        self.text = text
        self.bare = bare  # one step taken off a body (``{H; R}``'s H): Jason prints it without braces

    def __eq__(self, other: object) -> bool:
        return type(other) is PlanTerm and self.text == other.text

    def __hash__(self) -> int:
        return hash(self.text)

    def __repr__(self) -> str:
        if self.bare:
            return self.text
        return "{ " + self.text + " }" if self.text else "{}"


# ---------------------------------------------------------------- bindings


def deref(t: Any, env: dict) -> Any:
    """``t`` with its variable chain followed to a value or an unbound variable (one level, not inside)."""
    while type(t) is Var:
        v = env.get(t)
        if v is None:
            return t
        t = v
    return t


def resolve(t: Any, env: dict) -> Any:
    """``t`` with every bound variable replaced by its value, and arithmetic evaluated where it can be."""
    tt = type(t)
    if tt is Var:
        v = env.get(t)
        if v is None:
            return t
        tv = type(v)
        return v if tv is int or tv is str or tv is float else resolve(v, env)
    if tt is Struct:
        args = t.args
        annots = t.annots
        if not args and not annots:
            return t
        args = tuple([resolve(a, env) for a in args])  # (a list first: quicker than a generator)
        if annots:
            annots = resolve(annots, env) if type(annots) is Partial else tuple([resolve(a, env) for a in annots])
        return Struct(t.functor, args, annots, t.neg)
    if tt is int or tt is str or tt is float:
        return t
    if tt is tuple:
        return tuple([resolve(a, env) for a in t]) if t else t
    if tt is Partial:
        items = tuple([resolve(a, env) for a in t.items])
        tail = resolve(t.tail, env)
        if type(tail) is tuple:
            return items + tail
        if type(tail) is Partial:
            return Partial(items + tail.items, tail.tail)
        return Partial(items, tail)
    if tt is Arith:
        args = tuple([resolve(a, env) for a in t.args])
        try:
            return evaluate(t.op, args)
        except ArithmeticError_:
            if t.op in ("div", "mod") and len(args) == 2 and args[1] == 0 and type(args[0]) in (int, float):
                raise  # Java's integer division by zero: the step fails
            return Arith(t.op, args)
    if tt is Formula:
        return Formula(t.op, tuple(resolve(a, env) for a in t.args))
    if tt is AnnotVar:
        return _resolve_annot_var(t, env)
    if tt is PlanTerm and env:
        return PlanTerm(_in_nodes(t.value, resolve, env), t.text, t.bare)
    return t


def _in_nodes(value: Any, fn: Any, arg: Any) -> Any:
    """``fn(term, arg)`` applied inside a plan term's value: the program's nodes (dataclasses) field by field."""
    if type(value) is tuple:
        return tuple(_in_nodes(v, fn, arg) for v in value)
    fields = getattr(value, "__dataclass_fields__", None)
    if fields is None:
        return fn(value, arg)
    changes = {name: _in_nodes(getattr(value, name), fn, arg) for name in fields if name not in ("span", "source")}
    return dataclasses.replace(value, **changes)


def _resolve_annot_var(t: AnnotVar, env: dict) -> Any:
    """``X[a]`` with X bound to a structure: that structure with ``a`` added to its annotations."""
    value = resolve(t.var, env)
    annots = resolve(t.annots, env) if type(t.annots) is Partial else tuple(resolve(a, env) for a in t.annots)
    if type(value) is not Struct:
        return AnnotVar(value, annots) if type(value) is Var else value
    if type(annots) is Partial:
        return Struct(value.functor, value.args, annots, value.neg)
    out = annot_list(value.annots)
    for a in annots:
        if a not in out:
            out = out + (a,)
    return Struct(value.functor, value.args, out, value.neg)


def annot_list(annots: Any) -> tuple:
    """The annotations as a tuple (a partial list's known items)."""
    if type(annots) is tuple:
        return annots
    if type(annots) is Partial:
        return annots.items
    return ()


def without_annots(t: Struct) -> Struct:
    """``t`` without annotations."""
    return Struct(t.functor, t.args, (), t.neg) if t.annots else t


def rename(t: Any, fresh: dict) -> Any:
    """``t`` with each variable replaced by a new one (the same new one for the same variable: ``fresh``)."""
    tt = type(t)
    if tt is Var:
        v = fresh.get(t)
        if v is None:
            v = fresh[t] = Var(t.name)
        return v
    if tt is Struct:
        if not t.args and not t.annots:
            return t
        annots = t.annots
        if annots:
            annots = rename(annots, fresh) if type(annots) is Partial else tuple(rename(a, fresh) for a in annots)
        return Struct(t.functor, tuple(rename(a, fresh) for a in t.args), annots, t.neg)
    if tt is tuple:
        return tuple(rename(a, fresh) for a in t) if t else t
    if tt is Partial:
        return Partial(tuple(rename(a, fresh) for a in t.items), rename(t.tail, fresh))
    if tt is Arith:
        return Arith(t.op, tuple(rename(a, fresh) for a in t.args))
    if tt is Formula:
        return Formula(t.op, tuple(rename(a, fresh) for a in t.args))
    if tt is AnnotVar:
        return AnnotVar(rename(t.var, fresh), rename(t.annots, fresh))
    if tt is PlanTerm:
        return PlanTerm(_in_nodes(t.value, rename, fresh), t.text, t.bare)
    return t


def variables(t: Any, out: list | None = None) -> list:
    """The variables of ``t``, each once, in the order they occur."""
    if out is None:
        out = []
    tt = type(t)
    if tt is Var:
        if t not in out:
            out.append(t)
    elif tt is Struct:
        for a in t.args:
            variables(a, out)
        variables(t.annots, out)
    elif tt is tuple:
        for a in t:
            variables(a, out)
    elif tt is Partial:
        for a in t.items:
            variables(a, out)
        variables(t.tail, out)
    elif tt is Arith or tt is Formula:
        for a in t.args:
            variables(a, out)
    elif tt is AnnotVar:
        variables(t.var, out)
        variables(t.annots, out)
    return out


def is_ground(t: Any) -> bool:
    """True when ``t`` holds no variable."""
    return not variables(t)


def is_atom(t: Any) -> bool:
    return type(t) is Struct and not t.args and not t.neg


# ---------------------------------------------------------------- how Jason prints terms


def to_text(t: Any) -> str:
    """``t`` as Jason's ``toString`` writes it (strings quoted)."""
    tt = type(t)
    if tt is str:
        return '"' + t + '"'
    if tt is int or tt is float:
        return number_text(t)
    if tt is bool:
        return "true" if t else "false"
    if tt is Var:
        return t.name
    if tt is AnnotVar:
        return to_text(t.var) + _annots_text(t.annots)
    if tt is Struct:
        out = ("~" if t.neg else "") + t.functor
        if t.args:
            out += "(" + ",".join(to_text(a) for a in t.args) + ")"
        if t.annots:
            out += _annots_text(t.annots)
        return out
    if tt is tuple:
        return "[" + ",".join(to_text(a) for a in t) + "]"
    if tt is Partial:
        return "[" + ",".join(to_text(a) for a in t.items) + "|" + to_text(t.tail) + "]"
    if tt is Arith:
        if t.op == "neg":
            return "-" + to_text(t.args[0])
        if len(t.args) == 2 and not t.op[0].isalpha() or t.op in ("div", "mod"):
            return "(" + to_text(t.args[0]) + " " + t.op + " " + to_text(t.args[1]) + ")"
        return t.op + "(" + ",".join(to_text(a) for a in t.args) + ")"
    if tt is Formula:
        if t.op == "not":
            return "not (" + to_text(t.args[0]) + ")"
        return "(" + to_text(t.args[0]) + " " + t.op + " " + to_text(t.args[1]) + ")"
    if tt is PlanTerm:
        return repr(t)
    if t is None:
        return "null"
    return str(t)


def _annots_text(annots: Any) -> str:
    if type(annots) is Partial:
        return "[" + ",".join(to_text(a) for a in annots.items) + "|" + to_text(annots.tail) + "]"
    return "[" + ",".join(to_text(a) for a in annots) + "]"


def print_text(t: Any) -> str:
    """``t`` as ``.print`` writes an argument: a string without its quotes, anything else as :func:`to_text`."""
    if type(t) is str:
        return t
    return to_text(t)
