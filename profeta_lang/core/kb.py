"""The knowledge base: ground beliefs indexed by name and arity (docs/semantics.md R04-R06).

Each ``(name, arity)`` has its own insertion-ordered bucket keyed by the
argument tuple (frozen, as a :class:`Frozen`, when it is not hashable), so:

* a ground look-up or retract is one hash probe (no scan at all);
* a pattern look-up visits only beliefs of that name and arity, oldest first;
* a singleton is found by name in one probe.

The KB itself raises no events: it reports what an operation did and the
engine decides which event follows (R04, R05).

It also keeps the program's rules (R27), by the name and arity of their
heads: a rule query in a context finds the beliefs of that name here, then
the rules (solved by :mod:`profeta_lang.engine.rules`).
"""

from __future__ import annotations

from enum import Enum
from typing import Any, Iterator

from .ir import Atom, BeliefKind
from .terms import freeze_args, match_args

__all__ = ["Fact", "AddResult", "KnowledgeBase", "Frozen", "bucket_key", "canonical", "frozen_key"]


class AddResult(Enum):
    """What :meth:`KnowledgeBase.add` did."""

    ADDED = "added"
    """A new belief entered the KB (the engine raises ``+b``)."""
    PRESENT = "present"
    """That very belief was already there: nothing changed."""
    REPLACED = "replaced"
    """A singleton's instance was replaced in place (no event, R04)."""


class Fact:
    """A ground belief as the KB holds it: name, arguments and kind."""

    __slots__ = ("name", "args", "kind")

    def __init__(self, name: str, args: tuple, kind: BeliefKind = BeliefKind.BELIEF):
        self.name = name
        self.args = args
        self.kind = kind

    @property
    def arity(self) -> int:
        """Number of arguments."""
        return len(self.args)

    def atom(self) -> Atom:
        """This fact as a ground IR atom."""
        return Atom(self.name, self.args)

    def __eq__(self, other: object) -> bool:
        name = getattr(other, "name", None)
        args = getattr(other, "args", None)
        return isinstance(name, str) and name == self.name and args == self.args

    def __hash__(self) -> int:
        return hash((self.name, freeze_args(self.args)))

    def __str__(self) -> str:
        return str(Atom(self.name, self.args))

    def __repr__(self) -> str:
        return f"Fact({self})"


# Tuples the hot path uses as dict keys, one object for each value. A dict
# finds a key by identity before it compares: when the KB's buckets
# (``(name, arity)``) and the plan library's candidate lists (``(sign, name,
# arity, stage)``) are stored under the same tuple object the compiled plans
# look them up with, a look-up skips comparing two tuples element by element.
# Only a speed matter: equal tuples still find the same entry.
_KEYS: dict[tuple, tuple] = {}
_KEYS_MAX = 100_000


def canonical(key: tuple) -> tuple:
    """The one tuple equal to ``key`` handed out so far (``key`` itself the first time); ``key`` must be hashable."""
    found = _KEYS.get(key)
    if found is None:
        if len(_KEYS) >= _KEYS_MAX:
            _KEYS.clear()  # only the identity is lost: keys still compare equal
        found = _KEYS[key] = key
    return found


def bucket_key(name: str, arity: int) -> tuple[str, int]:
    """``(name, arity)`` as the one tuple a bucket is stored under; the compiled plans look it up with the same."""
    return canonical((name, arity))


class Frozen(tuple):
    """A bucket's key for arguments that are not hashable: their frozen form (:func:`terms.freeze_args`).

    Equal to the plain tuple and hashed as it is, so look-ups with the frozen
    arguments find it. Its own type says that the bucket's value (the
    arguments as asserted) is not the key itself: every other key *is* its
    value, so the compiled plans walk a bucket's keys and look up the value
    only of a key of this type (docs/compile.md).
    """

    __slots__ = ()


def frozen_key(args: tuple) -> Frozen:
    """The key of unhashable ``args`` in their bucket."""
    return Frozen(freeze_args(args))


_SINGLETON = BeliefKind.SINGLETON
_BELIEF = BeliefKind.BELIEF
_ADDED = AddResult.ADDED
_REPLACED = AddResult.REPLACED


