"""A binding whose simulator is not installed."""

from profeta_lang.sim import need

need("no_such_simulator_for_tests", "no-such-simulator")
