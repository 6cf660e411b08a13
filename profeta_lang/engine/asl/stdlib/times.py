"""Jason's clock readings: ``.date``, ``.time``, ``.nano_time`` and the function ``system.time``.

Jason reads the computer's clock. Here the agent's clock decides when it is
a virtual one (``ctx.clock.virtual``, as :class:`~profeta_lang.core.clock.VirtualClock`):
its ``now()`` is then read as seconds since 1970-01-01 00:00 UTC, so that a
run on virtual time reads the same date and time every time (and a replay
too). Otherwise it is the real date and time, in the local time zone as
Java's ``GregorianCalendar`` gives it.
"""

from __future__ import annotations

import time as _time
from typing import Any

from ..unify import unify
from .registry import function, internal, resolved

__all__ = ["wall_seconds"]


def _virtual(ctx: Any) -> Any:
    clock = getattr(ctx, "clock", None)
    return clock if clock is not None and getattr(clock, "virtual", False) else None


def _reading(ctx: Any, name: str, read: Any) -> Any:
    """A reading of the computer's clock; a recording or replaying clock (``profeta run --record``) keeps or gives it."""
    hook = getattr(getattr(ctx, "clock", None), name, None)
    return hook(read) if hook is not None else read()


def wall_seconds(ctx: Any) -> float:
    """Seconds since the epoch: the agent's virtual clock's ``now()``, or the real time."""
    clock = _virtual(ctx)
    return clock.now() if clock is not None else _reading(ctx, "wall_reading", _time.time)


def _calendar(ctx: Any) -> tuple[_time.struct_time, int]:
    """The date and time now, and its milliseconds (UTC on a virtual clock, local time on the real one)."""
    t = wall_seconds(ctx)
    parts = _time.gmtime(t) if _virtual(ctx) is not None else _time.localtime(t)
    return parts, int(t * 1000) % 1000


def _all(pairs: list, env: dict) -> tuple:
    for a, b in pairs:
        env = unify(a, b, env)
        if env is None:
            return ()
    return (env,)


@internal(".date", arity=3)
def date(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.date(Y, M, D)``: today's year, month (1-12) and day of the month."""
    y, m, d = resolved(args, env)
    now, _ = _calendar(ctx)
    return _all([(y, now.tm_year), (m, now.tm_mon), (d, now.tm_mday)], env)


@internal(".time", arity=(3, 4))
def time(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.time(H, M, S[, MS])``: the hour (0-23), minute, second (and millisecond) now."""
    a = resolved(args, env)
    now, ms = _calendar(ctx)
    pairs = [(a[0], now.tm_hour), (a[1], now.tm_min), (a[2], now.tm_sec)]
    if len(a) == 4:
        pairs.append((a[3], ms))
    return _all(pairs, env)


@internal(".nano_time", arity=1)
def nano_time(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.nano_time(T)``: a time in nanoseconds, for measuring how long something takes (Java's ``System.nanoTime``)."""
    (t,) = resolved(args, env)
    clock = _virtual(ctx)
    ns = round(clock.now() * 1_000_000_000) if clock is not None else _reading(ctx, "wall_reading", _time.perf_counter_ns)
    return _all([(t, ns)], env)


@function("system.time", arity=0)
def system_time(args: tuple, ctx: Any) -> float:
    """``system.time``: milliseconds since the epoch (Java's ``System.currentTimeMillis``)."""
    return float(int(wall_seconds(ctx) * 1000))
