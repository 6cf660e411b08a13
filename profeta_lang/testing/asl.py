"""Testing Jason agents: :func:`run_asl` runs an ``.asl`` agent or a ``.mas2j`` project on virtual time; an :class:`AslRun`.

``profeta.run("agent.asl")`` (the fixture) calls it. The run is the one
``profeta run`` makes (:func:`profeta_lang.asl.load_system`), on a virtual
clock by default, to quiescence (nothing left to do or wait for), to
``.stopMAS``, to ``max_cycles`` or to the time ``until``; the test then asks
what was printed, what an agent believes (a query in AgentSpeak), which
goals were achieved or failed and which plans ran::

    run = run_asl("counter.asl")
    assert run.printed() == ["counting", "tick 1", "tick 2", "tick 3", "done"]
    assert "count(3)" in run.beliefs()
    assert run.query("count(X) & X > 2") == [{"X": 3}]
    assert "tick" in run.achieved()
"""

from __future__ import annotations

import time as _time
from pathlib import Path
from typing import Any, Iterator

from ..core.errors import ProfetaSyntaxError, Severity
from ..core.report import render
from . import coverage as _coverage
from .asl_watch import AslPlanChoice, AslWatch, GoalOutcome, Printed
from .golden import normalise_paths
from .run import DEFAULT_WALL_TIMEOUT, LoadError

__all__ = ["run_asl", "AslRun", "AslBeliefs", "python_value"]

#: System cycles run between two looks at the wall clock.
_CHUNK = 1000


def python_value(t: Any) -> Any:
    """A term as a test compares it: numbers and strings as they are, an atom as its name, a list as a list, else Jason's text."""
    from ..engine.asl.terms import Struct, to_text

    if type(t) in (int, float, str, bool):
        return t
    if type(t) is Struct and not t.args and not t.annots and not t.neg:
        return t.functor
    if type(t) is tuple:
        return [python_value(x) for x in t]
    return to_text(t)


def _condition(text: str) -> Any:
    from ..asl import parse_term

    try:
        return parse_term(text, "<query>")
    except ProfetaSyntaxError as exc:
        raise ValueError(f"bad query {text!r}: {exc.message}" + (f" ({exc.hint})" if exc.hint else "")) from None


class AslBeliefs:
    """An agent's belief base at the end of a run: ``"b(1)" in beliefs``, ``beliefs.query("b(X)")``, ``list(beliefs)``.

    Queries are AgentSpeak (``b(X) & X > 1``, ``not b(2)``) and consult the
    rules too, as a plan's context does; ``list(beliefs)`` is each belief as
    Jason writes it, annotations included.
    """

    def __init__(self, agent: Any):
        self.agent = agent

    def query(self, text: str) -> list[dict[str, Any]]:
        """The bindings of each solution of ``text`` (its named variables), in Jason's order; ``{}`` for a ground one."""
        from ..engine.asl.solver import solve
        from ..engine.asl.terms import FUNCTION_CONTEXT, resolve, variables

        cond = _condition(text)
        names = [v for v in variables(cond) if not v.anonymous]
        token = FUNCTION_CONTEXT.set(self.agent)
        try:
            return [{v.name: python_value(resolve(v, env)) for v in names} for env in solve(self.agent, cond, {})]
        finally:
            FUNCTION_CONTEXT.reset(token)

    def value(self, text: str, var: str | None = None) -> Any:
        """The value of ``var`` (default: the only variable) in the first solution of ``text``; None if none."""
        found = self.query(text)
        if not found:
            return None
        if var is None:
            if len(found[0]) != 1:
                raise ValueError(f"say which variable of {text} to read: value(query, 'X')")
            var = next(iter(found[0]))
        return found[0][var]

    def __contains__(self, text: str) -> bool:
        return bool(self.query(text))

    def __iter__(self) -> Iterator[str]:
        from ..engine.asl.terms import to_text

        return iter([to_text(b) for b in self.agent.bb])

    def __len__(self) -> int:
        return len(self.agent.bb)

    def __repr__(self) -> str:
        return f"<beliefs of {self.agent.name}: {', '.join(self) or 'none'}>"


