"""pfa/frozen.py: a maker's instances are the dataclass's own, in every way that can be asked."""

from __future__ import annotations

import copy
import dataclasses
import pickle

import pytest

from profeta_lang.core import ir
from profeta_lang.pfa.analysis.index import Ref
from profeta_lang.pfa.syntax import tree as S
from profeta_lang.pfa.syntax.frozen import maker


@pytest.mark.parametrize(
    "cls, args",
    [
        (ir.Span, ("f.pfa", 3, 4, 3, 9)),
        (ir.Span, ("f.pfa", 3)),
        (ir.Atom, ("b", (1, "x"), ir.Span("f.pfa", 1))),
        (S.Str, ("a", '"a"', None)),
        (Ref, ("entity", "b", ir.Span("f.pfa", 1, 2))),
    ],
)
def test_made_like_the_class(cls: type, args: tuple) -> None:
    made, built = maker(cls)(*args), cls(*args)
    assert type(made) is cls
    assert made == built and hash(made) == hash(built) and repr(made) == repr(built)
    assert [getattr(made, f.name) for f in dataclasses.fields(cls)] == [getattr(built, f.name) for f in dataclasses.fields(cls)]
    assert pickle.loads(pickle.dumps(made)) == built
    assert copy.deepcopy(made) == built
    with pytest.raises(dataclasses.FrozenInstanceError):
        made.__setattr__(dataclasses.fields(cls)[0].name, None)


def test_classes_it_cannot_build_are_given_back() -> None:
    @dataclasses.dataclass(frozen=True)
    class NoSlots:
        a: int

    @dataclasses.dataclass(frozen=True, slots=True)
    class Later:
        a: int

        def __post_init__(self) -> None:
            pass

    assert maker(NoSlots) is NoSlots
    assert maker(Later) is Later


def test_a_default_factory_is_called_for_each_instance() -> None:
    make = maker(ir.Plan)
    assert make is not ir.Plan
    trigger = ir.Trigger(ir.TriggerKind.ACHIEVE, ir.Atom("g"), None)
    a, b = make(trigger), make(trigger)
    assert a == ir.Plan(trigger) and a.namespace == {} and a.namespace is not b.namespace
    ns = {"x": 1}
    assert make(trigger, (), (), "s", None, ns).namespace is ns


def test_every_field_or_its_default_is_needed() -> None:
    with pytest.raises(TypeError):
        maker(ir.Atom)()
