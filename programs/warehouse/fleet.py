"""The warehouse side of the fleet (programs/fleet_*.pfa): what a dispatcher and its forklifts need.

In one process the forklifts of a fleet share one floor (``warehouse/floor.py``:
the pallets, and sight of each other); over Zenoh each drives its own copy of
the warehouse, in its own process. The dispatcher says which pallets are
whose, and a forklift's scanner looks past the others' (``World.assign``).
What is new in the programs is written in ``.pfa`` (programs/fleet_*.pfa);
this module only connects them to the simulation:

* ``PalletList`` (the dispatcher's sensor): ``pallet_at(Station, Type)`` for
  every pallet of the scenario, once;
* ``take_only(Stations)`` (a forklift's action): from now on, move only the
  pallets of these stations;
* ``DeliverySensor`` (a forklift's sensor): ``delivered_here(Station, Depot)``
  when a pallet is set down at a depot;
* ``in_yard(X, Y)`` (for a forklift's guards): whether a point is in the parking
  yard, where a forklift waits for the aisle (programs/fleet_aisle.pfa);
* ``fleet_summary()`` (the dispatcher's action): the warehouse summary from
  the deliveries the forklifts reported (``done(Station, Depot, Robot)``).
"""

from __future__ import annotations

import sys
from typing import Any

from profeta_lang.core.entities import Action, Belief, Reactor, Sensor

from .bindings import current_world
from .floor import in_yard
from .layout import DEPOTS
from .scenario import load_scenario

__all__ = ["pallet_at", "pallets_known", "delivered_here", "PalletList", "DeliverySensor", "take_only", "fleet_summary",
           "in_yard"]


class pallet_at(Belief):
    """pallet_at(Station, Type): the scenario has a pallet of Type in Station's slot."""


class pallets_known(Reactor):
    """pallets_known(N): every pallet_at(...) of the scenario has been said, N of them (after them, in order)."""


class delivered_here(Reactor):
    """delivered_here(Station, Depot): this forklift set the pallet from Station down at Depot."""


class PalletList(Sensor):
    """The dispatcher's view of the warehouse: every pallet of the scenario, asserted once."""

    def __init__(self) -> None:
        self._done = False

    def sense(self) -> Any:
        if self._done:
            return None
        self._done = True
        pallets = load_scenario().pallets
        return [pallet_at(station, ptype) for station, ptype in pallets] + [pallets_known(len(pallets))]


class DeliverySensor(Sensor):
    """A forklift's: asserts delivered_here(Station, Depot) for each pallet it delivers."""

    def sense(self) -> Any:
        world = current_world(self.engine)
        world.sync(self.engine)
        done = world.take_delivery()
        return delivered_here(*done) if done is not None else None


class take_only(Action):
    """take_only(Stations): this forklift moves the pallets of these stations (a list), no other."""

    def execute(self) -> None:
        world = current_world(self.engine)
        world.sync(self.engine)
        world.assign(self[0])


class fleet_summary(Action):
    """fleet_summary(): the dispatcher prints where every pallet ended up, and who took it there."""

    def execute(self) -> None:
        engine = self.engine
        done = {f.args[0]: (f.args[1], f.args[2]) for f in engine.kb.query(_pattern("done", 3))}
        pallets = [(f.args[0], f.args[1]) for f in engine.kb.query(_pattern("pallet_at", 2))]
        lines = ["---- fleet summary ----"]
        for depot in DEPOTS:
            here = sorted(f"{s} by {done[s][1]}" for s, _ in pallets if s in done and done[s][0] == depot)
            lines.append(f"{depot}: {len(here)} pallet{'s' if len(here) != 1 else ''} ({', '.join(here) or '-'})")
        left = sorted(s for s, _ in pallets if s not in done)
        lines.append(f"not delivered: {', '.join(left) or 'none'}")
        lines.append("result: " + ("OK (every pallet delivered)" if not left else "FAILED"))
        sys.stdout.write("".join(f"{engine.output_prefix}{line}\n" for line in lines))
        sys.stdout.flush()
        engine.halt(0 if not left else 1)


def _pattern(name: str, arity: int) -> Any:
    from profeta_lang.core import ir
    from profeta_lang.core.terms import ANON

    return ir.Atom(name, (ANON,) * arity)
