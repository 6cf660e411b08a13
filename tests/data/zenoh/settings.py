"""Settings of the Zenoh test agents, from the environment (the test driver sets them)."""

import os

#: How many pongers the pinger plays with before it halts.
PONGERS = int(os.environ.get("PONGERS", "1"))

#: The burst of tests/test_zenoh.py's reliability test: how many signals, and how large each one's text is.
BURST_N = int(os.environ.get("BURST_N", "2000"))
BLOB = "x" * int(os.environ.get("BURST_BYTES", "10000"))
