"""Reading a ``.pfa`` file: UTF-8 text without its byte-order mark, or a diagnostic at the first bad byte.

Every command that reads a program (``run``, ``check``, ``fmt``, includes)
goes through :func:`read_source`, so that a binary or Latin-1 file is
reported the same way everywhere: ``file:line:col`` of the first byte that
is not UTF-8, never a ``UnicodeDecodeError``.
"""

from __future__ import annotations

import re
from pathlib import Path

from ...core.errors import Diagnostic, Severity
from ...core.ir import Span
from ...core.report import register_source

__all__ = ["read_source", "decode_source", "BOM"]

BOM = "\ufeff"

_CODE_LINE = re.compile(r"^[ \t\f]*[^\s#]", re.M)


def decode_source(data: bytes, path: str) -> tuple[str | None, Diagnostic | None]:
    """``data`` as text (a leading BOM dropped), or None and an error at the first byte that is not UTF-8."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line, column = _end_of(data[: exc.start].decode("utf-8"))
        byte = data[exc.start]
        register_source(path, data.decode("utf-8", "replace"))  # so that the line can be shown
        binary = " (the file holds NUL bytes: is it a binary file?)" if b"\0" in data[:8192] else ""
        return None, Diagnostic(
            Severity.ERROR,
            f"byte 0x{byte:02x} here is not UTF-8 text{binary}",
            Span(path, line, column),
            "save the file as UTF-8 (most editors offer the choice when saving)",
            "encoding",
        )
    if "\0" in text:
        line, column = _end_of(text[: text.index("\0")])
        return None, Diagnostic(
            Severity.ERROR, "a NUL byte here: is this a binary file?", Span(path, line, column), None, "encoding"
        )
    return strip_bom(text), None


def _end_of(text: str) -> tuple[int, int]:
    """Line and column (1-based) just after ``text``."""
    return text.count("\n") + 1, len(text) - (text.rfind("\n") + 1) + 1


def strip_bom(text: str) -> str:
    """``text`` without the byte-order mark an editor may have put first."""
    return text[1:] if text.startswith(BOM) else text


def read_source(
    path: str, text: str | None = None, included_from: Span | None = None
) -> tuple[str | None, list[Diagnostic]]:
    """The text of ``path`` (``text`` instead when given), BOM stripped, and what is wrong with it.

    Returns ``(None, [error])`` when the file cannot be read or is not
    UTF-8 (the error points at the first bad byte), else ``(text,
    findings)``: a warning when the file holds no code at all, which would
    run silently for ever.
    """
    if text is None:
        try:
            data = Path(path).read_bytes()
        except OSError as exc:
            return None, [
                Diagnostic(Severity.ERROR, f"cannot read `{path}`: {exc.strerror or exc}", included_from)
            ]
        text, error = decode_source(data, path)
        if error is not None:
            return None, [error]
    else:
        text = strip_bom(text)
    if _CODE_LINE.search(text) is None:
        return text, [
            Diagnostic(
                Severity.WARNING,
                "this file is empty: it holds no plans and nothing to do",
                Span(path, 1, 1),
                "a program needs input to act on: `achieve g()`, `believe b(...)` or a `sensor`",
                "empty",
            )
        ]
    return text, []
