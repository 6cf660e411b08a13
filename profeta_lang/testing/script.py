"""Scripted input for a test run: what arrives from outside at which virtual time.

Two kinds of script, neither of which edits the program:

* **input** (:func:`at`, :func:`parse_script`): beliefs asserted or
  retracted, reactors, goals, messages from peers (``from r2 tell b(1)``),
  and any Python call, each at a time on the
  engine's clock (``"at 2.0: +obstacle()"``). An input enters the engine as
  external input does (R15): queued, applied at the start of the next cycle.
* **readings** (:class:`ScriptedSensor`): a sensor of the program replaced
  by a list of readings over time (``[(0, "battery(80)"), (30, "battery(20)")]``).

Lines use the language's own term syntax (``"text"``, ``1``, ``2.5``,
``(1, 2)``). A mistake in a script is a :class:`ScriptError` whose text is
the usual ``file:line:col`` diagnostic with a caret.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass
from typing import Any, Callable, Iterable

from ..core import ir
from ..core.entities import Sensor
from ..core.errors import Diagnostic, ProfetaError
from ..core.ir import TriggerKind
from ..core.messages import Message
from ..core.report import register_source, render
from ..core.terms import is_ground

__all__ = ["ScriptError", "Input", "at", "parse_script", "parse_pattern", "ScriptedSensor", "scripted"]

_names = itertools.count(1)


class ScriptError(ProfetaError):
    """A mistake in a test's script or pattern; ``str()`` is the rendered diagnostic (with a caret)."""

    def __str__(self) -> str:
        return render(self.diagnostic())


def _fail(message: str, source: str, column: int = 1, width: int = 1, hint: str | None = None) -> ScriptError:
    span = ir.Span(source, 1, column, 1, column + max(1, width))
    return ScriptError(message, span, hint, "script")


def parse_pattern(text: str, *, ground: bool = False, what: str = "pattern") -> tuple[str, tuple]:
    """``name(args)`` in the language's syntax as ``(name, IR args)``; ``"X"`` and ``_`` are variables.

    ``ground``: refuse variables (input must be ground, R14).
    """
    # Imported here, not at the top: pytest imports the plugin (and so this module) in every
    # session of a user who has the package installed, and the .pfa parser is the heavy part.
    from ..pfa.syntax.line import parse_atom

    source = f"<{what}: {text.strip()}>"
    register_source(source, text + "\n")
    parsed, diags = parse_atom(text, source)
    if diags:
        d: Diagnostic = diags[0]
        raise ScriptError(d.message, d.span, d.hint, d.code)
    name, args, name_span, _ = parsed
    if ground and not is_ground(args):
        raise ScriptError(f"{what} `{text.strip()}` has a variable: input takes constants only", name_span)
    return name, args


@dataclass(frozen=True)
class Input:
    """One scripted input: at ``time``, ``op`` (``add``, ``del``, ``achieve`` or ``call``) of ``name(args)``.

    ``call`` runs ``fn(engine)`` between two cycles (anything Python can do:
    send a message to a simulator, move an obstacle, stop the engine).
    """

    time: float
    op: str
    name: str = ""
    args: tuple = ()
    fn: Callable[[Any], Any] | None = None
    text: str = ""
    sender: str = ""
    performative: str = ""

    def apply(self, engine: Any) -> None:
        """Hand this input to ``engine`` (queued external input; a call runs at once)."""
        atom = ir.Atom(self.name, self.args)
        if self.op == "message":  # as a peer's message arrives (R23): accepted or dropped by the program
            engine.receive(Message(f"{self.sender}:script{next(_names)}", self.sender, engine.name,
                                   self.performative, self.name, self.args))
        elif self.op == "add":
            engine.assert_belief(atom)
        elif self.op == "del":
            engine.retract_belief(atom)
        elif self.op == "achieve":
            engine.achieve(atom)
        else:
            self.fn(engine)

    def __str__(self) -> str:
        return f"at {self.time:g}: {self.text}"


_SIGNS = {"+": "add", "-": "del", "!": "achieve"}
_MESSAGE = re.compile(r"from\s+([A-Za-z_][\w\-]*)\s+(tell|untell|achieve|signal|ask)\s+(.*)\Z", re.S)


def _item(time: float, item: Any) -> Input:
    if callable(item):
        return Input(float(time), "call", fn=item, text=getattr(item, "__name__", repr(item)) + "(engine)")
    if not isinstance(item, str):
        raise TypeError(f"a scripted input is a line like '+b(1)', '!g()' or a function of the engine, not {item!r}")
    text = item.strip()
    message = _MESSAGE.match(text)
    if message is not None:  # from PEER PERFORMATIVE name(args): a message from a peer (R23)
        sender, performative, body = message.groups()
        name, args = parse_pattern(body, ground=performative != "ask", what="message")
        return Input(float(time), "message", name, args, text=text, sender=sender, performative=performative)
    op = _SIGNS.get(text[:1], "achieve")
    body = text[1:] if text[:1] in _SIGNS else text
    name, args = parse_pattern(body, ground=True, what="input")
    return Input(float(time), op, name, args, text=text)


