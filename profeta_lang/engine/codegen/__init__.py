"""Plans compiled to Python source at load (docs/compile.md).

For each :class:`ir.Plan` this package writes one small Python module:

* ``applies(kb, args) -> bindings | None``: the trigger's match (R02) and the
  context (R03) as nested loops over the KB's buckets, the variables held in
  Python locals and the guards called with them as arguments;
* ``run(eng, cur) -> steps run``: the body as straight-line code, one block
  per step, resumable at any step (``cur.pc``): it returns when the body
  ends, when a step pushed an intention (a goal, R10; ``-goal``, R11), when
  ``halt()`` ran (R16), or after a failure (R12). The engine's intention loop
  calls it and looks up between calls (R18, R21).

What a step does beyond its own work stays in one place, the engine:
asserting and retracting (``Engine._assert`` / ``_retract``, R04, R05, R09),
plan selection (``Engine._choose``, R02, R03), failures (``_step_failed``,
R12), actions that are asynchronous or observed (``_run_action``). The
generated code only saves the interpretation: the opcode dispatch, the
argument recipes, the closure chain of the context; and it writes out the
common case of a few of those paths (docs/compile.md, "Inline forms"):
pure guards and statements as Python expressions over its locals, a
singleton's replacement, a plain belief's retraction, the goal dispatch of
an unobserved engine, and a
plan's tail call to itself as a loop of its ``run`` ("Tail calls"). Each
falls back to the engine's general path in every other case.

Every runtime value a plan needs (names, constants, guard functions,
statement runners) is passed to the module's ``make(C)`` as a tuple, so the
source depends on the plan's shape only: plans of one shape share one code
object (:data:`.build._CODE`, keyed by the source without comments), and
``profeta compile --show`` prints the source with ``# file:line`` comments
and the constants written out.

The parts: :mod:`.source` (a module's text and constants), :mod:`.context`
(``applies``), :mod:`.body` (``run``), :mod:`.templates` (what each step is
compiled to), :mod:`.tailcall` (a plan that achieves its own goal last) and
:mod:`.build` (compiling, caching, ``profeta compile --show``). May import:
:mod:`profeta_lang.core` and the engine's :mod:`..steps`, :mod:`..queues`,
:mod:`..pyexec` and :mod:`..rules` (rule queries, ``not`` and ``|``), never
the engine's parts that run the cycle.
"""

from .build import GENERATED_FILE, build, cache_info, compile_program, plan_source
from .source import PlanSource

__all__ = ["PlanSource", "plan_source", "build", "compile_program", "cache_info", "GENERATED_FILE"]
