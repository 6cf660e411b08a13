"""Scenarios as data: which stations hold pallets, the ``bring_to`` map, obstacles.

A scenario is a JSON file in ``programs/scenarios/``::

    {
      "description": "two pallets, a worker on the middle corridor",
      "pallets": {"c2": "pallet-type-a", "c5": "pallet-type-b"},
      "bring_to": {"pallet-type-a": "dep1", "pallet-type-b": "dep2"},
      "obstacles": [
        {"name": "worker", "segment": ["m1", "m2"], "at": 0.85,
         "time": 60.0, "duration": 45.0}
      ],
      "time_limit": 3600
    }

``pallets`` maps a station to the type of the pallet standing in its slot.
``bring_to`` is the depot for each type (the program turns it into
``bring_to(T, D)`` beliefs). An obstacle is a person standing on a road:
on edge ``segment`` at fraction ``at`` of the way from its first node, from
``time`` for ``duration`` simulated seconds. ``time_limit`` (simulated
seconds, default 3600) ends a run that got stuck.

Which scenario a run uses: :func:`select_scenario` -- an explicit name or
path, else the environment variable ``PROFETA_SCENARIO``, else ``default``.
A bare name means ``programs/scenarios/<name>.json``.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

from .layout import DEPOTS, NODES, STATIONS, EDGES

__all__ = [
    "Obstacle",
    "Scenario",
    "ScenarioError",
    "SCENARIO_DIR",
    "SCENARIO_ENV",
    "select_scenario",
    "load_scenario",
    "parse_scenario",
]

#: Where named scenarios live.
SCENARIO_DIR = Path(__file__).resolve().parent.parent / "scenarios"
#: The environment variable that names the scenario of a run.
SCENARIO_ENV = "PROFETA_SCENARIO"


class ScenarioError(ValueError):
    """A scenario file that cannot be used, with the file and the reason."""


@dataclass(frozen=True, slots=True)
class Obstacle:
    """A person standing on a road for a while."""

    name: str
    segment: tuple[str, str]
    at: float
    time: float
    duration: float


@dataclass(frozen=True, slots=True)
class Scenario:
    """Everything that differs from one run of the warehouse to another."""

    name: str
    description: str
    pallets: tuple[tuple[str, str], ...]
    """(station, pallet type), in station order."""
    bring_to: tuple[tuple[str, str], ...]
    """(pallet type, depot), in file order."""
    obstacles: tuple[Obstacle, ...]
    time_limit: float = 3600.0

    def depot_for(self, pallet_type: str) -> str | None:
        """The depot pallets of ``pallet_type`` belong to, or None."""
        for t, d in self.bring_to:
            if t == pallet_type:
                return d
        return None


def select_scenario(name: str | os.PathLike[str] | None = None) -> Path:
    """The scenario file a run uses: ``name``, else ``$PROFETA_SCENARIO``, else ``default``."""
    if name is None or str(name) == "":
        name = os.environ.get(SCENARIO_ENV) or "default"
    text = str(name)
    path = Path(text)
    if path.suffix == "" and os.sep not in text and "/" not in text:
        path = SCENARIO_DIR / f"{text}.json"
    if not path.is_file():
        known = ", ".join(sorted(p.stem for p in SCENARIO_DIR.glob("*.json")))
        raise ScenarioError(f"{path}: no such scenario (known: {known})")
    return path


def load_scenario(name: str | os.PathLike[str] | None = None) -> Scenario:
    """Read and check the scenario chosen by :func:`select_scenario`."""
    path = select_scenario(name)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as e:
        raise ScenarioError(f"{path}:{e.lineno}:{e.colno}: {e.msg}") from None
    return parse_scenario(data, name=path.stem, source=str(path))


def parse_scenario(data: dict, name: str = "scenario", source: str = "<scenario>") -> Scenario:
    """Check a scenario given as parsed JSON and build it."""

    def bad(msg: str) -> ScenarioError:
        return ScenarioError(f"{source}: {msg}")

    if not isinstance(data, dict):
        raise bad("the top level must be an object")
    known_keys = {"description", "pallets", "bring_to", "obstacles", "time_limit"}
    for key in data:
        if key not in known_keys:
            raise bad(f"unknown key {key!r} (expected one of {', '.join(sorted(known_keys))})")
    pallets_in = data.get("pallets", {})
    if not isinstance(pallets_in, dict):
        raise bad("'pallets' must map stations to pallet types")
    for station, ptype in pallets_in.items():
        if station not in STATIONS:
            raise bad(f"pallet at {station!r}: not a station (stations are {', '.join(STATIONS)})")
        if not isinstance(ptype, str) or not ptype:
            raise bad(f"pallet at {station}: the type must be a non-empty string")
    pallets = tuple((s, pallets_in[s]) for s in STATIONS if s in pallets_in)
    bring_in = data.get("bring_to", {})
    if not isinstance(bring_in, dict):
        raise bad("'bring_to' must map pallet types to depots")
    for ptype, depot in bring_in.items():
        if depot not in DEPOTS:
            raise bad(f"bring_to {ptype!r}: {depot!r} is not a depot ({', '.join(DEPOTS)})")
    obstacles = []
    edges = set(EDGES) | {(b, a) for a, b in EDGES}
    for i, o in enumerate(data.get("obstacles", [])):
        where = f"obstacle {i + 1}"
        if not isinstance(o, dict):
            raise bad(f"{where}: must be an object")
        seg = o.get("segment")
        if not (isinstance(seg, list) and len(seg) == 2 and all(n in NODES for n in seg)):
            raise bad(f"{where}: 'segment' must be two node names")
        if tuple(seg) not in edges:
            raise bad(f"{where}: {seg[0]}-{seg[1]} is not a road of the warehouse")
        try:
            at, t, dur = float(o.get("at", 0.5)), float(o["time"]), float(o["duration"])
        except (KeyError, TypeError, ValueError):
            raise bad(f"{where}: needs numbers 'time' and 'duration' (and optional 'at')") from None
        if not 0.0 <= at <= 1.0 or t < 0 or dur <= 0:
            raise bad(f"{where}: need 0 <= at <= 1, time >= 0, duration > 0")
        obstacles.append(Obstacle(str(o.get("name", f"person{i + 1}")), (seg[0], seg[1]), at, t, dur))
    limit = data.get("time_limit", 3600.0)
    if not isinstance(limit, (int, float)) or limit <= 0:
        raise bad("'time_limit' must be a positive number of seconds")
    return Scenario(
        name=name,
        description=str(data.get("description", "")),
        pallets=pallets,
        bring_to=tuple(bring_in.items()),
        obstacles=tuple(obstacles),
        time_limit=float(limit),
    )