class AslRun:
    """One finished run of Jason agents and what a test asks about it.

    Attributes:
        outcome: why it ended: ``"quiet"`` (nothing left to do or wait for), ``"stopped"`` (``.stopMAS``),
            ``"cycles"`` (``max_cycles``), ``"time"`` (``until``) or ``"wall_timeout"``.
        system: the :class:`~profeta_lang.engine.asl.mas.AslSystem`, as the run left it.
        diagnostics: the warnings of loading the files.
        watch: the :class:`~profeta_lang.testing.asl_watch.AslWatch` behind the queries.
    """

    def __init__(self, system: Any, watch: AslWatch, outcome: str, lines: list[str], diagnostics: list):
        self.system = system
        self.watch = watch
        self.outcome = outcome
        self._lines = lines
        self.diagnostics = diagnostics

    # ------------------------------------------------------------ outcome

    @property
    def stopped(self) -> bool:
        """True when an agent called ``.stopMAS``."""
        return bool(self.system.stopped)

    @property
    def time(self) -> float:
        """The clock at the end."""
        return self.system.clock.now()

    @property
    def output(self) -> str:
        """The console: each ``[agent] text`` line printed or logged, file positions reduced to file names."""
        return normalise_paths("".join(line + "\n" for line in self._lines))

    @property
    def agents(self) -> list[str]:
        """The agents' names, in the order they run."""
        return self.system.agent_names()

    def agent(self, name: str | None = None) -> Any:
        """The agent ``name`` (:class:`~profeta_lang.engine.asl.agent.AslAgent`); with no name, the only one."""
        agents = self.system.agents
        if name is None:
            if len(agents) != 1:
                raise ValueError(f"say which agent: {', '.join(agents)}")
            return next(iter(agents.values()))
        if name not in agents:
            raise ValueError(f"no agent named {name}: {', '.join(agents) or 'none'}")
        return agents[name]

    # ------------------------------------------------------------ what happened

    def lines(self, agent: str | None = None) -> list[Printed]:
        """What ``.print`` wrote (of ``agent``), in order, each with its agent and time."""
        return [p for p in self.watch.printed_lines if agent is None or p.agent == agent]

    def printed(self, agent: str | None = None) -> list[str]:
        """The texts ``.print`` wrote (of ``agent``), without the ``[agent]`` prefix."""
        return [p.text for p in self.lines(agent)]

    @property
    def goals(self) -> list[GoalOutcome]:
        """Every goal achieved or failed, in order."""
        return list(self.watch.goals)

    def achieved(self, agent: str | None = None) -> list[str]:
        """The goals achieved (of ``agent``), without annotations: ``["tick", "check(1)"]``.

        As Jason's goal states have it (R33), a goal whose failure plan ended is
        achieved too: it is then in :meth:`failed_goals` and here.
        """
        return [g.goal for g in self.watch.goals if g.state == "achieved" and (agent is None or g.agent == agent)]

    def failed_goals(self, agent: str | None = None) -> list[str]:
        """The goals whose plan failed or that found none (of ``agent``), in order."""
        return [g.goal for g in self.watch.goals if g.state == "failed" and (agent is None or g.agent == agent)]

    def plans(self, selector: str | None = None, agent: str | None = None) -> list[AslPlanChoice]:
        """The plans chosen, in order; ``selector`` keeps one plan's: ``file:line``, its label (``p__3``) or head."""
        out = []
        for p in self.watch.plans:
            if agent is not None and p.agent != agent:
                continue
            if selector is None or selector in (p.label, "@" + p.label, p.head, p.head.split(" : ")[0]):
                out.append(p)
            elif p.at is not None and (p.at == selector or p.at.endswith("/" + selector)):
                out.append(p)
        return out

    def chose(self, selector: str, agent: str | None = None) -> bool:
        """Whether the plan ``selector`` names was ever chosen."""
        return bool(self.plans(selector, agent))

    # ------------------------------------------------------------ beliefs

    def beliefs(self, agent: str | None = None) -> AslBeliefs:
        """The belief base of ``agent`` (the only one, with no name) at the end."""
        return AslBeliefs(self.agent(agent))

    def query(self, text: str, agent: str | None = None) -> list[dict[str, Any]]:
        """:meth:`AslBeliefs.query` on ``agent``'s beliefs and rules."""
        return self.beliefs(agent).query(text)

    def holds(self, text: str, agent: str | None = None) -> bool:
        """Whether ``text`` has a solution in ``agent``'s beliefs and rules."""
        return text in self.beliefs(agent)

    def __repr__(self) -> str:
        return f"<AslRun {self.outcome} at t={self.time:g}, agents {', '.join(self.agents)}>"


