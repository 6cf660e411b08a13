"""Programs that drive simulated worlds: Gymnasium and PettingZoo environments (docs/simulators.md, R39).

A binding module makes a :class:`Sim` (how to make the environment, its seed
and step time), a sensor from a mapping of observations to beliefs
(:meth:`Sim.sensor`) and commands (subclasses of ``sim.Command``); a ``.pfa``
file imports it. The actions of a cycle become one ``step()``, the engine's
virtual clock and the world's time are one, and the same seed gives the same
trace. The simulators themselves are the optional extra ``sim``; this package
imports none of them (:func:`need` does, for a binding).
"""

from .bind import Sim, episode_over
from .need import MissingSimulator, need
from .quiet import quiet
from .render import request_render
from .world import Reading, World

__all__ = ["MissingSimulator", "Reading", "Sim", "World", "episode_over", "need", "quiet", "request_render"]
