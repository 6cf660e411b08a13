"""A plan's ``run(eng, cur)``: the body as straight-line code, one block per step, resumable at any step (R07-R14)."""

from __future__ import annotations

from typing import Any

from ...core import ir
from ...core.ir import TriggerKind
from ...core.kb import bucket_key, canonical
from ...core.terms import Var
from ..pyexec import statement_parts
from ..steps import arg_recipe, open_arg_recipe
from .context import inline_expression
from .source import Bound, PlanSource, step_span, where, write_block
from .tailcall import hoisted_queries, tail_self_call, write_tail_self
from .templates import ACTION, ASYNC_ACTION, SINGLETON_ADD, TEMPLATES, WAIT

__all__ = ["write_run"]


def _args_expr(src: PlanSource, step: ir.Step, args: tuple, known: Bound, recipe: Any) -> str:
    """The step's arguments as an expression of ``b`` (the bindings)."""
    if recipe is None:
        return src.const(args)
    if all(type(a) is not Var or (a.name != "_" and a.name in known.surely) for a in args):
        parts = [src.const(a) if type(a) is not Var else f"b[{a.name!r}]" for a in args]
        return "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")"
    label = lambda: f"the arguments of {step}, substituted (an unbound variable raises there, R14)"  # noqa: E731
    return f"{src.const(recipe, label)}(b)"


def write_run(src: PlanSource, plan: ir.Plan, bound: list[str]) -> None:
    w = src.lines.append
    body = plan.body
    n = len(body)
    w("    def run(eng, cur):")
    if n == 0:
        src.comment(lambda: "        # an empty body is popped with nothing run (R07)")
        w("        eng._is.pop()")
        w("        return 1")
        return
    loop = tail_self_call(plan)
    w("        stack = eng._is")
    if loop:
        w("        me = cur.plan")
    else:
        w("        obs = True if eng._observers else False  # tested once: each `if obs` below is then a plain jump")
    w("        b = cur.bindings")
    w("        pc = cur.pc  # where this call starts" + (" (less the steps of the rounds before, below)" if loop else ""))
    if loop:
        w("        same = False  # the look-ups of the last step are made (see codegen.tailcall.write_tail_self)")
    w("        try:")
    base = "            "
    if loop:
        src.comment(lambda: f"{base}# R07: the last step achieves this plan's own goal; when it chooses this plan again,")
        src.comment(lambda: f"{base}# the new intention runs in this same call, as the next round of this loop")
        w(f"{base}while True:")
        base += "    "
        w(f"{base}obs = True if eng._observers else False  # tested once a round: each `if obs` below is then a plain jump")
    known = Bound(bound)
    hoist = hoisted_queries(plan) if loop else {}
    ir_plan = src.const(plan)
    for k, step in enumerate(body):
        last = k == n - 1
        ind = base
        src.comment(lambda: f"{ind}# step {k + 1}: {step}  ({where(step_span(step))})")
        if k == 0 and n > 1:
            w(f"{ind}if pc <= 0:" if loop else f"{ind}if pc == 0:")
            ind += "    "
        elif k > 0:
            w(f"{ind}if pc <= {k}:")
            ind += "    "
        w(f"{ind}cur.pc = {k + 1}")
        emit = f"eng._emit(STEP, step={src.const(step)}, plan={ir_plan}, bindings=dict(b))"
        if last and loop:
            pass  # write_tail_self pops and emits
        else:
            if last:
                w(f"{ind}stack.pop()  # R07: popped before its last step runs")
            w(f"{ind}if obs:")
            w(f"{ind}    {emit}")
        pure = False  # only this plan's written-out code ran (see write_tail_self)
        if isinstance(step, ir.Statement):
            pure = _write_statement(src, step, plan.namespace, known, ind, "same = False" if loop else "")
        elif isinstance(step, ir.ActionCall):
            open_args = getattr(step.impl, "_profeta_open_args", False)
            recipe = open_arg_recipe(step.atom.args) if open_args else arg_recipe(step.atom.args)
            if open_args and recipe is not None:
                args = f"{src.const(recipe, lambda: f'the arguments of {step}, unbound ones left open')}(b)"
            else:
                args = _args_expr(src, step, step.atom.args, known, recipe)
            template = ASYNC_ACTION if getattr(step.impl, "_profeta_async", False) else ACTION
            write_block(w, ind, template, args=args, k=k)
        elif isinstance(step, (ir.AddBelief, ir.DelBelief, ir.Achieve, ir.DropGoal)):
            args = _args_expr(src, step, step.atom.args, known, arg_recipe(step.atom.args))
            template = TEMPLATES[type(step)]  # (a goal step: _ACHIEVE)
            kind = src.const(step.kind) if isinstance(step, ir.AddBelief) else None
            name = src.const(step.atom.name)
            arity = len(step.atom.args)
            goal = f"({name}, a)"
            if isinstance(step, ir.Achieve) and args.isidentifier():  # ground: the goal is a constant too
                goal = src.const((step.atom.name, step.atom.args))
            elif isinstance(step, ir.AddBelief) and step.kind is ir.BeliefKind.SINGLETON:
                template = SINGLETON_ADD
            ckey = None
            if isinstance(step, ir.Achieve):
                ckey = src.const(canonical((TriggerKind.ACHIEVE._value_, step.atom.name, arity, None)))
            fields = dict(args=args, name=name, arity=arity, k=k, kind=kind, goal=goal, ckey=ckey, stale="")
            if isinstance(step, ir.DelBelief):
                fields["bucket"] = f"kb._buckets.get({src.const(bucket_key(step.atom.name, arity))})"
            if template is SINGLETON_ADD:
                key = bucket_key(step.atom.name, arity)
                fields["bucket"] = f"kb._buckets[{src.const(key)}]"
                if loop:
                    pure = True
                    fields["stale"] = "same = False"
                    if key in hoist:  # the bucket this round's context looked up
                        fields["bucket"] = f"q{hoist[key]} if same else {fields['bucket']}"
            if loop and last:
                write_tail_self(src, plan, known, ind, dict(fields, emit=emit))
            else:
                write_block(w, ind, template, **fields)
        elif isinstance(step, ir.Wait):
            write_block(w, ind, WAIT, k=k)
            if step.event is not None:  # the match binds the pattern's variables for the rest of the body (R24)
                names = [a.name for a in step.event.atom.args if type(a) is Var and a.name != "_"]
                known.surely.update(names)
                known.maybe.update(names)
        elif isinstance(step, ir.SetStage):
            stage_args = (step.stage,)
            args = _args_expr(src, step, stage_args, known, arg_recipe(stage_args))
            w(f"{ind}eng.set_stage({args}[0])  # R08")
        else:
            raise TypeError(f"not a plan step: {step!r}")
        if loop and not last and not pure:
            w(f"{ind}same = False")
        if not last:
            w(f"{ind}if eng._halted:  # R16")
            w(f"{ind}    return {k + 1} - pc")
    w("        except KeyboardInterrupt:")
    w("            raise  # Ctrl-C, or interrupt() out of blocking user code (R21)")
    w("        except BaseException as exc:  # noqa: BLE001 - R12, SystemExit included")
    w("            now = cur.pc  # one past the step that raised")
    w("            eng._step_failed(cur, cur.plan.steps[now - 1], exc)")
    w("            return now - pc")
    w("        return cur.pc - pc")


