"""Keeping a simulator's own prints out of the program's output.

Simulators print: banners at import, log lines while stepping, warnings from
C extensions. A program's output is its log (golden files compare it byte for
byte), so everything the simulator writes while the adapter calls it goes
nowhere: :func:`quiet` points file descriptors 1 and 2 at the null device
(what C code and loggers that hold the original stream write to) and
``sys.stdout``/``sys.stderr`` at a null writer (what Python's ``print`` and a
capturing test harness see), then puts everything back. Exceptions still
propagate: only text is dropped.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
from typing import Iterator

__all__ = ["quiet"]


class _Null(io.TextIOBase):
    """A text stream that swallows what it is given."""

    def write(self, text: str) -> int:
        return len(text)


_NULL = _Null()
_devnull: int | None = None  # the null device, opened once: quiet() runs at every step of a world


def _null_fd() -> int:
    global _devnull
    if _devnull is None:
        _devnull = os.open(os.devnull, os.O_WRONLY)
    return _devnull


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Drop what is written to stdout and stderr, at the Python and the file-descriptor level."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()  # what the program wrote before stays, in its order
    saved: list[tuple[int, int]] = []
    devnull = _null_fd()
    try:
        for fd in (1, 2):
            try:
                saved.append((fd, os.dup(fd)))
                os.dup2(devnull, fd)
            except OSError:  # no such descriptor (a daemon): nothing to silence there
                pass
        out, err = sys.stdout, sys.stderr
        sys.stdout = sys.stderr = _NULL
        try:
            yield
        finally:
            sys.stdout, sys.stderr = out, err
    finally:
        for fd, copy in saved:
            os.dup2(copy, fd)
            os.close(copy)
