"""Columns as the protocol counts them.

The compiler's spans count characters (1-based); the Language Server Protocol
counts code units of the negotiated encoding, UTF-16 unless the client and
server agree otherwise (0-based). A plan with ``show("é→😀")`` has the same
character and UTF-16 columns up to the emoji, which counts two UTF-16 units.
"""

from __future__ import annotations

__all__ = ["Codec"]


class Codec:
    """Converts columns between characters and one encoding's code units (``utf-16``, ``utf-8``, ``utf-32``)."""

    def __init__(self, encoding: str = "utf-16") -> None:
        self.encoding = encoding.lower()

    def _units(self, ch: str) -> int:
        if self.encoding == "utf-8":
            return len(ch.encode("utf-8"))
        if self.encoding == "utf-32":
            return 1
        return 2 if ord(ch) > 0xFFFF else 1

    def to_units(self, line: str, chars: int) -> int:
        """The code-unit column of the character column ``chars`` (both 0-based) on ``line``."""
        if self.encoding == "utf-32" or line.isascii():
            return chars
        return sum(self._units(c) for c in line[:chars]) + max(0, chars - len(line))

    def to_chars(self, line: str, units: int) -> int:
        """The character column (0-based) of the code-unit column ``units`` on ``line``."""
        if self.encoding == "utf-32" or line.isascii():
            return units
        seen = 0
        for i, c in enumerate(line):
            if seen >= units:
                return i
            seen += self._units(c)
        return len(line) + max(0, units - seen)
