"""Where a declaration was written, and the error a bad one raises."""

from __future__ import annotations

import os
import sys

from ..core.errors import SemanticError
from ..core.ir import Span

__all__ = ["Ros2DeclarationError", "caller_span"]

_HERE = os.path.dirname(os.path.abspath(__file__)) + os.sep


class Ros2DeclarationError(SemanticError):
    """A ROS 2 declaration that names a missing type, field, QoS or a clashing name.

    Raised where the declaration is made (importing the bindings module), so
    ``profeta check`` and ``profeta run`` report it with the declaration's
    ``file:line`` before anything runs.
    """


def caller_span() -> Span | None:
    """The first frame outside this package: the user's declaration line."""
    frame = sys._getframe(1)
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(_HERE):
        frame = frame.f_back
    if frame is None:
        return None
    return Span(frame.f_code.co_filename, frame.f_lineno, 1)
