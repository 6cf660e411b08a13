"""Between the compiler's spans (paths, 1-based character columns) and the protocol's locations."""

from __future__ import annotations

from pathlib import Path
from urllib.parse import unquote, urlparse

from lsprotocol import types as T

from ..core.ir import Span
from .positions import Codec

__all__ = ["path_of", "uri_of", "Lines"]


def path_of(uri: str) -> str:
    """The file a ``file://`` URI names (resolved)."""
    parsed = urlparse(uri)
    return str(Path(unquote(parsed.path)).resolve()) if parsed.scheme == "file" else uri


def uri_of(path: str) -> str:
    """The ``file://`` URI of a path."""
    return Path(path).resolve().as_uri()


class Lines:
    """Converts positions in one file, reading its lines once."""

    def __init__(self, text: str, codec: Codec) -> None:
        self.lines = text.split("\n")
        self.codec = codec

    def line(self, n: int) -> str:
        """Line ``n`` (0-based), "" past the end."""
        return self.lines[n] if 0 <= n < len(self.lines) else ""

    def position(self, line: int, column: int) -> T.Position:
        """The protocol position of a 1-based line and 1-based character column."""
        text = self.line(line - 1)
        return T.Position(max(0, line - 1), self.codec.to_units(text, max(0, column - 1)))

    def range(self, span: Span) -> T.Range:
        """The protocol range of ``span`` (to the end of its line when it has no end)."""
        start = self.position(span.line, span.column)
        if span.end_line is None or span.end_column is None:
            end_line, end_col = span.line, len(self.line(span.line - 1)) + 1
        else:
            end_line, end_col = span.end_line, span.end_column
        end = self.position(end_line, end_col)
        if (end.line, end.character) < (start.line, start.character):
            end = start
        return T.Range(start, end)

    def cursor(self, pos: T.Position) -> tuple[int, int]:
        """(1-based line, 1-based character column) of a protocol position."""
        text = self.line(pos.line)
        return pos.line + 1, self.codec.to_chars(text, pos.character) + 1
