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

import io
import os
import sys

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


class quiet:
    """Drop what is written to stdout and stderr, at the Python and the file-descriptor level.

    ``with quiet(): ...``. A class rather than a generator: a world goes
    through it at every step, and a generator-based context manager cost
    more than the descriptors' swaps it makes (W15, bench/README.md).
    """

    __slots__ = ("_saved", "_out", "_err")

    def __enter__(self) -> None:
        out, err = sys.stdout, sys.stderr
        for stream in (out, err):
            try:
                stream.flush()  # what the program wrote before stays, in its order
            except Exception:  # noqa: BLE001 - a closed or odd stream: nothing to keep
                pass
        saved = self._saved = []
        devnull = _devnull if _devnull is not None else _null_fd()
        try:
            for fd in (1, 2):
                try:
                    saved.append((fd, os.dup(fd)))
                    os.dup2(devnull, fd)
                except OSError:  # no such descriptor (a daemon): nothing to silence there
                    pass
        except BaseException:
            self._restore()
            raise
        self._out, self._err = out, err
        sys.stdout = sys.stderr = _NULL

    def __exit__(self, *exc: object) -> None:
        sys.stdout, sys.stderr = self._out, self._err
        self._restore()

    def _restore(self) -> None:
        for fd, copy in self._saved:
            os.dup2(copy, fd)
            os.close(copy)
