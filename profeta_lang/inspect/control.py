"""The :class:`Inspector`: one engine or a System, watched and controlled, for the inspector's server and CLI.

It owns the run thread. The page's reads (:meth:`Inspector.overview`,
:meth:`~Inspector.static`, :meth:`~Inspector.state`, :meth:`~Inspector.beliefs`)
copy under the inspector's lock what the watches (:mod:`.watch`) built on the
run thread, and never touch a live KB. The controls return
``{"ok": True, ...}`` or ``{"ok": False, "error": text}``, never raise: a bad
command line's text is the REPL's (``<inspector>:1:5: error: ...``, the line
and a caret).

Pausing a live run stops it between cycles as the REPL's ``pause`` does
(``engine.stop()``, then the thread is joined); a System runs one round at a
time in the run thread, so it pauses between rounds. A breakpoint pauses
after the cycle whose PLAN event selected its plan.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path
from typing import Any

from ..engine.machine import Engine, RunResult
from .state import belief_item, belief_text, flying
from .timeline import Frame
from .watch import Pacer, Watch
from .commands import Commands
from .limits import RunLimits

__all__ = ["Inspector", "MAX_BELIEFS"]

#: Past this many beliefs, state() gives their counts by name, and the page asks beliefs() for a name's.
MAX_BELIEFS = 2000


class Inspector:
    """One engine or a System, watched and controlled.

    Thread-safe: every method may be called from the server's thread while
    the run thread runs; state is copied under a lock, never read from a live KB.

    Args:
        target: an :class:`~profeta_lang.engine.Engine` or an :class:`~profeta_lang.agents.system.System`
            (made, loaded, not run yet).
        programs: agent name -> its ``.pfa`` path (for the source text, and the names commands may use).
        buffer: how many cycles of each agent the timeline keeps (None: all).
        speed: on a virtual clock, virtual seconds per wall second (1.0: real time; 0: unpaced).
        paused: start paused at the current cycle (``start()`` then only makes it ready).
        until_idle: the run ends when nothing is left to do (a command then starts it again).
        mode: ``"live"``, or ``"recording"`` (:func:`~profeta_lang.inspect.recorded.inspect_recording`:
            no run thread, every frame already there; step and resume are refused).
        limits: the run's limits, as ``profeta run`` gives them: ``max_cycles`` (a System: rounds),
            ``until`` (the clock's time) and ``wall_timeout`` (seconds of running, pauses left out),
            each counted over the whole run, however often it is paused and resumed.
    """

    def __init__(self, target: Any, *, programs: dict[str, str] | None = None, buffer: int | None = 1000,
                 speed: float = 1.0, paused: bool = False, until_idle: bool = True, mode: str = "live",
                 limits: dict | None = None):
        self.target = target
        self._rounds = 0  # a System's rounds run, for its limits' max_cycles
        self.system = None if isinstance(target, Engine) else target
        engines = [target] if self.system is None else list(target.agents)
        self.clock = engines[0].clock if engines else target.clock
        self.programs = dict(programs or {})
        self.buffer = buffer
        self.speed = float(speed)
        self.mode = mode
        self.until_idle = until_idle
        self._lock = threading.Lock()  # the data: frames, logs, seq
        self._control = threading.RLock()  # the controls, one at a time
        self._seq = [0]  # bumped by the watches with each frame, under _lock
        self._paused = bool(paused) or mode == "recording"
        self._pause_wanted = False
        self._paused_at: dict | None = None
        self._ended: str | None = None
        self._error: str | None = None
        self._thread: threading.Thread | None = None
        self._done = threading.Event()
        self._cancel = threading.Event()  # cuts a pacing sleep short
        self._started = False
        self.recording: dict | None = None  # set by inspect_recording
        self._pacer = Pacer(self.clock, self.speed, self._cancel) if (
            self.speed > 0 and getattr(self.clock, "virtual", False)) else None
        self._first_cycle = engines[0].cycle if engines else 0
        self.limits = RunLimits(limits, self.clock)
        self.watches: dict[str, Watch] = {}
        for engine in engines:
            w = Watch(engine, self._lock, buffer, self._frame_closed, self._seq)
            w.attach()
            self.watches[engine.name] = w
        self._commands = {name: Commands(w, self.programs.get(name), self._command_queued, self._will_run)
                          for name, w in self.watches.items()}

    # ------------------------------------------------------------ frames (run thread)

    def _frame_closed(self, watch: Watch, frame: Frame, hit: int) -> None:
        """A breakpoint's plan was selected in ``frame``'s cycle: pause after it."""
        with self._lock:
            if self._paused_at is None and self.mode == "live":
                self._paused_at = {"agent": watch.name, "cycle": frame.cycle, "plan": hit}
            else:
                hit = None
        if hit is not None:
            self._pause_wanted = True
            self._cancel.set()
            if self.system is None:
                watch.engine.stop()  # run() returns after this cycle (R21); the thread ends itself

    def _bump(self) -> None:
        with self._lock:
            self._seq[0] += 1

    # ------------------------------------------------------------ the run

    def start(self) -> None:
        """Start the run thread (or, when made paused, stay paused at the current cycle)."""
        with self._control:
            if self._started:
                return
            self._started = True
            if self.mode == "recording":
                self._done.set()
                return
            if not self._paused:
                self._launch()

    def _launch(self) -> None:
        self._pause_wanted = False
        self._cancel.clear()
        self._done.clear()
        self._paused = False
        pace = self._pacer
        if pace is not None:
            pace.restart()
        target = self._run_system if self.system is not None else self._run_engine
        self._thread = threading.Thread(target=target, args=(pace,), name="profeta-inspect-run", daemon=True)
        self._bump()
        self._thread.start()

    def _run_engine(self, pace: Any) -> None:
        engine = self.target
        watch = self.watches[engine.name]
        watch.pace = pace
        outcome: str | None = None
        began = time.monotonic()
        try:
            left = self.limits.left(engine.cycle - self._first_cycle)
            outcome = left if isinstance(left, str) else engine.run(stop_when_idle=self.until_idle, **left).value
        except BaseException as exc:  # noqa: BLE001 - an engine bug ends the run, said in overview()
            self._error = f"the run stopped: {type(exc).__name__}: {exc}"
            outcome = "aborted"
        finally:
            self.limits.ran_s += time.monotonic() - began
            watch.pace = None
            self._finish(outcome)

    def _run_system(self, pace: Any) -> None:
        system = self.system
        outcome: str | None = None
        began = time.monotonic()
        try:
            while not self._pause_wanted:
                if pace is not None and not pace():
                    break  # paused during the paced wait: the round is left for later
                left = self.limits.left(self._rounds, time.monotonic() - began)
                if isinstance(left, str):
                    outcome = left
                    break
                result = system.run(max_rounds=1, stop_when_idle=self.until_idle, until=left.get("until"))
                self._rounds += 1
                if result is not RunResult.CYCLE_LIMIT and result is not RunResult.STOPPED:
                    outcome = result.value
                    break
        except BaseException as exc:  # noqa: BLE001
            self._error = f"the run stopped: {type(exc).__name__}: {exc}"
            outcome = "aborted"
        finally:
            self.limits.ran_s += time.monotonic() - began
            self._finish(outcome)

    def _finish(self, outcome: str | None) -> None:
        """The run thread ends: paused (stopped on request), or the run's outcome kept."""
        for w in self.watches.values():
            w.refresh()
        with self._lock:
            if outcome is None or (outcome == "stopped" and self._pause_wanted):
                self._paused = True
            else:
                self._ended = outcome
                if outcome == "stopped":  # stopped from outside (engine.stop()): as good as paused
                    self._paused = True
                    self._ended = None
            self._seq[0] += 1
        self._done.set()

    def wait(self, timeout: float | None = None) -> str | None:
        """Wait until the run ends (or pauses); its outcome ("halted", "idle", ...), None while it has not ended."""
        thread = self._thread
        if thread is not None:
            thread.join(timeout)
        elif self.mode == "live" and not self._paused:
            self._done.wait(timeout)
        return self._ended

    def close(self) -> None:
        """Stop the run, join the thread, and detach from the engines."""
        self.pause()
        for w in self.watches.values():
            w.detach()

    def _stop_thread(self) -> None:
        thread = self._thread
        if thread is None or not thread.is_alive():
            return
        self._pause_wanted = True
        self._cancel.set()
        if self.system is not None:
            self.system.wake()
        else:
            self.target.stop()
        thread.join(timeout=10.0)

    @property
    def running(self) -> bool:
        """True while the run thread runs."""
        thread = self._thread
        return thread is not None and thread.is_alive()

    # ------------------------------------------------------------ controls

    def pause(self) -> dict:
        """Pause the run between cycles (a System: between rounds)."""
        with self._control:
            if self.mode == "recording":
                return {"ok": True, "paused": True}
            if self._ended is not None:
                return {"ok": False, "error": f"the run has ended ({self._ended})"}
            self._stop_thread()
            with self._lock:
                self._paused = True
                self._seq[0] += 1
            return {"ok": True, "paused": True, "cycle": self._cycle_now()}

    def resume(self) -> dict:
        """Run again after a pause (a breakpoint's pause included)."""
        with self._control:
            refused = self._refuse_run("resume")
            if refused:
                return refused
            if self.running:
                return {"ok": True, "paused": False}
            with self._lock:
                self._paused_at = None
            self._started = True
            self._launch()
            return {"ok": True, "paused": False}

    def step(self, cycles: int = 1) -> dict:
        """Run ``cycles`` cycles (a System: rounds, one cycle of each agent) while paused."""
        with self._control:
            refused = self._refuse_run("step")
            if refused:
                return refused
            if self.running:
                return {"ok": False, "error": "the run is running: pause first"}
            try:
                n = int(cycles)
            except (TypeError, ValueError):
                return {"ok": False, "error": f"step takes a number of cycles, not {cycles!r}"}
            if n < 1:
                return {"ok": False, "error": "step takes at least 1 cycle"}
            with self._lock:
                self._paused_at = None
            outcome = None
            try:
                for _ in range(n):
                    if self.system is not None:
                        result = self.system.run(max_rounds=1, stop_when_idle=False)
                        if result is RunResult.HALTED:
                            outcome = "halted"
                            break
                    else:
                        if self.target.halted:
                            outcome = "halted"
                            break
                        self.target.step()
                        if self.target.halted:
                            self.target.shutdown()  # as run() shuts a halted engine down (R20)
                            outcome = "halted"
                            break
            except Exception as exc:  # noqa: BLE001 - never a traceback to the page
                return {"ok": False, "error": f"the step stopped: {type(exc).__name__}: {exc}"}
            finally:
                for w in self.watches.values():
                    w.refresh()
            with self._lock:
                if outcome is not None:
                    self._ended = outcome
                self._seq[0] += 1
            return {"ok": True, "cycle": self._cycle_now(), "ended": self._ended}

    def _refuse_run(self, what: str) -> dict | None:
        if self.mode == "recording":
            return {"ok": False, "error": f"a recording cannot {what}: it has run already; pick a cycle on the timeline"}
        if self._ended is not None and self._ended != "idle":
            return {"ok": False, "error": f"the run has ended ({self._ended})"}
        if self._ended == "idle":
            with self._lock:
                self._ended = None
                self._paused = True
        return None

    def _cycle_now(self) -> int:
        with self._lock:
            return max((w.timeline.last_cycle or 0) for w in self.watches.values()) if self.watches else 0

    def _will_run(self) -> bool:
        """Whether queued input is taken without a step: the run runs, or ended idle (a command starts it)."""
        return self.mode == "live" and (self.running or self._ended == "idle")

    def _command_queued(self) -> None:
        """A command queued input: a run that ended idle starts again to take it."""
        with self._control:
            if self.mode == "live" and self._ended == "idle" and not self.running:
                with self._lock:
                    self._ended = None
                self._launch()
            else:
                self._bump()

    def command(self, agent: str, line: str) -> dict:
        """``+b(...)``, ``-b(...)`` or ``!g(...)`` as the REPL reads them, queued as the agent's external input (R15)."""
        commands = self._commands.get(agent)
        if commands is None:
            return {"ok": False, "error": f"no agent named {agent!r}"}
        if self.mode == "recording":
            return {"ok": False, "error": "a recording takes no command: it has run already"}
        return commands.run(line)

    def set_breakpoint(self, agent: str, plan: int, on: bool = True) -> dict:
        """Pause the run after the cycle that selects plan ``plan`` of ``agent`` (``on=False``: no longer)."""
        watch = self.watches.get(agent)
        if watch is None:
            return {"ok": False, "error": f"no agent named {agent!r}"}
        try:
            pid = int(plan)
        except (TypeError, ValueError):
            return {"ok": False, "error": f"a plan is named by its id, not {plan!r}"}
        with self._lock:
            watch.plans.refresh()
            if pid not in watch.plans.by_id:
                return {"ok": False, "error": f"{agent} has no plan {pid}"}
            breakpoints = set(watch.breakpoints)
            (breakpoints.add if on else breakpoints.discard)(pid)
            watch.breakpoints = breakpoints  # a new set: the run thread reads the old or the new, whole
            self._seq[0] += 1
        return {"ok": True, "breakpoints": sorted(breakpoints)}

    def breakpoints(self) -> dict[str, list[int]]:
        """Agent name -> the ids of the plans that pause the run when selected."""
        with self._lock:
            return {name: sorted(w.breakpoints) for name, w in self.watches.items()}

    # ------------------------------------------------------------ what the page reads

    def overview(self) -> dict:
        """The run's mode, state and clock, and each agent's stage, cycle and the cycles the timeline holds.

        ``buffer`` 0 means every cycle is kept (a recording); ``paused_at`` says
        which breakpoint paused the run; a recording adds ``recording``
        (its path, last cycle, whether it was cut short, its warnings).
        """
        with self._lock:
            agents = []
            for name, w in self.watches.items():
                f = w.timeline.latest()
                engine = w.engine
                agents.append({"name": name, "stage": f.stage if f else engine.stage, "cycle": f.cycle if f else 0,
                               "time": f.time if f else 0.0, "halted": bool(f.halted) if f else False,
                               "exit_status": int(engine.exit_status) if f and f.halted else None,
                               "first_cycle": w.timeline.first_cycle or 0, "last_cycle": w.timeline.last_cycle or 0})
            out = {"mode": self.mode, "running": self.running and not self._pause_wanted,
                   "paused": self._paused and self._ended is None, "ended": self._ended,
                   "clock": "virtual" if getattr(self.clock, "virtual", False) else "real", "speed": self.speed,
                   "buffer": self.buffer if self.buffer is not None else 0, "agents": agents,
                   "paused_at": dict(self._paused_at) if self._paused_at else None, "seq": self._seq[0]}
            if self._error:
                out["error"] = self._error
            if self.recording is not None:
                out["recording"] = dict(self.recording)
            return out

    def _watch(self, agent: str) -> Watch:
        w = self.watches.get(agent)
        if w is None:
            raise KeyError(f"no agent named {agent!r}")
        return w

    def static(self, agent: str) -> dict:
        """What does not change while the agent runs: its source files, plans and stage diagram."""
        from types import SimpleNamespace

        from ..views.graph import stage_graph, to_mermaid

        w = self._watch(agent)
        with self._lock:
            w.plans.refresh()
            compiled = [w.plans.by_id[i] for i in sorted(w.plans.by_id)]
        plans = [w.plans.describe(c) for c in compiled]
        paths = [self.programs[agent]] if agent in self.programs else []
        for p in plans:
            if p["file"] and p["file"] not in paths:
                paths.append(p["file"])
        files = {}
        for path in paths:
            try:
                files[path] = Path(path).read_text(encoding="utf-8").splitlines()
            except (OSError, UnicodeDecodeError):
                continue
        graph = stage_graph(SimpleNamespace(stages=tuple(w.engine.stages()), plans=tuple(c.plan for c in compiled)))
        return {"agent": agent, "files": files, "plans": plans,
                "graph": {"stages": list(graph.nodes), "edges": [[e.source, e.target, e.label] for e in graph.edges],
                          "mermaid": to_mermaid(graph)}}

    def _copy(self, agent: str, cycle: int | None) -> tuple:
        w = self._watch(agent)
        with self._lock:
            frame = w.timeline.frame(cycle)
            beliefs = w.timeline.beliefs(frame.cycle)
            upto = frame.cycle
            messages = [m for m in w.messages if m["cycle"] <= upto]
            diagnostics = [d for d in w.diagnostics if d["cycle"] <= upto]
            latest = (list(w.timers), list(w.sensors), list(w.actions))
        return w, frame, beliefs, messages, diagnostics, latest

    def state(self, agent: str, cycle: int | None = None) -> dict:
        """The agent at the end of ``cycle`` (None: now); a cycle outside the buffer raises ValueError."""
        w, frame, beliefs, messages, diagnostics, (timers, sensors, actions) = self._copy(agent, cycle)
        actions = actions + flying(w.engine)  # (the others run on workers, between cycles too: read as they are now)
        out = {"agent": agent, "cycle": frame.cycle, "time": frame.time, "stage": frame.stage, "halted": frame.halted}
        if len(beliefs) > MAX_BELIEFS:
            out["beliefs"] = None
            out["belief_names"] = _names(beliefs)
        else:
            out["beliefs"] = _items(beliefs, frame.changed)
        out["removed"] = sorted(belief_text(e) for e in frame.removed)
        out.update({"events": [dict(e) for e in frame.events], "decision": frame.decision,
                    "intentions": frame.intentions, "timers": timers, "sensors": sensors, "actions": actions,
                    "messages": messages, "diagnostics": diagnostics})
        return out

    def beliefs(self, agent: str, cycle: int | None = None, name: str | None = None, limit: int | None = None) -> dict:
        """The agent's beliefs at the end of ``cycle``: their total, counts by name, and the items (``name``'s only)."""
        _, frame, beliefs, *_ = self._copy(agent, cycle)
        chosen = beliefs if name is None else {k: e for k, e in beliefs.items() if e[0] == name}
        items = _items(chosen, frame.changed)
        if limit is not None:
            items = items[:max(0, int(limit))]
        return {"total": len(beliefs), "names": _names(beliefs), "items": items}


def _items(beliefs: dict, changed: dict) -> list[dict]:
    items = [belief_item(e, changed.get(k)) for k, e in beliefs.items()]
    items.sort(key=lambda b: (b["name"], b["text"]))
    return items


def _names(beliefs: dict) -> dict[str, int]:
    counts: dict[str, int] = {}
    for e in beliefs.values():
        counts[e[0]] = counts.get(e[0], 0) + 1
    return dict(sorted(counts.items()))
