"""The ``.asl`` session's commands that show an agent and run the system: ``kb``, ``plans``, ``step``, ``run``, ...

:class:`AslShow` is mixed into :class:`~profeta_lang.repl.asl.AslSession`.
What it shows is Jason's text (:func:`~profeta_lang.engine.asl.terms.to_text`,
:mod:`profeta_lang.engine.asl.text`): beliefs with their annotations, plans
as ``.list_plans`` prints them. A system cycle is one reasoning cycle of
each agent in turn, as ``profeta run`` runs them.
"""

from __future__ import annotations

import contextlib
from typing import Any, Iterator

from ..views.trace import where
from .line import WORD, LineError
from .running import SECONDS

__all__ = ["AslShow"]

#: ``?q`` and ``kb`` of a rule list at most this many solutions (a recursive rule may have endless ones).
_MAX_SOLUTIONS = 1000
#: ``run`` stops after this many cycles unless told otherwise (agents that never go quiet).
_RUN_CYCLES = 10000


class AslShow:
    """``kb``, ``plans``, ``intentions``, ``events``, ``?q``, ``.ia(...)``, ``step``, ``run``, ``advance``, ``time``."""

    # ------------------------------------------------------------ queries

    @contextlib.contextmanager
    def _in_agent(self) -> Iterator[Any]:
        """The agent, with what its functions need (``math.random`` draws from its generator)."""
        from ..engine.asl.terms import FUNCTION_CONTEXT

        agent = self.agent
        token = FUNCTION_CONTEXT.set(agent)
        try:
            yield agent
        finally:
            FUNCTION_CONTEXT.reset(token)

    def _solutions(self, agent: Any, cond: Any) -> list[dict] | None:
        """At most :data:`_MAX_SOLUTIONS` solutions of ``cond``; None (and the failure said) when it fails."""
        from ..engine.asl.intentions import PlanFailed
        from ..engine.asl.solver import solve
        from ..engine.asl.terms import ArithmeticError_

        out: list[dict] = []
        try:
            for env in solve(agent, cond, {}):
                out.append(env)
                if len(out) == _MAX_SOLUTIONS:
                    break
        except PlanFailed as exc:
            self.write(f"failed: {exc.msg or exc.error}")
            return None
        except ArithmeticError_ as exc:
            self.write(f"failed: {exc}")
            return None
        except RecursionError:
            self.write("failed: a rule recursed too deep")
            return None
        except Exception as exc:  # as a step would: the library's own error fails it, the session goes on
            self.write(f"failed: internal error ({type(exc).__name__}: {exc})")
            return None
        return out

    def query(self, text: str, col: int) -> None:
        """``?b(X) & X > 1``: each solution's bindings, as a context finds them (beliefs, then rules)."""
        from ..engine.asl.terms import resolve, to_text, variables

        cond = self._term(text, col)
        with self._in_agent() as agent:
            found = self._solutions(agent, cond)
        if found is None:
            return
        names = [v for v in variables(cond) if not v.anonymous]
        if not found:
            self.write("no")
            return
        if not names:
            self.write("yes")
            return
        self.table([v.name for v in names], [[to_text(resolve(v, env)) for v in names] for env in found])
        if len(found) == _MAX_SOLUTIONS:
            self.write(f"(the first {_MAX_SOLUTIONS} solutions: there may be more)")

    def internal(self, text: str, col: int) -> None:
        """``.print("hi")``, ``.my_name(N)``: the internal action run now, as a step of a plan of its own."""
        from ..engine.asl import program as P
        from ..engine.asl.intentions import IM, Intention, IntentionDropped, PlanFailed, Suspend
        from ..engine.asl.terms import ArithmeticError_, Struct, resolve, to_text, variables

        term = self._term(text, col)
        if type(term) is not Struct or not term.functor.startswith("."):
            raise LineError("expected an internal action, like .print(\"hi\") or .my_name(N)", col,
                            col + len(text.rstrip()))
        step = P.Internal(term)
        goal = Struct("repl")
        plan = P.Plan(P.Trigger("+", "achieve", goal), None, (step,), Struct("repl"))
        it = Intention()
        im = IM(plan, {}, goal, "+", "achieve")
        im.todo.clear()
        it.stack.append(im)
        with self._in_agent() as agent:
            agent.current = it
            try:
                agent.run_step(it, im, step)
            except PlanFailed as exc:
                self.write(f"failed: {exc.msg or exc.error}")
                return
            except Suspend:
                self.write(f"{term.functor} suspends the intention that runs it: post a goal whose plan calls it")
                return
            except IntentionDropped:
                self.write("the intention of the line was dropped")
                return
            except ArithmeticError_ as exc:
                self.write(f"failed: {exc}")
                return
            except RecursionError:
                self.write("failed: a rule or term recursed too deep")
                return
            except Exception as exc:  # as a step would: the library's own error fails it, the session goes on
                self.write(f"failed: internal error ({type(exc).__name__}: {exc})")
                return
            finally:
                agent.current = None
        names = [v for v in variables(term) if not v.anonymous]
        shown = ", ".join(f"{v.name} = {to_text(resolve(v, im.env))}" for v in names)
        self.write(shown or "done")

    # ------------------------------------------------------------ inspection

    def cmd_kb(self, arg: str, col: int) -> None:
        from ..engine.asl.text import rule_text
        from ..engine.asl.terms import Struct, resolve, to_text
        from ..engine.asl.unify import unify

        agent = self.agent
        if not arg:
            lines = [to_text(b) + "." for b in agent.bb]
            lines += [rule_text(r) + "." for rules in agent.rules.values() for r in rules]
            for line in lines:
                self.write(line)
            if not lines:
                self.write(f"{agent.name} believes nothing")
            return
        pattern = self._term(arg, col)
        if type(pattern) is not Struct:
            raise LineError("expected a literal to match: kb b(X)", col, col + len(arg))
        if agent.rules.get(pattern.key):  # a rule's name: its solutions, as a context finds them
            with self._in_agent():
                found = self._solutions(agent, pattern)
            lines = [to_text(resolve(pattern, env)) for env in found or ()]
        else:
            lines = [to_text(b) for b in agent.bb.candidates(pattern.key) if unify(pattern, b, {}) is not None]
        for line in lines:
            self.write(line + ".")
        if not lines:
            self.write("nothing matches")

    def cmd_plans(self, arg: str, col: int) -> None:
        from ..engine.asl import program as P
        from ..engine.asl.terms import Struct, annot_list
        from ..engine.asl.text import plan_text

        if arg:
            m = WORD.match(arg)
            if m is None or m.end() != len(arg):
                raise LineError("expected a name: plans NAME", col, col + len(arg))
        rows = []
        for i, plan in enumerate(self.agent.plans, 1):
            lit = plan.trigger.literal
            if arg and getattr(lit, "functor", None) != arg:
                continue
            label = plan.label
            if label is not None:  # its url is the `where` column
                kept = tuple(a for a in annot_list(label.annots) if not (type(a) is Struct and a.functor == "url"))
                label = Struct(label.functor, label.args, kept)
            shown = P.Plan(plan.trigger, plan.context, plan.body, label, plan.span)
            rows.append([str(i), where(plan.span) or "-", plan_text(shown) + "."])
        if not rows:
            self.write(f"no plan for `{arg}`" if arg else "no plans")
            return
        self.table(["#", "where", "plan"], rows)

    def cmd_intentions(self, arg: str, col: int) -> None:
        """Each intention, numbered in the agent's order (running, waiting, then those waiting for an event)."""
        from ..engine.asl.terms import resolve, to_text
        from ..engine.asl.text import step_text

        self._no_arg("intentions", arg, col)
        agent = self.agent
        found = agent.intentions()
        if not found:
            self.write("no intentions")
            return
        waiting_for_event = {id(e.intention) for e in agent.events if e.intention is not None}
        for n, it in enumerate(found, 1):  # numbered here: Intention ids count over the whole process
            if it.waiting is not None:
                sus = it.waiting
                state = f"waiting ({sus.what})" if sus.what else "waiting"
                if sus.until is not None:
                    state += f" until t={sus.until:g}"
            elif id(it) in waiting_for_event:
                state = "waiting for its event to be handled"
            else:
                state = "running"
            self.write(f"intention {n}: {state}")
            for depth, im in enumerate(reversed(it.stack)):
                bind = ", ".join(f"{k.name}={to_text(resolve(v, im.env))}" for k, v in im.env.items()
                                 if hasattr(k, "name") and not k.name.startswith("_"))
                label = im.plan.label.functor if im.plan.label is not None else ""
                at = where(im.plan.span)
                self.write(f"  {depth}: {im.trigger_text()}  @{label}" + (f"  [{at}]" if at else "")
                           + (f"  {bind}" if bind else ""))
                rest = [step_text(s) for s in reversed(im.todo) if hasattr(s, "__dataclass_fields__")]
                self.write("     next: " + ("; ".join(rest) if rest else "(nothing)"))

    def cmd_events(self, arg: str, col: int) -> None:
        from ..engine.asl.terms import to_text

        self._no_arg("events", arg, col)
        agent = self.agent
        if not agent.events and not agent.mailbox:
            self.write("no events")
            return
        number = {id(it): n for n, it in enumerate(agent.intentions(), 1)}  # as `intentions` numbers them
        for i, ev in enumerate(agent.events):
            of = number.get(id(ev.intention)) if ev.intention is not None else None
            self.write(f"{i}: {ev.text()}" + (f"  (of intention {of})" if of is not None else ""))
        for msg in agent.mailbox:
            self.write(f"message from {msg.sender}: {msg.performative} {to_text(msg.content)}")

    # ------------------------------------------------------------ running

    def _count(self, arg: str, col: int, cmd: str, default: int) -> int:
        if not arg:
            return default
        if not arg.isdigit() or int(arg) < 1:
            wanted = "step N, step 5s" if cmd == "step" else f"{cmd} N"
            raise LineError(f"expected a number of cycles{' or of seconds' if cmd == 'step' else ''}: {wanted}",
                            col, col + len(arg))
        return int(arg)

    def _can_run(self) -> bool:
        self.agent  # noqa: B018  (a LineError when nothing is loaded)
        if self.system.stopped:
            self.write("the system has stopped (.stopMAS); reload to start again")
            return False
        return True

    def _idle(self) -> bool:
        return not any(a.has_work() for a in self.system.agents.values())

    def _one_cycle(self) -> None:
        """One reasoning cycle of every agent; with nothing to do, virtual time first jumps to the next wake."""
        system = self.system
        clock = system.clock
        if clock.virtual and self._idle():
            wake = system.next_wake()
            if wake is not None and wake > clock.now():
                clock.advance_to(wake)
        system.run(max_cycles=1)
        self.cycle += 1

    def _summary(self, ran: int, why: str = "") -> None:
        text = f"{ran} cycle{'s' if ran != 1 else ''} run; now cycle {self.cycle}, t={self.system.clock.now():.3f}"
        if self.system.stopped:
            text += "; stopped (.stopMAS)"
        elif why:
            text += f"; {why}"
        self.write(text)

    def cmd_step(self, arg: str, col: int) -> None:
        seconds = SECONDS.match(arg)
        if seconds is not None and float(seconds.group(1)) > 0:  # `step 5s`: advance, traced as a step is
            with self._traced():
                self.cmd_advance(seconds.group(1), col)
            return
        n = self._count(arg, col, "step", 1)
        if not self._can_run():
            return
        ran = 0
        with self._traced():
            for _ in range(n):
                if self.system.stopped:
                    break
                self._one_cycle()
                ran += 1
        self._summary(ran)

    def cmd_run(self, arg: str, col: int) -> None:
        limit = self._count(arg, col, "run", _RUN_CYCLES)
        if not self._can_run():
            return
        ran = 0
        why = ""
        while not self.system.stopped:
            if self._idle() and (self.system.next_wake() is None or not self.system.clock.virtual):
                why = "nothing left to do" if self.system.next_wake() is None else "idle until a timer"
                break
            if ran == limit:
                why = f"{limit} cycles (run N for more)"
                break
            self._one_cycle()
            ran += 1
        self._summary(ran, why)

    def cmd_advance(self, arg: str, col: int) -> None:
        try:
            seconds = float(arg)
        except ValueError:
            raise LineError("expected seconds: advance SECONDS", col, col + max(1, len(arg))) from None
        if seconds < 0:
            raise LineError("time does not go back: advance takes seconds >= 0", col, col + len(arg))
        if not self._can_run():
            return
        clock = self.system.clock
        if not clock.virtual:
            raise LineError("advance needs a virtual clock: start without --real-time", 1, 8)
        end = clock.now() + seconds
        ran = 0
        while not self.system.stopped and ran < _RUN_CYCLES:
            if self._idle():
                wake = self.system.next_wake()
                if wake is None or wake > end:
                    break
            self._one_cycle()
            ran += 1
        if clock.now() < end and not self.system.stopped:
            clock.advance_to(end)
        self._summary(ran, "busy: time stops while agents work" if ran == _RUN_CYCLES else "")

    def cmd_time(self, arg: str, col: int) -> None:
        self._no_arg("time", arg, col)
        self.agent  # noqa: B018
        clock = self.system.clock
        wake = self.system.next_wake()
        self.write(f"t={clock.now():.3f} ({'virtual' if clock.virtual else 'real'} clock), cycle {self.cycle}"
                   + (f"; next timer at t={wake:.3f}" if wake is not None else ""))
