"""Pass 2, *emit*: walk the lines in program order, expanding plan groups and `if` blocks where they appear, compiling plans and rules."""

from __future__ import annotations

import difflib
from pathlib import Path
from typing import Any

from ...core.errors import Diagnostic, LoadTimeLimit, Severity
from ...core.faults import describe
from ...core.ir import DeclKind, Span
from ..syntax import tree as S
from .conditions import Undecided, decide
from .model import MAX_EXPANSION_DEPTH, PlanError, Unit, py_value


class Expander:
    """Part of :class:`~.compiler.Compiler`: the order of plans, stages, group instances and `if` branches."""

    def emit(self, unit: Unit) -> None:
        if unit.tree is None:
            return
        root = {key for key, u in self.units.items() if u is unit}
        root.add(str(Path(unit.path).resolve()))
        self._emit_lines(unit.tree.statements, unit, {}, None, 0, toplevel=True, emitted=root)

    def _emit_lines(
        self, lines: tuple, unit: Unit, env: dict, stage: str | None, depth: int, *, toplevel: bool, emitted: set
    ) -> str | None:
        for st in lines:
            try:
                if isinstance(st, S.Plan):
                    plan = self.compile_plan(st, unit, env, stage)
                    if plan is not None:
                        self.plans.append(plan)
                elif isinstance(st, S.RuleLine):
                    if not toplevel:
                        self.fail("a `rule` line cannot be inside a `def` or `if` block", st.span,
                                  "rules belong to the whole program: write it at the top level")
                    rule = self.compile_rule(st, unit)
                    if rule is not None:
                        self.rules.append(rule)
                elif isinstance(st, S.Stage):
                    if not toplevel:
                        self.fail("`stage(...)` cannot be inside a `def` or `if` block", st.span)
                    if st.name.raw != "None" and not st.name.raw.startswith(("'", '"')):
                        self.fail(f"`stage({st.name.raw})`: a stage's name is a string, or None for global plans",
                                  st.name.span, f'write `stage("{st.name.raw}")`')
                    stage = st.name.value
                    if stage is not None:
                        self.stages.setdefault(stage, st.span)
                elif isinstance(st, S.Instance):
                    self._instantiate(st.call, unit, env, stage, depth)
                elif isinstance(st, S.If):
                    stage = self._emit_if(st, unit, env, stage, depth, toplevel, emitted)
                elif isinstance(st, S.Include):
                    target = self._resolve_include(st.target.value, unit.path)
                    if target is not None:
                        key = str(target.resolve())
                        sub = self.units.get(key)
                        if sub is not None and key not in emitted:
                            emitted.add(key)
                            self._emit_lines(
                                sub.tree.statements if sub.tree else (), sub, {}, None, 0, toplevel=True, emitted=emitted
                            )
                elif isinstance(st, (S.SensorLine, S.Believe, S.AchieveLine, S.ProfetaCall, S.Accept, S.Ros2)):
                    if not toplevel:
                        self.fail("set-up lines (sensor, believe, achieve, accept, ros2) cannot be inside a `def` or `if`",
                                  st.span)
                    self._setup(st, unit)
                elif isinstance(st, S.Pass):
                    pass
                elif isinstance(st, (S.Decl, S.ImportModule, S.ImportFrom, S.Const, S.Option, S.Def)):
                    if not toplevel:
                        self.fail(f"a `{_keyword(st)}` line cannot be inside a `def` or `if` block", st.span)
            except PlanError:
                continue
        return stage

    def _emit_if(self, st: S.If, unit: Unit, env: dict, stage: str | None, depth: int, toplevel: bool, emitted: set):
        taken = False  # a branch whose plans are in the program
        for cond, span, body in st.branches:
            value = True if cond is None else self._condition(cond, span, unit, env)
            if value is False:
                continue
            if not taken:
                taken = True
                self._emit_lines(body, unit, env, stage, depth, toplevel=False, emitted=emitted)
                if value is None and span not in self.noted:
                    self.noted.add(span)
                    self.diagnostics.append(Diagnostic(
                        Severity.NOTE,
                        "this condition is not evaluated: it needs the program's Python code, which checking does "
                        "not run; every branch is checked, and this one's plans stand for the program",
                        span,
                        "`profeta check --import` imports the modules and evaluates it",
                        "if-undecided",
                    ))
            else:
                # Another branch that may be the one taken: its mistakes are reported, its plans left out.
                keep = len(self.plans)
                self._emit_lines(body, unit, env, stage, depth, toplevel=False, emitted=emitted)
                del self.plans[keep:]
            if value is True:
                break
        return stage

    def _condition(self, cond: str, span: Span | None, unit: Unit, env: dict) -> bool | None:
        """Whether ``cond`` holds; None when that cannot be known without running the program's code."""
        try:
            code = compile(cond, unit.path, "eval")
        except SyntaxError as exc:
            col = span.column + max(0, (exc.offset or 1) - 1) if span else 1
            self.fail(f"Python syntax error in condition: {exc.msg}", Span(unit.path, span.line, col) if span else None)
        params = {k: py_value(v) for k, v in env.items()}
        if not self.run_imports:
            try:
                classes = {n: v for n, v in unit.namespace.items() if type(v) is type}
                return bool(decide(cond, {**classes, **unit.consts, **params}))
            except Undecided:
                return None
        scope = dict(unit.namespace)
        scope.update(unit.consts)
        scope.update(params)
        try:
            return bool(eval(code, scope))
        except (KeyboardInterrupt, LoadTimeLimit):
            raise
        except BaseException as exc:  # noqa: BLE001 - the user's code: sys.exit() and str() that raises too
            self.fail(f"this condition raised {describe(exc)}", span)

    def _instantiate(self, call: S.Call, unit: Unit, env: dict, stage: str | None, depth: int) -> None:
        group = self.groups.get(call.name)
        if group is None:
            ent = self.entities.get(call.name)
            if ent is not None and ent.kind == DeclKind.GOAL:
                self.fail(
                    f"`{call.name}(...)` on its own line does nothing",
                    call.span,
                    f"a goal plan is `{call.name}(...) >> [ ... ]`; to pursue the goal at start write "
                    f"`achieve {call.name}(...)`",
                )
            if ent is not None:
                self.fail(
                    f"`{call.name}(...)` on its own line does nothing",
                    call.span,
                    "a plan is `trigger >> [ ... ]`; a line holding only a call must instantiate a plan group (`def`)",
                )
            close = difflib.get_close_matches(call.name, list(self.groups), n=1)
            self.fail(
                f"unknown plan group `{call.name}`",
                call.name_span,
                f"did you mean `{close[0]}`?" if close else "define it first: `def name(params):` with its plans indented",
                "undeclared",
            )
        definition, def_unit = group
        if depth > MAX_EXPANSION_DEPTH:
            self.fail(f"plan group `{call.name}` instantiates itself without end", call.span)
        if len(call.args) != len(definition.params):
            n = len(definition.params)
            self.fail(
                f"plan group `{call.name}` takes {n} argument{'s' if n != 1 else ''}, but {len(call.args)} "
                f"{'is' if len(call.args) == 1 else 'are'} given",
                call.name_span,
                f"its parameters: ({', '.join(definition.params)}), defined at {definition.span}",
                "arity",
            )
        values = {p: self.value_of(a, env, unit, group_arg=True) for p, a in zip(definition.params, call.args)}
        self.sites.append(f"`{call.name}(...)` at {call.span}")
        try:
            self._emit_lines(definition.body, def_unit, values, stage, depth + 1, toplevel=False, emitted=set())
        finally:
            self.sites.pop()



def _keyword(st: Any) -> str:
    return {
        S.Decl: "declaration",
        S.ImportModule: "import",
        S.ImportFrom: "from ... import",
        S.Const: "const",
        S.Option: "option",
        S.Def: "def",
    }.get(type(st), "set-up")
