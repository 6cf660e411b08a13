"""The Python front end: plans written with the paper's operators, and the ``PROFETA`` object.

``+b("X") / ctx >> [ ... ]`` builds a plan of the Plan IR (``rule(head, body)``
a rule) and hands it to the engine being defined (``PROFETA``'s, or the one named by ``with defining(...)``):
:mod:`.dsl` installs its builder in :mod:`profeta_lang.core.entities`, whose
classes define the operators. May import: :mod:`profeta_lang.core` and
:mod:`profeta_lang.engine`.
"""

from .dsl import PROFETA, PlanCollector, build_plan, defining, rule, stage

__all__ = ["PROFETA", "PlanCollector", "build_plan", "defining", "rule", "stage"]
