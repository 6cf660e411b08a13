"""``+b(...)``, ``-b(...)`` and ``!g(...)`` at the prompt, checked against the names the program knows.

:class:`Attitudes` is mixed into :class:`~profeta_lang.repl.session.Session`
and into the inspector's command box (:mod:`profeta_lang.inspect.control`);
it works on its host's ``engine``, ``compiled`` program, ``declared`` names and
``write``, and reports a bad line as a :class:`~profeta_lang.launch.lines.LineError`.
"""

from __future__ import annotations

import difflib
from typing import Iterable

from ..core import ir
from ..core.ir import BeliefKind, DeclKind, TriggerKind
from ..core.terms import Var, format_term
from .lines import SOURCE, LineError

__all__ = ["Attitudes"]


class Attitudes:
    """The names a program knows (beliefs, goals, actions) and the ``+``, ``-``, ``!`` lines that use them."""

    # ------------------------------------------------------------ names

    def _entities(self) -> dict:
        return dict(self.compiled.entities) if self.compiled is not None else {}

    def _arities(self, kinds: Iterable[TriggerKind], with_body: bool) -> dict[str, set[int]]:
        out: dict[str, set[int]] = {}
        kinds = tuple(kinds)
        for plan in self.engine.plans:
            t = plan.trigger
            if t.kind in kinds:
                out.setdefault(t.atom.name, set()).add(t.atom.arity)
            if with_body:
                for c in _belief_queries(plan.context):
                    out.setdefault(c.atom.name, set()).add(c.atom.arity)
                for s in plan.body:
                    if isinstance(s, (ir.AddBelief, ir.DelBelief)):
                        out.setdefault(s.atom.name, set()).add(s.atom.arity)
        return out

    def belief_names(self) -> dict[str, set[int]]:
        """Belief name -> arities it is known with (empty: any)."""
        out = self._arities((TriggerKind.ADD, TriggerKind.DEL), with_body=True)
        for name, ent in self._entities().items():
            if ent.is_belief:
                out.setdefault(name, set())
                if ent.arity is not None:
                    out[name] = {ent.arity}
        for name, arity in self._believed():
            out.setdefault(name, set()).add(arity)
        for name, arity in self.declared.items():
            out.setdefault(name, set()).add(arity)
        out.setdefault("start", {0})
        return out

    def _believed(self) -> Iterable[tuple[str, int]]:
        """(name, arity) of each belief held now; a host on another thread than the run gives a copy's."""
        return [(fact.name, fact.arity) for fact in list(self.engine.kb)]

    def goal_names(self) -> dict[str, set[int]]:
        """Goal name -> arities it has plans (or a declaration) for."""
        out = self._arities((TriggerKind.ACHIEVE,), with_body=False)
        for name, ent in self._entities().items():
            if ent.kind is DeclKind.GOAL:
                out.setdefault(name, set())
                if ent.arity is not None:
                    out[name].add(ent.arity)
        return out

    def action_names(self) -> set[str]:
        names = {n for n, e in self._entities().items() if e.kind is DeclKind.ACTION}
        for plan in self.engine.plans:
            for s in plan.body:
                if isinstance(s, ir.ActionCall):
                    names.add(s.atom.name)
        return names

    def _constants(self) -> dict:
        return dict(getattr(self.compiled, "constants", None) or {})

    # ------------------------------------------------------------ + - !

    def _parse(self, text: str, column: int) -> tuple:
        from ..pfa.syntax.line import parse_atom  # (launch may import the front ends)

        parsed, diags = parse_atom(text, SOURCE, 1, column, self._constants())
        if diags:
            d = diags[0]
            raise LineError.at(d.message, d.span, d.hint)
        return parsed

    def _require_ground(self, what: str, args: tuple, spans: tuple) -> None:
        for i, a in enumerate(args):
            if type(a) is Var:
                name = "`_`" if a.name == "_" else f'the variable "{a.name}"'
                raise LineError.at(f"argument {i + 1} is {name}: {what} takes values only", spans[i],
                                   'write a value, like 1 or "a"; variables are for patterns (kb, plans)')

    def _check_arity(self, name: str, n: int, known: set[int], role: str, span: ir.Span | None) -> None:
        if known and n not in known:
            want = " or ".join(str(k) for k in sorted(known))
            raise LineError.at(f"`{name}` takes {want} argument{'s' if want != '1' else ''}, but {n} "
                               f"{'is' if n == 1 else 'are'} given here", span, f"the {role} as the program uses it")

    def _attitude(self, sign: str, text: str, column: int) -> None:
        name, args, name_span, spans = self._parse(text, column)
        beliefs = self.belief_names()
        goals = self.goal_names()
        actions = self.action_names()
        if sign == "!":
            if name not in goals:
                what = "a belief" if name in beliefs else "an action" if name in actions else None
                hint = f"`{name}` is {what}" + (f"; assert it with +{name}(...)" if what == "a belief" else "") if what else None
                if hint is None:
                    close = difflib.get_close_matches(name, list(goals), 1)
                    hint = f"did you mean `{close[0]}`?" if close else "no plan achieves it"
                raise LineError.at(f"unknown goal `{name}`", name_span, hint)
            self._check_arity(name, len(args), goals[name], "goal", name_span)
            self._require_ground("a goal to achieve", args, spans)
            # Said before it is queued: a background run may take it, and print, at once.
            self.write(f"queued {name}({_args(args)}){self._when()}")
            self.engine.achieve(ir.Atom(name, args))
            return
        if name in goals or name in actions:
            raise LineError.at(f"`{name}` is {'a goal' if name in goals else 'an action'}, not a belief", name_span,
                               f"achieve a goal with !{name}(...)" if name in goals else None)
        self._require_ground("a belief asserted or retracted", args, spans)
        atom = ir.Atom(name, args)
        if name not in beliefs:
            if sign == "-":
                raise LineError.at(f"unknown belief `{name}`: there is nothing to retract", name_span)
            self.declared[name] = len(args)
            self.write(f"note: `{name}` is not declared: declared as a plain belief {name}/{len(args)}")
            self.write(f"queued {sign}{atom}{self._when()}")
            self.engine.assert_belief(atom, kind=BeliefKind.BELIEF)
            return
        self._check_arity(name, len(args), beliefs[name], "belief", name_span)
        # Said before it is queued: a background run may take it, and print, at once.
        self.write(f"queued {sign}{atom}{self._when()}")
        if sign == "+":
            self.engine.assert_belief(atom)
        else:
            self.engine.retract_belief(atom)

    def _when(self) -> str:
        return "" if self.running else " (applied at the next cycle: step or run)"


def _args(args: tuple) -> str:
    return ", ".join(format_term(a) for a in args)


def _belief_queries(items: tuple) -> Iterable[ir.BeliefQuery]:
    """The belief queries of a context, inside ``not`` and ``|`` too (R26)."""
    for item in items:
        if isinstance(item, ir.BeliefQuery):
            yield item
        elif isinstance(item, ir.Not):
            yield from _belief_queries(item.items)
        elif isinstance(item, ir.Or):
            for alternative in item.alternatives:
                yield from _belief_queries(alternative)
