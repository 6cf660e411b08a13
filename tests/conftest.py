"""Shared test helpers: engines on virtual time, collected diagnostics, scripted sensors, a fresh process."""

from __future__ import annotations

import pytest

pytest_plugins = ["pytester"]  # the profeta plugin's own options are tested in a pytester session

from profeta_lang import Engine, Sensor, VirtualClock, defining


def asl_states(system) -> list:
    """Each Jason agent of ``system`` as the tests compare them: name, cycles, beliefs, events, intentions' stacks."""
    from profeta_lang.engine.asl.terms import to_text

    out = []
    for name, agent in system.agents.items():
        stacks = [[(to_text(im.literal), len(im.todo), sorted((repr(k), repr(v)) for k, v in im.env.items()))
                   for im in it.stack] for it in agent.intentions()]
        out.append((name, agent.cycles, [to_text(b) for b in agent.bb], [ev.text() for ev in agent.events], stacks))
    return out


def fresh_python(code: str, cwd) -> list[str]:
    """Run ``code`` (dedented) in a new Python process in ``cwd``: the words of its output (its stderr fails the test)."""
    import subprocess
    import sys
    import textwrap

    done = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=cwd, capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout.split()


class Diagnostics(list):
    """A reporter that keeps every diagnostic (and can say what it holds)."""

    def __call__(self, diag):
        self.append(diag)

    def messages(self):
        return [d.message for d in self]


class ScriptedSensor(Sensor):
    """Returns the next item of ``script`` at each poll (None when exhausted)."""

    def __init__(self, script):
        self.script = list(script)
        self.polls = 0

    def sense(self):
        self.polls += 1
        return self.script.pop(0) if self.script else None


@pytest.fixture
def diags():
    return Diagnostics()


@pytest.fixture
def engine(diags):
    """A fresh engine on virtual time whose plans are defined inside ``with defining(engine)``."""
    eng = Engine(VirtualClock(), reporter=diags)
    with defining(eng):
        yield eng
