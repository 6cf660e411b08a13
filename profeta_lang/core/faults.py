"""Saying what user code did wrong, without ever failing while saying it.

A fault report is built from the user's own objects: an exception whose
``__str__`` raises, a sensor reading whose ``__repr__`` raises, or a
traceback through a dozen library frames. Everything here is total: it
returns text (or None) for any input and never raises, so that the engine's
reporting can never be what takes a robot down.
"""

from __future__ import annotations

import os
import sysconfig
import traceback
from types import TracebackType
from typing import Any

from .ir import Span

__all__ = ["describe", "safe_repr", "safe_str", "user_frame", "format_traceback", "is_fatal"]

_PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__))) + os.sep  # profeta_lang/


def _library_dirs() -> tuple[str, ...]:
    dirs = set()
    for key in ("stdlib", "platstdlib", "purelib", "platlib"):
        try:
            path = sysconfig.get_paths().get(key)
        except Exception:
            path = None
        if path:
            dirs.add(os.path.abspath(path) + os.sep)
    return tuple(dirs)


_LIBRARY_DIRS = _library_dirs()


def safe_str(value: Any) -> str:
    """``str(value)``, or a stand-in naming the type when ``__str__`` raises."""
    try:
        text = str(value)
        return text if isinstance(text, str) else f"<{type(value).__name__}>"
    except BaseException as exc:  # noqa: BLE001 - user code: anything may come out
        if isinstance(exc, KeyboardInterrupt):
            raise
        return f"<{_type_name(value)} whose str() raised {_type_name(exc)}>"


def safe_repr(value: Any, limit: int = 200) -> str:
    """``repr(value)`` cut to ``limit`` characters, or a stand-in when ``__repr__`` raises."""
    try:
        text = repr(value)
        if not isinstance(text, str):
            raise TypeError
    except BaseException as exc:  # noqa: BLE001
        if isinstance(exc, KeyboardInterrupt):
            raise
        return f"<{_type_name(value)} whose repr() raised {_type_name(exc)}>"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _type_name(value: Any) -> str:
    try:
        return type(value).__name__
    except BaseException:  # noqa: BLE001
        return "object"


def describe(exc: BaseException) -> str:
    """``Type: message`` of an exception, as failure reports say it (never raises)."""
    text = safe_str(exc)
    name = _type_name(exc)
    return f"{name}: {text}" if text else name


def is_fatal(exc: BaseException) -> bool:
    """True for what must end a run rather than fail a step: Ctrl-C (and the engine's own stop)."""
    return isinstance(exc, KeyboardInterrupt)


def _is_user_file(filename: str, strict: bool) -> bool:
    if not filename or filename.startswith("<frozen"):
        return False
    path = os.path.abspath(filename)
    if path.startswith(_PACKAGE_DIR):
        return False
    return not (strict and path.startswith(_LIBRARY_DIRS))


def user_frame(exc: BaseException) -> Span | None:
    """Where in the user's code ``exc`` was raised: the innermost frame of theirs.

    Frames of profeta_lang itself are skipped; so are the standard library's
    and installed packages', unless no other frame is left (an exception
    raised inside ``json.loads`` is shown at the user's call of it).
    """
    try:
        frames = traceback.extract_tb(exc.__traceback__)
    except BaseException as err:  # noqa: BLE001
        if isinstance(err, KeyboardInterrupt):
            raise
        return None
    for strict in (True, False):
        for fs in reversed(frames):
            if _is_user_file(fs.filename, strict) and fs.lineno:
                col = (getattr(fs, "colno", None) or 0) + 1
                end = getattr(fs, "end_colno", None)
                same_line = getattr(fs, "end_lineno", fs.lineno) == fs.lineno
                return Span(fs.filename, fs.lineno, col, fs.lineno if same_line else None,
                            (end + 1) if (end is not None and same_line) else None)
    return None


def format_traceback(exc: BaseException) -> str | None:
    """The whole traceback as text (shown with ``-v``), or None when it cannot be formatted."""
    tb: TracebackType | None = getattr(exc, "__traceback__", None)
    try:
        return "".join(traceback.format_exception(type(exc), exc, tb)).rstrip("\n")
    except BaseException as err:  # noqa: BLE001 - a __str__ that raises inside the formatter
        if isinstance(err, KeyboardInterrupt):
            raise
        try:
            return "".join(traceback.format_list(traceback.extract_tb(tb))) + describe(exc)
        except Exception:
            return None


# Modules of profeta_lang where a KeyboardInterrupt must not land: the
# engine's bookkeeping (KB, queues, IS, traces, recordings), whose state
# would be left half-changed. Everything else may be interrupted: user code,
# and the places where profeta_lang itself waits on the user's behalf
# (core/clock.py: ``wait_seconds`` and idle waits; engine/builtins.py). Paths from
# the package's folder; tests/test_field.py makes sure every module is classified.
_BOOKKEEPING = frozenset(
    _PACKAGE_DIR + name.replace("/", os.sep)
    for name in (
        "core/ir.py", "core/terms.py", "core/kb.py", "core/trace.py", "core/errors.py", "core/faults.py",
        "core/report.py", "core/messages.py",
        "engine/machine.py", "engine/program.py", "engine/inputs.py", "engine/timers.py", "engine/asks.py", "engine/sensing.py",
        "engine/selection.py", "engine/beliefs.py", "engine/intentions.py", "engine/lifecycle.py", "engine/loop.py",
        "engine/reporting.py", "engine/shared.py", "engine/recovery.py", "engine/workers.py", "engine/messages.py",
        "engine/waits.py", "engine/stopping.py", "engine/backlog.py",
        "engine/plans.py", "engine/queues.py", "engine/steps.py", "engine/rules.py",
        "engine/pyexec.py", "engine/codegen/body.py", "engine/codegen/build.py",
        "engine/codegen/context.py", "engine/codegen/evpath.py", "engine/codegen/source.py", "engine/codegen/tailcall.py",
        "engine/codegen/templates.py",
        "agents/bus.py", "agents/system.py", "agents/dozing.py", "agents/keys.py", "agents/zenoh.py",
        "agents/zenoh_bus.py", "agents/guard.py",
        "replay/player.py", "replay/recorder.py", "replay/recording.py", "replay/values.py", "views/trace.py",
        # an engine's Events (a KeyboardInterrupt inside `with` on their shared lock could
        # leave it held, and every sensor thread waiting on it), and the collector's pause
        "engine/lazyevent.py", "core/gcpause.py",
        "engine/codegen/<compiled plans>",  # the plans' generated code (codegen.GENERATED_FILE)
    )
)


def interruptible(frame: Any) -> bool:
    """True when a signal that came while ``frame`` ran may raise there (R21).

    The innermost frame that is not the standard library's or an installed
    package's decides: the engine's bookkeeping is not interruptible; user
    code (and profeta_lang's waits) is. Library frames are looked through,
    so a ``gzip`` write of a recording is not broken off, while a user's
    ``time.sleep`` or ``socket.recv`` is.
    """
    while frame is not None:
        filename = frame.f_code.co_filename
        path = os.path.abspath(filename) if filename and not filename.startswith("<") else filename
        if path in _BOOKKEEPING:
            return False
        if not (path and path.startswith(_LIBRARY_DIRS)):
            return True
        frame = frame.f_back
    return True