def at(time: float, *items: Any) -> list[Input]:
    """Inputs at virtual time ``time``: ``at(2.0, "+obstacle()", "!dock()", lambda engine: ...)``.

    ``+b(...)`` asserts (a reactor too), ``-b(...)`` retracts, ``!g(...)``
    or ``g(...)`` achieves a goal, ``from r2 tell b(...)`` is a message from
    the peer ``r2`` (any performative; the program must accept it, R23), a
    function is called with the engine.
    """
    return [_item(time, item) for item in items]


_LINE = re.compile(r"\s*at\s+([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*(?:s\s*)?:\s*(.*)\Z")


def parse_script(script: Any) -> list[Input]:
    """Every input of ``script``, in time order (inputs at one time keep their order).

    ``script`` is text (lines ``at T: ITEM; ITEM ...``, ``#`` comments), or
    an iterable of such lines, of :class:`Input` (what :func:`at` returns),
    or of ``(time, item)`` pairs.
    """
    if script is None:
        return []
    if isinstance(script, str):
        script = script.splitlines()
    out: list[Input] = []
    for entry in script:
        if isinstance(entry, Input):
            out.append(entry)
        elif isinstance(entry, (list, tuple)) and entry and isinstance(entry[0], Input):
            out.extend(entry)
        elif isinstance(entry, tuple) and len(entry) == 2:
            out.append(_item(entry[0], entry[1]))
        elif isinstance(entry, str):
            out.extend(_line(entry))
        else:
            raise TypeError(f"a script entry is a line 'at T: ...', at(...) or a (time, input) pair, not {entry!r}")
    return sorted(out, key=lambda i: i.time)


def _line(line: str) -> list[Input]:
    text = line.rstrip()
    if not text.strip() or text.lstrip().startswith("#"):
        return []
    m = _LINE.match(text)
    source = "<script>"
    register_source(source, text + "\n")
    if m is None:
        lead = len(text) - len(text.lstrip())
        raise _fail("expected `at TIME: INPUT`, like `at 2.0: +obstacle()`", source, lead + 1, len(text.strip()))
    time = float(m.group(1))
    return [_item(time, part) for part in m.group(2).split(";") if part.strip()]


# ---------------------------------------------------------------- scripted sensors


class _Change:
    """A sensor reading: assert (``TriggerKind.ADD``) or retract a belief; its kind is the program's."""

    __slots__ = ("belief", "kind")

    def __init__(self, kind: TriggerKind, name: str, args: tuple):
        self.belief = ir.Atom(name, args)
        self.kind = kind


def _reading(item: Any) -> list:
    """One reading as the sensor protocol wants it (see ``Sensor.sense``)."""
    if isinstance(item, (list, tuple)):
        return [c for part in item for c in _reading(part)]
    if not isinstance(item, str):
        return [item]  # a belief, +b or -b made in Python
    text = item.strip()
    sign = text[:1] if text[:1] in "+-" else "+"
    body = text[1:] if text[:1] in "+-" else text
    name, args = parse_pattern(body, ground=True, what="reading")
    return [_Change(TriggerKind.ADD if sign == "+" else TriggerKind.DEL, name, args)]


class ScriptedSensor(Sensor):
    """A sensor that returns scripted readings at their times, each once.

    ``readings``: ``(time, reading)`` pairs (or a dict time -> reading); a
    reading is ``"b(1)"`` or ``"+b(1)"`` (asserted), ``"-b(1)"``
    (retracted), a list of those, or what a Python sensor would return.
    At each poll it returns every reading whose time has come (None when
    none has). :attr:`polls` counts the polls.
    """

    def __init__(self, readings: Iterable[tuple[float, Any]] | dict):
        items = readings.items() if isinstance(readings, dict) else readings
        self._due = sorted(((float(t), _reading(r)) for t, r in items), key=lambda tr: tr[0])
        self.polls = 0

    def sense(self) -> Any:
        self.polls += 1
        now = self.engine.clock.now()
        out: list = []
        while self._due and self._due[0][0] <= now + 1e-9:
            out.extend(self._due.pop(0)[1])
        return out or None


def scripted(readings: Iterable[tuple[float, Any]] | dict, name: str | None = None) -> Callable[[], ScriptedSensor]:
    """A factory of :class:`ScriptedSensor` named ``name`` (so traces name it as the sensor it replaces)."""
    cls = type(name or f"Scripted{next(_names)}", (ScriptedSensor,), {"__module__": __name__})
    items = list(readings.items()) if isinstance(readings, dict) else list(readings)
    for _, r in items:
        _reading(r)  # refuse a bad reading now, in the test, not at its time
    return lambda *args: cls(items)
