"""Bad traffic is harmless (R23): payloads too large, not messages, or too many are dropped with a warning.

The gate itself (profeta_lang.agents.guard.Admission) is tested on a fake
clock; then a real agent over Zenoh is flooded by tests/data/zenoh/flood.py
in a private network namespace (loopback only), and must go on: it takes
what its allowance lets through, says what it dropped, naming the sender,
and answers the last, valid message. Without the zenoh extra that test
skips (it fails under CI=true, where the extra is installed).
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from profeta_lang.agents.guard import MAX_SENDERS, Admission, burst_for

ROOT = Path(__file__).resolve().parent.parent
FLOOD = ROOT / "tests" / "data" / "zenoh" / "flood.py"


class _Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def _gate(**kw):
    said = []
    clock = _Clock()
    return Admission(said.append, clock=clock, **kw), said, clock


def test_a_payload_over_the_limit_is_dropped_and_named():
    gate, said, _ = _gate(max_bytes=1_000_000)
    assert gate.take("r2", 1_000_000)
    assert not gate.take("r2", 1_000_001)
    assert said == ["dropped a message of 1,000,001 bytes from r2: larger than the limit of 1 MB"]
    assert gate.dropped == 1


def test_a_sender_past_its_allowance_is_dropped_until_it_slows_down():
    gate, said, clock = _gate(rate=10, burst=20)
    assert all(gate.take("r2", 10) for _ in range(20))  # the burst
    assert not gate.take("r2", 10)
    assert gate.take("r3", 10)  # another sender has its own allowance
    clock.now += 0.5  # five more, at 10 a second
    assert [gate.take("r2", 10) for _ in range(6)] == [True] * 5 + [False]
    assert len(said) == 1 and said[0].startswith("dropped a message from r2: it sent faster than 10 messages a second")


def test_drops_are_summed_up_not_said_one_line_each():
    gate, said, clock = _gate(rate=1, burst=1)
    gate.take("r2", 1)
    for _ in range(500):
        gate.take("r2", 1)
        clock.now += 0.001
    assert len(said) == 1  # the first drop only
    clock.now += 5
    gate.take("r2", 1)  # (the allowance filled again: taken)
    gate.take("r2", 1)
    assert len(said) == 2 and said[1].startswith("dropped 500 more messages from r2 in 5.")
    gate.take("r2", 1)
    assert gate.close() == ["dropped 1 more message from r2 in 0.0 s: it sent faster than 1 messages a second"]
    assert gate.close() == []


def test_what_a_gate_tracks_is_bounded_whatever_names_senders_make_up():
    gate, said, _ = _gate(rate=1, burst=1)
    for n in range(MAX_SENDERS + 500):
        gate.take(f"s{n}", 1)
    assert len(gate._buckets) == MAX_SENDERS


def test_no_limits_take_everything():
    gate, said, _ = _gate(max_bytes=None, rate=None)
    assert all(gate.take("r2", 10**9) for _ in range(10_000))
    assert said == [] and gate.dropped == 0
    assert burst_for(2_000) == 5_000 and burst_for(0.1) == 1


def test_a_warning_from_another_thread_is_said_by_the_engine_at_its_next_cycle():
    import threading

    from profeta_lang import Engine
    from profeta_lang.core.clock import VirtualClock

    said = []
    engine = Engine(VirtualClock(), reporter=said.append)
    worker = threading.Thread(target=engine.warn_later, args=("dropped 3 messages from r2",))
    worker.start()
    worker.join()
    assert said == []
    engine.step()
    assert [d.message for d in said] == ["dropped 3 messages from r2"]


def test_bad_limits_on_the_command_line_are_usage_errors():
    for flag, value, text in (("--message-limit", "3xB", "is not a number of bytes"),
                              ("--message-rate", "-1", "a message rate is 0 (no limit) or more")):
        done = subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", flag, value, "x.pfa"],
                              capture_output=True, text=True, cwd=str(ROOT))
        assert done.returncode == 2 and text in done.stderr and "Traceback" not in done.stderr


def test_malformed_oversized_and_flooding_traffic_leave_the_agent_running():
    from profeta_lang.agents.zenoh import zenoh_available

    if not zenoh_available():
        if os.environ.get("CI"):
            raise RuntimeError('CI must run the Zenoh tests: pip install ".[zenoh]"')
        pytest.skip('the zenoh extra is not installed (pip install ".[zenoh]")')
    from test_zenoh import PRIVATE

    command = [sys.executable, str(FLOOD)]
    if PRIVATE:
        command = ["unshare", "-n", "sh", "-c", 'ip link set lo up && exec "$@"', "sh"] + command
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    done = subprocess.run(command, capture_output=True, text=True, timeout=180, env=env, cwd=str(ROOT))
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    err = result["err"]
    assert result["rc"] == 0, err
    assert "Traceback" not in err
    lines = result["out"].splitlines()
    assert lines[0] == "sees mallory"
    took = int(lines[1].split()[1])
    assert lines[1] == f"took {took} pings; finish asked by mallory"
    # The allowance (100 a second, bursts of 250) let some through, far from all 20,000.
    assert burst_for(result["rate"]) <= took < result["flood"] // 2, (took, result["flood_s"])
    assert "warning: dropped a payload that is not a message from mallory: not JSON" in err
    assert 'warning: dropped a payload that is not a message from mallory: a message needs "from"' in err
    assert "warning: dropped a message of 2,000,000 bytes from mallory: larger than the limit of 1 MB" in err
    assert "warning: dropped a message from mallory: it sent faster than 100 messages a second" in err
    assert f"more messages from mallory in" in err  # the rest summed up in one line, when the agent stopped
    assert err.count("\n") < 20  # not one line a dropped message
    assert result["peak_mb"] < 300  # the flood did not pile up in memory
