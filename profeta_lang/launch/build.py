"""Building an engine from a compiled program, with the program's own options applied.

``profeta run``, ``profeta repl`` and the pytest plugin (``profeta_lang.testing``)
all start a program through :func:`build_engine` and read its run limits
through :func:`run_limits`, so one program runs on the same clock, polls its
sensors at the same period and stops at the same cycle limit whichever way it
is started. ``Engine.load`` itself only adds plans, sensors, beliefs and goals;
the options (``option virtual_time``, ``poll_period``, ``max_cycles``,
``wall_timeout``, ``cycle_time_limit``, ``cycle_step_limit``, see
``docs/language.md``) are applied here.

>>> from profeta_lang.pfa import load_program
>>> from profeta_lang.launch import build_engine, run_limits
>>> program = load_program("programs/counting.pfa")          # doctest: +SKIP
>>> engine = build_engine(program)                          # doctest: +SKIP
>>> engine.run(**run_limits(program))                        # doctest: +SKIP
"""

from __future__ import annotations

from typing import Any, Callable

from ..core import ir
from ..core.clock import Clock, RealClock, VirtualClock
from ..core.errors import Diagnostic
from ..engine.machine import Engine
from ..python.dsl import PROFETA

__all__ = ["uses_virtual_time", "build_engine", "run_limits", "watchdog_options", "DEFAULT_CYCLE_TIME_LIMIT"]

#: The watchdog's time budget for one cycle when nothing says otherwise (R18).
DEFAULT_CYCLE_TIME_LIMIT = 10.0


def watchdog_options(options: dict, time_limit: float | None = None, step_limit: int | None = None) -> dict:
    """Engine keyword arguments for the watchdog (R18): the command line, else the program's options, else the default."""
    seconds = time_limit if time_limit is not None else options.get("cycle_time_limit", DEFAULT_CYCLE_TIME_LIMIT)
    steps = step_limit if step_limit is not None else options.get("cycle_step_limit")
    return {
        "cycle_time_limit": float(seconds) if seconds else None,
        "cycle_step_limit": int(steps) if steps else None,
    }


def uses_virtual_time(program: ir.Program | None, override: bool | None = None, *, default: bool = False) -> bool:
    """Whether ``program`` runs on a virtual clock.

    ``override`` (a command line's ``--virtual-time``/``--real-time``) wins;
    else the program's ``option virtual_time``; else ``default`` (an empty
    REPL session uses virtual time, ``profeta run`` real time).
    """
    if override is not None:
        return bool(override)
    if program is None:
        return default
    return bool(program.options.get("virtual_time", default))


def build_engine(
    program: ir.Program | None,
    *,
    virtual: bool | None = None,
    clock: Clock | None = None,
    reporter: Callable[[Diagnostic], None] | None = None,
    poll_period: float | None = None,
    load: bool = True,
    observers: tuple = (),
    cycle_time_limit: float | None = None,
    cycle_step_limit: int | None = None,
    default: bool = True,
    name: str | None = None,
) -> Any:
    """A new :class:`~profeta_lang.engine.Engine` for ``program``, configured by its options.

    Args:
        program: the compiled program (``None``: an empty engine with the defaults).
        virtual: force a virtual (True) or real (False) clock; None: the program's
            ``option virtual_time`` (real time when it does not say).
        clock: use this clock instead of making one (``virtual`` is then ignored).
        reporter: receives every diagnostic (default: printed on stderr).
        poll_period: overrides ``option poll_period``.
        load: load the program (plans, sensors, start-up beliefs and goals); pass
            False to add observers or change the program's setup first, then call
            ``engine.load(program)`` yourself (a replay does).
        observers: trace observers added before the program is loaded, so that
            they see everything from its first sensor on.
        cycle_time_limit, cycle_step_limit: override the watchdog's
            ``option cycle_time_limit`` / ``cycle_step_limit`` (R18; 0: none).
        default: make it ``PROFETA``'s engine (once loaded), so that the paper's
            ``PROFETA.assert_belief(...)`` inside the program's actions reaches it.
        name: the agent's name (R23); default: ``option name``, else ``agent``.
    """
    if clock is None:
        clock = VirtualClock() if uses_virtual_time(program, virtual) else RealClock()
    kwargs: dict[str, Any] = {}
    if reporter is not None:
        kwargs["reporter"] = reporter
    options = dict(program.options) if program is not None else {}
    if poll_period is None and "poll_period" in options:
        poll_period = float(options["poll_period"])
    if poll_period is not None:
        kwargs["poll_period"] = float(poll_period)
    kwargs.update(watchdog_options(options, cycle_time_limit, cycle_step_limit))
    kwargs["name"] = name or str(options.get("name") or "agent")
    engine = Engine(clock, **kwargs)
    engine.program_options.update(options)
    for fn in observers:
        engine.add_observer(fn)
    if program is not None and load:
        engine.load(program)
    if default:
        PROFETA.use(engine)
    return engine


def run_limits(program: ir.Program | None, *, max_cycles: int | None = None,
               wall_timeout: float | None = None) -> dict[str, Any]:
    """The ``max_cycles`` and ``wall_timeout`` arguments of ``engine.run`` for ``program``.

    Explicit values (a command line's ``--max-cycles``/``--timeout``) win over
    the program's ``option max_cycles`` / ``option wall_timeout``.
    """
    options = program.options if program is not None else {}
    if max_cycles is None and options.get("max_cycles") is not None:
        max_cycles = int(options["max_cycles"])
    if wall_timeout is None and options.get("wall_timeout") is not None:
        wall_timeout = float(options["wall_timeout"])
    return {"max_cycles": max_cycles, "wall_timeout": wall_timeout}
