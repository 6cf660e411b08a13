"""The REPL commands that show the engine's state (``kb``, ``plans``, ``stage``, ``intentions``, ...), and their tables.

:class:`ShowCommands` is mixed into :class:`~profeta_lang.repl.session.Session`;
what it shows goes through the session's ``write``.
"""

from __future__ import annotations

import time

from ..core import ir
from ..core.terms import Var, format_term
from ..views.trace import plan_text, step_text, where
from .line import WORD, LineError

__all__ = ["ShowCommands"]

#: ``kb`` of a rule lists at most this many solutions (a recursive rule may have endless ones).
_MAX_SOLUTIONS = 1000


class ShowCommands:
    """``kb``, ``plans``, ``stage``, ``stages``, ``intentions``, ``events`` (drawn by the session's ``table``)."""

    # ------------------------------------------------------------ inspection

    def cmd_kb(self, arg: str, col: int) -> None:
        pattern = None
        if arg:
            name, args, name_span, _ = self._parse(arg, col)
            pattern = ir.Atom(name, args)
            kb = self.engine.kb
            if kb.rules_of(name, len(args)):
                self._rule_solutions(pattern)
                return
            arities = {len(r.head.args) for r in kb.rules() if r.head.name == name}
            self._check_arity(name, len(args), arities, "rule", name_span)
        for _ in range(20):  # a background run may change the KB while we read it
            try:
                facts = list(self.engine.kb) if pattern is None else self.engine.kb.query(pattern)
                break
            except RuntimeError:
                time.sleep(0.001)
        else:
            raise LineError("the KB kept changing while being read: pause first")
        if not facts:
            self.write("no beliefs" + (" match" if arg else ""))
            return
        self.table(["belief", "kind"], [[str(f), f.kind.value] for f in facts])

    def _rule_solutions(self, pattern: ir.Atom) -> None:
        """``kb reachable("dock", "X")`` of a rule's name: each solution, as a context would find them (R27)."""
        from ..engine.rules import RuleDepthError, solve

        query = (ir.RuleQuery(pattern),)
        rows: list[list[str]] = []
        try:
            for env in solve(self.engine.kb, query, {}):
                args = ", ".join(_shown(a, env) for a in pattern.args)
                rows.append([f"{pattern.name}({args})"])
                if len(rows) == _MAX_SOLUTIONS:
                    break
        except RuleDepthError as e:  # the rule's place, not the line's: it is where the fix goes
            raise LineError(f"{e.message} (the rule at {e.span})" if e.span else e.message, hint=e.hint) from None
        if not rows:
            self.write("no solutions")
            return
        self.table(["solution"], rows)
        if len(rows) == _MAX_SOLUTIONS:
            self.write(f"(the first {_MAX_SOLUTIONS} solutions: there may be more)")

    def cmd_plans(self, arg: str, col: int) -> None:
        name = arg
        if arg:
            m = WORD.match(arg)
            if m is None or m.end() != len(arg.rstrip()):
                raise LineError("expected a name: plans NAME", col, col + len(arg))
        sites = getattr(self.compiled, "plan_sites", None) or {}
        rows = []
        for i, plan in enumerate(self.engine.plans, 1):
            if name and plan.trigger.atom.name != name:
                continue
            at = where(plan.span) or "?"
            site = sites.get(id(plan))
            if site:  # made by a plan group: say which instance
                call, _, pos = site.partition(" at ")
                parts = pos.rsplit(":", 2)
                at += f" ({call.strip('`')} at line {parts[1]})" if len(parts) == 3 else f" ({site})"
            rows.append([str(i), at, plan.stage or "", str(plan)])
        if not rows:
            self.write(f"no plan for `{name}`" if name else "no plans")
            return
        self.table(["#", "where", "stage", "plan"], rows)

    def cmd_stage(self, arg: str, col: int) -> None:
        self._no_arg("stage", arg, col)
        stage = self.engine.stage
        self.write(f"stage {stage}" if stage is not None else "no stage yet")

    def cmd_stages(self, arg: str, col: int) -> None:
        self._no_arg("stages", arg, col)
        stages = self.engine.stages()
        if not stages:
            self.write("the program has no stages")
            return
        for s in stages:
            self.write(("* " if s == self.engine.stage else "  ") + s)

    def cmd_intentions(self, arg: str, col: int) -> None:
        self._no_arg("intentions", arg, col)
        stack = self.engine.intentions()
        waiting = self.engine.waiting()
        if not stack and not waiting:
            self.write("no intentions")
            return
        self._stack(stack)
        for w in waiting:  # R24: each waits with its own plans
            until = f", until t={w.until:g}" if w.until is not None else ""
            self.write(f"waiting for {w.waiting_for} (since t={w.since:g}{until}):")
            self._stack(w.intentions)

    def _stack(self, stack: list) -> None:
        for depth, it in enumerate(reversed(stack)):
            plan = it.plan.plan
            bind = ", ".join(f"{k}={format_term(v)}" for k, v in it.bindings.items() if not k.startswith("_"))
            self.write(f"{depth}: {plan_text(plan)}  [{where(plan.span) or '?'}]" + (f"  {bind}" if bind else ""))
            rest = it.remaining()
            self.write("     next: " + (", ".join(step_text(s, it.bindings) for s in rest) if rest else "(nothing)"))

    def cmd_events(self, arg: str, col: int) -> None:
        self._no_arg("events", arg, col)
        events = self.engine.events()
        if not events:
            self.write("no events")
            return
        for i, e in enumerate(events):
            self.write(f"{i}: {e}")


def _shown(arg, env: dict) -> str:
    """An argument of a rule's solution: its value, or ``_`` where the pattern had ``_``."""
    if type(arg) is Var:
        return "_" if arg.name == "_" or arg.name not in env else format_term(env[arg.name])
    return format_term(arg)
