"""Making frozen dataclass instances at a third of the cost, for the nodes the front end makes by the hundred thousand.

A frozen dataclass's ``__init__`` sets each field through
``object.__setattr__`` (its own ``__setattr__`` refuses): about 2 us for a
three-field node. Compiling a 10,000-plan file (W7) makes some 425,000 of
them (spans, syntax nodes, IR nodes, index entries), which was about a
quarter of the compile. (cProfile hides this: every dataclass ``__init__``
is ``<string>:2(__init__)`` and pstats keeps only one of them.)

:func:`maker` gives a function that builds an instance of a slotted frozen
dataclass as an instance of a plain class with the very same slots, fills
the slots with ordinary attribute stores, and then sets its ``__class__``
to the dataclass (CPython allows that between classes whose instances are
laid out alike, and checks it). The object is then in every way one the
dataclass made: same type, equality, hash, immutability, pickling. It
skips ``__post_init__`` and default values: only for classes without
``__post_init__``, with every field passed.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Callable

__all__ = ["maker"]

_FACTORY = object()  # the default of a field with a default factory, in a maker's signature


def maker(cls: type) -> Callable[..., Any]:
    """``make(*fields)`` equal to ``cls(*fields)`` (fields positionally, defaults as the class's), made faster.

    Falls back to ``cls`` itself for a class this cannot build (not a slotted
    dataclass, a base class of its own, a ``__post_init__``, a field left out of ``__init__``).
    """
    fields = dataclasses.fields(cls)
    names = tuple(f.name for f in fields)
    slots = getattr(cls, "__slots__", None)
    if (
        cls.__bases__ != (object,)
        or tuple(slots or ()) != names
        or hasattr(cls, "__post_init__")
        or any(not f.init for f in fields)
    ):
        return cls
    twin = type(f"_Open{cls.__name__}", (), {"__slots__": names, "__module__": __name__})
    # The constructor's text is fixed but for the field names, which are
    # identifiers (dataclasses checks them): one store per slot, then the swap.
    defaults = {f"_default_{f.name}": f.default for f in fields if f.default is not dataclasses.MISSING}
    factories = {f"_factory_{f.name}": f.default_factory for f in fields if f.default_factory is not dataclasses.MISSING}
    for f in fields:  # a default factory: a marker as the default, the factory called in its place
        if f"_factory_{f.name}" in factories:
            defaults[f"_default_{f.name}"] = _FACTORY
    params = ", ".join(n if f"_default_{n}" not in defaults else f"{n}=_default_{n}" for n in names)
    calls = "".join(f"    if {n} is _FACTORY:\n        {n} = _factory_{n}()\n" for n in names if f"_factory_{n}" in factories)
    stores = "".join(f"    o.{n} = {n}\n" for n in names)
    source = f"def make({params}):\n{calls}    o = twin()\n{stores}    o.__class__ = cls\n    return o\n"
    scope: dict[str, Any] = {"twin": twin, "cls": cls, "_FACTORY": _FACTORY, **defaults, **factories}
    exec(compile(source, f"<maker of {cls.__qualname__}>", "exec"), scope)
    make = scope["make"]
    make.__doc__ = f"``{cls.__qualname__}(...)`` without the frozen dataclass's ``__init__`` (see pfa.frozen)."
    try:  # the layouts must agree; CPython says so on the first swap
        probe = make(*([None] * len(names)))
    except TypeError:
        return cls
    if type(probe) is not cls:
        return cls
    return make