class KnowledgeBase:
    """Beliefs, singleton beliefs and reactors, indexed by ``(name, arity)``."""

    # _rules is set by the first add_rule only: most programs have no rules, and W2 makes 100,000 KBs.
    __slots__ = ("_buckets", "_kinds", "_singletons", "_size", "_rules")

    def __init__(self) -> None:
        # (name, arity) -> {frozen args: args}; dicts keep insertion order,
        # which is the "oldest first" order of R03.
        self._buckets: dict[tuple[str, int], dict[Any, tuple]] = {}
        self._kinds: dict[str, BeliefKind] = {}
        # singleton name -> the frozen args of its one instance (its arity is their length;
        # the compiled plans replace an instance themselves: codegen.templates.SINGLETON_ADD)
        self._singletons: dict[str, tuple] = {}
        self._size = 0

    # ------------------------------------------------------------ changes

    def add(self, name: str, args: tuple, kind: BeliefKind = BeliefKind.BELIEF) -> AddResult:
        """Assert a ground belief; see :class:`AddResult` for the outcomes."""
        if kind is not _SINGLETON:  # the common case first, without a call
            bucket = self._buckets.get((name, len(args)))
            if bucket is None:
                bucket = self._new_bucket(name, len(args))
            try:  # freeze_args, inlined: args are most often hashable as they are
                if args in bucket:
                    return AddResult.PRESENT
                key = args
            except TypeError:
                key = frozen_key(args)
                if key in bucket:
                    return AddResult.PRESENT
            bucket[key] = args
            self._kinds[name] = kind
            self._size += 1
            return _ADDED
        # A singleton: at most one instance per name (R04).
        try:  # freeze_args, inlined: a singleton is replaced on every update of a counter or a pose
            hash(args)
            key = args
        except TypeError:
            key = frozen_key(args)
        arity = len(args)
        old = self._singletons.get(name)
        if old is not None:
            if len(old) == arity:  # the common case: replaced in its own bucket
                if old == key:
                    return AddResult.PRESENT
                bucket = self._buckets[(name, arity)]
                del bucket[old]
                bucket[key] = args
            else:
                del self._buckets[(name, len(old))][old]
                bucket = self._buckets.get((name, arity))
                if bucket is None:
                    bucket = self._new_bucket(name, arity)
                bucket[key] = args
            self._singletons[name] = key
            return _REPLACED
        self._singletons[name] = key
        bucket = self._buckets.get((name, arity))
        if bucket is None:
            bucket = self._new_bucket(name, arity)
        elif key in bucket:  # asserted before as a plain belief
            return AddResult.PRESENT
        bucket[key] = args
        self._kinds[name] = kind
        self._size += 1
        return _ADDED

    def _new_bucket(self, name: str, arity: int) -> dict:
        """A new, empty bucket for ``name/arity``, stored under its :func:`bucket_key`.

        The key is made canonical here with the module's table read at once:
        every first belief of a name in every engine comes here (W2: three
        per agent), and :func:`bucket_key` would be two calls more each time.
        """
        key = (name, arity)
        found = _KEYS.get(key)
        bucket = self._buckets[found if found is not None else canonical(key)] = {}
        return bucket

    def remove(self, name: str, args: tuple) -> bool:
        """Retract a ground belief; False (and nothing done) when it is absent."""
        return self.discard(name, args) is not None

    def discard(self, name: str, args: tuple) -> BeliefKind | None:
        """Retract a ground belief; the kind it had, or None (and nothing done) when it is absent."""
        bucket = self._buckets.get((name, len(args)))
        if not bucket:
            return None
        try:  # freeze_args, inlined: this is on the path of every -b
            found = bucket.pop(args, None)
            key = args
        except TypeError:
            key = freeze_args(args)
            found = bucket.pop(key, None)
        if found is None:  # values are tuples, never None
            return None
        self._size -= 1
        if self._singletons:
            single = self._singletons.get(name)
            if single is not None and len(single) == len(args) and single == key:
                del self._singletons[name]
        return self._kinds.get(name, _BELIEF)

    def add_rule(self, rule: Any) -> None:
        """Add an :class:`~profeta_lang.core.ir.Rule` (its head's arguments are variables), after the rules of its name (R27)."""
        try:
            rules = self._rules
        except AttributeError:
            rules = self._rules = {}
        head = rule.head
        rules.setdefault(bucket_key(head.name, len(head.args)), []).append((rule, tuple(a.name for a in head.args)))

    def rules_of(self, name: str, arity: int) -> list[tuple[Any, tuple[str, ...]]]:
        """The rules whose head is ``name/arity``, in the order added, each with its head's variable names."""
        try:
            return self._rules.get((name, arity), [])
        except AttributeError:
            return []

    def rules(self) -> list[Any]:
        """Every rule, name by name (each name's in the order added)."""
        try:
            return [rule for entries in self._rules.values() for rule, _ in entries]
        except AttributeError:
            return []

    def clear(self) -> None:
        """Forget every belief (the rules stay: they are the program's, not beliefs)."""
        self._buckets.clear()
        self._kinds.clear()
        self._singletons.clear()
        self._size = 0

    # ------------------------------------------------------------ queries

    def contains(self, name: str, args: tuple) -> bool:
        """True when this exact ground belief is present (one hash probe)."""
        bucket = self._buckets.get((name, len(args)))
        return bucket is not None and freeze_args(args) in bucket

    def singleton(self, name: str) -> tuple | None:
        """The arguments of singleton ``name``'s instance, or None."""
        single = self._singletons.get(name)
        if single is None:
            return None
        return self._buckets[(name, len(single))][single]

    def candidates(self, name: str, arity: int) -> Any:
        """The argument tuples of every belief ``name/arity``, oldest first (a live view)."""
        bucket = self._buckets.get((name, arity))
        return bucket.values() if bucket else ()

    def kind_of(self, name: str) -> BeliefKind | None:
        """The kind the belief ``name`` was asserted with, if ever."""
        return self._kinds.get(name)

    def query(self, pattern: Atom | Any, bindings: dict | None = None) -> list[Fact]:
        """Every belief matching ``pattern`` (an IR atom or a DSL belief), oldest first."""
        atom = pattern if isinstance(pattern, Atom) else pattern.atom()
        kind = self._kinds.get(atom.name, BeliefKind.BELIEF)
        start = bindings or {}
        return [
            Fact(atom.name, args, kind)
            for args in self.candidates(atom.name, atom.arity)
            if match_args(atom.args, args, start) is not None
        ]

    def __len__(self) -> int:
        return self._size

    def __iter__(self) -> Iterator[Fact]:
        for (name, _arity), bucket in self._buckets.items():
            kind = self._kinds.get(name, BeliefKind.BELIEF)
            for args in bucket.values():
                yield Fact(name, args, kind)

    def __contains__(self, item: Any) -> bool:
        name = getattr(item, "name", None)
        args = getattr(item, "args", None)
        if not isinstance(name, str) or not isinstance(args, tuple):
            return False
        return self.contains(name, args)

    def __repr__(self) -> str:
        return "KnowledgeBase([" + ", ".join(str(f) for f in self) + "])"
