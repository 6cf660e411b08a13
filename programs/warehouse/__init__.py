"""The simulated warehouse of the PROFETA paper's forklift case study (section 6).

``from warehouse import *`` gives a program what the paper's Program 1
assumes is declared: the beliefs and sensors of Table 2, the actions of
Table 3 (plus ``alarm()`` and ``report_and_halt()``), and three helpers to
plug them in: :func:`sensors`, :func:`bring_to_beliefs`, :func:`exit_status`.

Modules: :mod:`.layout` (the Fig. 6 map), :mod:`.graph` (roads and the
Dijkstra planner, Program 2), :mod:`.robot` (motion controller and lift),
:mod:`.objects` (pallets, people), :mod:`.world` (the simulation, on the
engine's time), :mod:`.report` (log, end state, summary), :mod:`.floor` (what
a fleet's forklifts share), :mod:`.scenario` (data files), :mod:`.bindings`
(the PROFETA classes), :mod:`.svg` (picture).
"""

from .bindings import *  # noqa: F401,F403
from .bindings import __all__ as _bindings_all
from .scenario import Scenario, ScenarioError, load_scenario, select_scenario
from .world import World

__all__ = list(_bindings_all) + ["World", "Scenario", "ScenarioError", "load_scenario", "select_scenario"]
