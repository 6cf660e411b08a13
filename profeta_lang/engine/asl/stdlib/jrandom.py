"""``java.util.Random`` as a ``random.Random``: the numbers a Jason agent draws after ``.set_random_seed(N)``.

Jason's ``.random``, ``math.random`` and ``.set_random_seed`` share one
``java.util.Random`` per agent, and programs (Jason's own tests among them)
expect its numbers for a seed: after ``.set_random_seed(20)``,
``math.random(10)`` is 7.32... This class is that generator, the 48-bit
linear congruential one Java specifies, behind Python's interface:
``random()`` is ``nextDouble()``, and ``randrange``, ``choice`` and
``shuffle`` draw through ``nextInt(n)``, so ``shuffle`` is
``Collections.shuffle`` and ``choice`` is ``list.get(nextInt(size))``.
"""

from __future__ import annotations

import os
import random

__all__ = ["JavaRandom"]

_MULTIPLIER = 0x5DEECE66D
_ADDEND = 0xB
_MASK = (1 << 48) - 1


class JavaRandom(random.Random):
    """A ``random.Random`` whose numbers are ``java.util.Random``'s for the same seed."""

    def __init__(self, seed: int | None = None):
        self._state = 0
        super().__init__(seed)

    def seed(self, a=None, version: int = 2) -> None:
        """Java's ``setSeed(a)`` (a number; None: an unpredictable one, as ``new Random()``)."""
        if a is None:
            a = int.from_bytes(os.urandom(8), "big")
        self._state = (int(a) ^ _MULTIPLIER) & _MASK
        self.gauss_next = None

    def _next(self, bits: int) -> int:
        """Java's ``next(bits)``: the state's top ``bits`` bits, as a signed 32-bit int."""
        self._state = (self._state * _MULTIPLIER + _ADDEND) & _MASK
        r = self._state >> (48 - bits)
        return r - (1 << 32) if r & (1 << 31) else r

    def random(self) -> float:
        """Java's ``nextDouble()``: in [0, 1)."""
        return ((self._next(26) << 27) + self._next(27)) * (1.0 / (1 << 53))

    def next_int(self, bound: int) -> int:
        """Java's ``nextInt(bound)``: in [0, bound)."""
        if bound <= 0:
            raise ValueError("bound must be positive")
        if bound & -bound == bound:  # a power of two
            return (bound * self._next(31)) >> 31
        while True:
            bits = self._next(31)
            val = bits % bound
            if bits - val + (bound - 1) < (1 << 31):  # Java's int overflow test: retry the top's uneven part
                return val

    def _randbelow(self, n: int) -> int:  # what randrange, choice and shuffle draw with
        return self.next_int(n)

    def getrandbits(self, k: int) -> int:
        """``k`` bits from Java's ``next(32)`` calls (for the methods of ``random.Random`` that want bits)."""
        out, have = 0, 0
        while have < k:
            out = (out << 32) | (self._next(32) & 0xFFFFFFFF)
            have += 32
        return out >> (have - k)

    def getstate(self) -> tuple:
        return ("java.util.Random", self._state, self.gauss_next)

    def setstate(self, state: tuple) -> None:
        _, self._state, self.gauss_next = state
