"""Built-in actions and the ``start`` reactor (SEMANTICS.md, "Built-ins").

Every program can use these without declaring them, in both front ends.
"""

from __future__ import annotations

import sys
from typing import Any

from .entities import Action, Reactor
from .errors import PlanFailure
from .ir import SetStage, Span
from .terms import to_term

__all__ = ["start", "show", "show_line", "halt", "fail", "nop", "wait_seconds", "set_stage", "BUILTIN_ACTIONS"]


class start(Reactor):
    """Asserted by ``set_stage`` (R08): triggers a stage's start-up plan."""

    __slots__ = ()


class show(Action):
    """``show(a, b, ...)``: print ``str()`` of each argument joined by spaces, no newline."""

    def execute(self) -> None:
        sys.stdout.write(" ".join(str(a) for a in self.args))
        sys.stdout.flush()


class show_line(Action):
    """``show_line(a, b, ...)``: like ``print(a, b, ...)``, flushed."""

    def execute(self) -> None:
        sys.stdout.write(" ".join(str(a) for a in self.args) + "\n")
        sys.stdout.flush()


class halt(Action):
    """``halt()`` or ``halt(N)``: stop the engine at once; ``run()`` returns (R16).

    ``N`` (default 0) becomes the engine's ``exit_status``, the exit code of ``profeta run``.
    """

    def execute(self) -> None:
        self.engine.halt(int(self[0]) if self.args else 0)


class fail(Action):
    """``fail()`` or ``fail("why")``: make the running goal fail (R12)."""

    def execute(self) -> None:
        raise PlanFailure(" ".join(str(a) for a in self.args) if self.args else "fail() called")


class nop(Action):
    """``nop()``: do nothing."""

    def execute(self) -> None:
        return None


class wait_seconds(Action):
    """``wait_seconds(S)``: let S seconds pass on the engine's clock (virtual time in simulations)."""

    def execute(self) -> None:
        seconds = float(self[0])
        if seconds < 0:
            raise ValueError(f"wait_seconds needs a non-negative number of seconds, got {self[0]!r}")
        self.engine.clock.sleep(seconds)


def set_stage(name: Any, *, span: Span | None = None) -> SetStage:
    """``set_stage("s")`` in a plan body: enter stage ``s`` (R08)."""
    return SetStage(to_term(name), span)


#: name -> class of every built-in action (the .pfa compiler resolves names here).
BUILTIN_ACTIONS: dict[str, type[Action]] = {
    cls.__name__: cls for cls in (show, show_line, halt, fail, nop, wait_seconds)
}
