"""Settings of the Zenoh test agents, from the environment (the test driver sets them)."""

import os

#: How many pongers the pinger plays with before it halts.
PONGERS = int(os.environ.get("PONGERS", "1"))
