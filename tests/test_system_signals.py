"""A system stopped by a signal (issue 30, item 5): each agent's recording says how the run ended.

``profeta run --record rec-{name}.jsonl a=beat.pfa b=beat.pfa`` stopped by
SIGTERM (or Ctrl-C) writes every agent's end line with the outcome
``terminated`` (``interrupted``), as one agent's run does (tests/test_field.py),
so that each replay says the run was terminated and ends with its status.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

DATA = Path(__file__).parent / "data" / "system"
PROFETA = [sys.executable, "-m", "profeta_lang.cli"]


@pytest.mark.parametrize("sig, code, outcome", [(signal.SIGTERM, 143, "terminated"), (signal.SIGINT, 130, "interrupted")])
def test_a_signalled_system_records_the_outcome_and_its_replays_say_it(tmp_path, sig, code, outcome):
    beat = str(DATA / "beat.pfa")
    record = str(tmp_path / "rec-{name}.jsonl")
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(PROFETA + ["run", "--real-time", "--record", record, f"a={beat}", f"b={beat}"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    started = []
    deadline = time.monotonic() + 30
    while len(started) < 2 and time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        started += ["x"] if "started" in line else []
    time.sleep(0.2)  # a few beats recorded
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == code, err
    assert "Traceback" not in err
    for agent in ("a", "b"):
        path = tmp_path / f"rec-{agent}.jsonl"
        end = json.loads(path.read_text().splitlines()[-1])
        assert end.get("outcome") == outcome, end
        replay = subprocess.run(PROFETA + ["run", "--replay", str(path), "--name", agent, beat],
                                capture_output=True, text=True, timeout=120)
        assert replay.returncode == code, replay.stderr
        assert f"(the recorded run: {outcome})" in replay.stderr
        assert replay.stdout == f"started\n"
