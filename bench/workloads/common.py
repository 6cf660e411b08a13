"""Helpers shared by the workloads: peer loading, quiet reporting, timing."""

from __future__ import annotations

import io
import re
import time
from pathlib import Path
from typing import Any, Callable

PEERS = Path(__file__).resolve().parent.parent / "peers"
HERE = Path(__file__).resolve().parent


def quiet(diagnostic: Any) -> None:
    """A reporter that drops diagnostics (the workloads raise none; a warning must not cost I/O)."""


def with_number(text: str, functor: str, value: int) -> str:
    """``text`` with the number in the first ``functor(<number>)`` replaced by ``value``."""
    new, count = re.subn(rf"\b{functor}\(\d+\)", f"{functor}({value})", text, count=1)
    if count != 1:
        raise ValueError(f"no {functor}(<number>) in the program")
    return new


def asl_source(name: str, text: str | None = None) -> io.StringIO:
    """An ``.asl`` file of ``peers/`` (or ``text`` standing for it) as python-agentspeak reads it."""
    source = io.StringIO(text if text is not None else (PEERS / name).read_text())
    source.name = name  # python-agentspeak names the agent after its source file
    return source


def clocked(fn: Callable[[], Any]) -> tuple[float, Any]:
    """``(seconds, result)`` of calling ``fn`` once."""
    start = time.perf_counter()
    result = fn()
    return time.perf_counter() - start, result
