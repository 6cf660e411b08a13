"""Checks of what can run: stages entered and stages nothing enters, plans an earlier plan shadows (R02, R08)."""

from __future__ import annotations

import difflib
from typing import Any

from ...core import ir
from ...core.errors import Diagnostic
from ...core.terms import Var
from .findings import at_site as _at_site
from .findings import err as _err
from .findings import warn as _warn

__all__ = ["check_stages", "check_shadowed"]


def check_stages(plans: tuple, stages: dict, out: list) -> None:
    entered: set = set()
    for plan in plans:
        for step in plan.body:
            if isinstance(step, ir.SetStage):
                target = step.stage
                if type(target) is Var:
                    entered.add(None)  # a computed stage: any stage may be entered
                    continue
                entered.add(target)
                if target not in stages:
                    close = difflib.get_close_matches(str(target), [str(s) for s in stages], n=1)
                    hint = f'did you mean "{close[0]}"?' if close else (
                        f'add `stage("{target}")` before the plans of that stage' if isinstance(target, str) else None
                    )
                    _err(out, f"there is no stage {ir.format_term(target)}", step.span, hint, "stage")
    if None in entered:
        return
    for name, span in stages.items():
        if name not in entered:
            _warn(
                out,
                f'no `set_stage("{name}")` enters stage "{name}": its plans can never run',
                span,
                None,
                "stage",
            )


# ---------------------------------------------------------------- shadowed plans


def _generality(atom: ir.Atom) -> str:
    """``general`` when every argument is a distinct variable, ``ground`` when none is, else ``mixed``."""
    names = []
    for a in atom.args:
        if type(a) is Var:
            names.append(a.name)
        else:
            return "ground" if all(type(b) is not Var for b in atom.args) else "mixed"
    named = [n for n in names if n != "_"]
    return "general" if len(named) == len(set(named)) else "mixed"


def check_shadowed(plans: tuple, out: list, sites: dict | None = None) -> None:
    general: dict[tuple, ir.Plan] = {}
    exact: dict[tuple, ir.Plan] = {}
    for plan in plans:
        t = plan.trigger
        key = (t.kind, t.atom.name, t.atom.arity)
        try:
            exact_key = (key, tuple([_norm(a) for a in t.atom.args]))
            hash(exact_key)
        except TypeError:
            exact_key = None
        shadow = None
        for scope in (plan.stage, None) if plan.stage is not None else (None,):
            shadow = general.get((key, scope))
            if shadow is None and exact_key is not None:
                shadow = exact.get((exact_key, scope))
            if shadow is not None:
                break
        if shadow is not None:
            where = "the global plan" if shadow.stage is None and plan.stage is not None else "the plan"
            line = shadow.span.line if shadow.span else "?"
            shadow_site = (sites or {}).get(id(shadow))
            if shadow_site:
                line = f"{line} (from {shadow_site})"
            found: list[Diagnostic] = []
            _warn(
                found,
                f"this plan can never be chosen: {where} at line {line} has the same trigger and no context",
                plan.span,
                "the first applicable plan wins (R02): put the more specific plan first, or give the earlier one a context",
                "unreachable",
            )
            site = (sites or {}).get(id(plan))
            out.extend(_at_site(d, site) if site else d for d in found)
            continue
        if plan.context:
            continue
        if _generality(t.atom) == "general":
            general.setdefault((key, plan.stage), plan)
        if exact_key is not None:
            exact.setdefault((exact_key, plan.stage), plan)


def _norm(a: Any) -> Any:
    if type(a) is Var:
        return ("<var>",) if a.name == "_" else ("<var>", a.name)
    return (type(a).__name__, a)

