"""The mistakes the ``.asl`` builder finds in a text that parsed, and the constructs it does not support yet."""

from __future__ import annotations

from ..core.ir import Span

__all__ = ["BuildError", "Unsupported"]


class BuildError(Exception):
    """A mistake found while building (the text parsed): a message and where."""

    def __init__(self, message: str, span: Span | None, hint: str | None = None):
        super().__init__(message)
        self.message = message
        self.span = span
        self.hint = hint


class Unsupported(BuildError):
    """A construct of Jason's outside what the project runs: ``not supported yet: ...``."""

    def __init__(self, what: str, span: Span | None, hint: str | None = None):
        super().__init__(f"not supported yet: {what}", span, hint)
