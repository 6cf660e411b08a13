"""Actions and sensors that misbehave on purpose, for the field tests (tests/test_field.py).

What each does is steered by environment variables, so one program covers
many faults: FIELD_LOG names a file where hooks write what they saw.
"""

import os
import time

from profeta_lang import Action, AsyncAction, AsyncSensor, Reactor, Sensor

LOG = os.environ.get("FIELD_LOG")


def note(text):
    if LOG:
        with open(LOG, "a", encoding="utf-8") as f:
            f.write(text + "\n")


class sleep_long(AsyncAction):
    """Sleeps FIELD_SLEEP seconds (default 10) off the engine thread."""

    def execute(self):
        time.sleep(float(os.environ.get("FIELD_SLEEP", "10")))


class block_here(Action):
    """Sleeps FIELD_SLEEP seconds on the engine thread."""

    def execute(self):
        time.sleep(float(os.environ.get("FIELD_SLEEP", "10")))


class motor(Action):
    """Stands for a motor driver: its hooks say when they run."""

    def start(self):
        note("motor start")

    def stop(self):
        note("motor stop")

    def execute(self):
        note(f"motor {self[0]}")


class Blocked(AsyncSensor):
    """An AsyncSensor whose sense() blocks for FIELD_SLEEP seconds."""

    period = 0.01

    def sense(self):
        time.sleep(float(os.environ.get("FIELD_SLEEP", "10")))


class Session(Sensor):
    """Stands for a middleware session: opened by start(), closed by stop()."""

    def start(self):
        note("session open")

    def stop(self):
        note("session closed")

    def sense(self):
        return None


class HangingStop(Sensor):
    """A sensor whose stop() never returns (a driver that does not answer)."""

    def start(self):
        note("hanging start")  # the run has begun: the test's first signal may come

    def stop(self):
        note("hanging stop")
        time.sleep(60)


class done(Reactor):
    pass


class tell_profeta(Action):
    """Talks back the paper's way: PROFETA.assert_belief(...) from inside an action."""

    def execute(self):
        from profeta_lang import PROFETA

        PROFETA.assert_belief(done())