def run_asl(
    source: Any,
    *,
    until: float | None = None,
    max_cycles: int | None = None,
    wall_timeout: float | None = None,
    virtual: bool = True,
    seed: int | None = None,
    capture: bool = True,
) -> AslRun:
    """Load and run ``source`` (an ``.asl`` path, a ``.mas2j`` path, or a list of ``.asl`` paths) for a test.

    Args:
        until: run to this time: the clock ends there even when the agents went quiet sooner.
        max_cycles: stop after this many system cycles (one reasoning cycle of each agent).
        wall_timeout: real seconds after which the run stops (default :data:`DEFAULT_WALL_TIMEOUT`
            when neither ``until`` nor ``max_cycles`` is given).
        virtual: a virtual clock (``.wait`` and ``.at`` take no real time); False: the real one.
        seed: the agents' random numbers (``.random``, ``math.random``).
        capture: keep the console in :attr:`AslRun.output` only; False prints it too.

    Raises:
        LoadError: a file is missing or has errors (the message has every diagnostic, rendered).
    """
    from ..asl import load_system

    paths = [str(source)] if isinstance(source, (str, Path)) else [str(p) for p in source]
    for path in paths:
        if not Path(path).is_file():
            raise LoadError(f"no such file: {path}")
    lines: list[str] = []

    def out(line: str) -> None:
        lines.append(line)
        if not capture:
            print(line, flush=True)

    system, diagnostics = load_system([(None, p) for p in paths], virtual=virtual, seed=seed, out=out)
    if system is None:
        errors = [d for d in diagnostics if d.severity is Severity.ERROR]
        raise LoadError("\n".join(render(d) for d in errors) + f"\n{paths[0]} not run: {len(errors)} error(s)")
    watch = AslWatch(system, _coverage.active())
    if wall_timeout is None and until is None and max_cycles is None:
        wall_timeout = DEFAULT_WALL_TIMEOUT
    outcome = _drive(system, until=until, max_cycles=max_cycles, wall_timeout=wall_timeout)
    clock = system.clock
    if until is not None and clock.virtual and outcome in ("quiet", "time") and clock.now() < until:
        clock.advance_to(until)
        outcome = "time"
    return AslRun(system, watch, outcome, lines, [d for d in diagnostics if d.severity is not Severity.ERROR])


def _drive(system: Any, *, until: float | None, max_cycles: int | None, wall_timeout: float | None) -> str:
    """Run in chunks of :data:`_CHUNK` cycles, so that a wall-clock limit is seen; why the run ended."""
    wall_end = None if wall_timeout is None else _time.monotonic() + wall_timeout
    left = max_cycles
    while True:
        chunk = _CHUNK if left is None else min(_CHUNK, left)
        why = system.run(max_cycles=chunk, until=until)
        if why != "cycles":
            return why
        if left is not None:
            left -= chunk
            if left <= 0:
                return "cycles"
        if wall_end is not None and _time.monotonic() >= wall_end:
            return "wall_timeout"