def _write_statement(src: PlanSource, step: ir.Statement, namespace: dict, known: Bound, ind: str,
                     stale: str = "") -> bool:
    """Write the statement (R13); True when it is written out as a pure expression (``stale``: written in its fallback)."""
    w = src.lines.append
    run, assigned, stored = statement_parts(step, namespace)
    if assigned is not None:
        target, (fn, params, shadows) = assigned
        if all(p in known.surely for p in params) and not any(s in known.maybe for s in shadows):
            # `Var = <expr>`, its variables bound: the fast form (pyexec._fast_form).
            # The bindings are this intention's own (chosen fresh, copied for traces).
            label = lambda: f"the right-hand side of {step} as a function of {', '.join(params) or 'nothing'}"  # noqa: E731
            call = f"{src.const(fn, label)}({', '.join(f'b[{p!r}]' for p in params)})"
            inline = inline_expression(src, fn, lambda name: f"b[{name!r}]")
            if inline is None:
                w(f"{ind}b[{target!r}] = {call}  # R13")
            else:  # a pure expression, written out (pyexec.pure_expression)
                w(f"{ind}try:")
                w(f"{ind}    r = {inline}")
                w(f"{ind}except Exception:  # again as a call, so that the failure is reported at the statement's own line (R12)")
                if stale:
                    w(f"{ind}    {stale}")
                w(f"{ind}    r = {call}")
                w(f"{ind}b[{target!r}] = r  # R13")
            known.surely.add(target)
            known.maybe.add(target)
            known.assigned.append(target)
            return inline is not None
        w(f"{ind}b = cur.bindings = {src.const(run, lambda: f'{step} run over the module (R13)')}(b)  # R13")
        known.surely.add(target)  # it assigned or raised
        known.maybe.add(target)
        known.opaque = True
        return False
    w(f"{ind}b = cur.bindings = {src.const(run, lambda: f'{step} run over the module (R13)')}(b)  # R13")
    known.surely.difference_update(stored)
    known.maybe.update(stored)
    known.opaque = True
    return False

