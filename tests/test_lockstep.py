"""One virtual clock for a fleet of agents in several processes (R34): lock-step rounds over Zenoh, on loopback.

Each fleet runs tests/data/lockstep/driver.py, which starts the four agents as
`profeta run` processes; the driver runs inside a private network namespace
where the machine allows it (`unshare -n`, loopback brought up), so nothing can
leave the machine. In CI (CI=true) these tests must run: the zenoh extra is
installed there.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from profeta_lang.agents.zenoh import zenoh_available

if not zenoh_available():
    if os.environ.get("CI"):
        raise RuntimeError('CI must run the Zenoh tests: pip install ".[zenoh]"')
    pytest.skip('the zenoh extra is not installed (pip install ".[zenoh]")', allow_module_level=True)

DATA = Path(__file__).parent / "data" / "lockstep"
ROOT = Path(__file__).resolve().parent.parent
FLEET = ["dispatcher", "w1", "w2", "w3"]


from test_zenoh import PRIVATE  # noqa: E402 (whether a private network namespace can be made here)


def _env() -> dict:
    return dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(DATA), os.environ.get("PYTHONPATH", "")]))


def _scenario(name: str, out: Path) -> dict:
    command = [sys.executable, str(DATA / "driver.py"), name, str(out)]
    if PRIVATE:
        command = ["unshare", "-n", "sh", "-c", 'ip link set lo up && exec "$@"', "sh"] + command
    done = subprocess.run(command, capture_output=True, text=True, timeout=240, env=_env(), cwd=str(ROOT))
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def _decisions(path: Path) -> list[dict]:
    """A trace's events, the program's path cut to its file name (the runs name it differently)."""
    events = []
    for line in path.read_text().splitlines():
        event = json.loads(line)
        if "at" in event and event["at"]:
            event["at"] = os.path.basename(event["at"])
        events.append(event)
    return events


def _one_process(out: Path) -> dict:
    """The same four programs as one system in one process: each agent's lines (its prefix cut) and trace."""
    files = [str(DATA / "dispatcher.pfa")] + [f"{w}={DATA / 'worker.pfa'}" for w in FLEET[1:]]
    done = subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", "-q", "--trace-json",
                           str(out / "{name}.jsonl"), *files], capture_output=True, text=True, timeout=120,
                          env=_env(), cwd=str(ROOT))
    assert done.returncode == 0, done.stderr
    lines: dict[str, list[str]] = {name: [] for name in FLEET}
    for line in done.stdout.splitlines():
        name = line[1:line.index("]")]
        lines[name].append(line.replace(f"[{name}] ", ""))  # stamp() and show_line() each write the prefix
    return {name: {"out": lines[name], "trace": _decisions(out / f"{name}.jsonl")} for name in FLEET}


def test_r34_a_fleet_in_four_processes_runs_as_in_one_process(tmp_path):
    alone = tmp_path / "one"
    alone.mkdir()
    expected = _one_process(alone)
    assert any("is late" in line for line in expected["dispatcher"]["out"])  # timing matters in this fleet
    assert expected["w1"]["out"][-1] == "t=10.000 lost dispatcher"
    for run in ("first", "second"):
        out = tmp_path / run
        out.mkdir()
        result = _scenario("fleet", out)
        for name in FLEET:
            agent = result[name]
            assert agent["rc"] == 0, (name, agent["err"])
            assert agent["err"] == "", (name, agent["err"])
            assert agent["out"].splitlines() == expected[name]["out"], (run, name)
            assert _decisions(out / f"{name}.jsonl") == expected[name]["trace"], (run, name)
        # A lock-step agent's recording replays alone, with no fleet and no session (R21, R23).
        replay = _run("-q", "--name", "w1", "--replay", str(out / "w1.rec"), str(DATA / "worker.pfa"))
        assert replay.returncode == 0, replay.stderr
        assert replay.stdout.splitlines() == expected["w1"]["out"]


def test_r34_a_follower_killed_in_the_middle_ends_the_run_naming_it(tmp_path):
    result = _scenario("killed", tmp_path)
    assert result["w2"]["rc"] != 0  # killed
    for name in ("dispatcher", "w1", "w3"):
        agent = result[name]
        assert "Traceback" not in agent["err"]
        assert agent["rc"] == 4, (name, agent["err"])
        assert agent["err"].splitlines() == [
            "profeta: agent w2 left the fleet in the middle of the run (its process ended): the lock-step run ends"]


def test_r34_two_agents_that_both_lead_are_told_so(tmp_path):
    result = _scenario("conflict", tmp_path)
    says = [result[name]["err"] for name in ("dispatcher", "w1")]
    assert all(result[name]["rc"] == 4 for name in ("dispatcher", "w1")), says
    assert any("leads a fleet too" in err for err in says), says
    assert not any("Traceback" in err for err in says), says


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", *args], capture_output=True, text=True,
                          timeout=60, env=_env(), cwd=str(ROOT))


def test_r34_virtual_time_over_the_network_without_lockstep_is_refused():
    # Refused before any session opens: no namespace needed, nothing listens.
    worker = str(DATA / "worker.pfa")
    for extra in ([], ["--virtual-time"]):
        done = _run("--listen", "tcp/127.0.0.1:9", *extra, worker)  # the program says virtual_time = True
        assert done.returncode == 2
        assert done.stderr.splitlines() == [
            "profeta: virtual time over the network needs one clock for the whole fleet: give every agent "
            "--lockstep a,b,c,d (the fleet's agents, in the order they run), or run with --real-time"]
    for args, says in (
        (["--lockstep", "a,b", worker], "--lockstep goes with --listen/--connect"),
        (["--lockstep", "a,b", "--connect", "tcp/127.0.0.1:9", worker], "does not name this agent, worker"),
        (["--lockstep", "worker,b", "--real-time", "--connect", "tcp/127.0.0.1:9", worker], "leave out --real-time"),
        (["--lockstep", "worker,worker", "--connect", "tcp/127.0.0.1:9", worker], "give each agent's name once"),
        (["--virtual-time", "--connect", "tcp/127.0.0.1:9", str(ROOT / "tests/data/zenoh/seller.asl")],
         "Jason's .asl agents over Zenoh have no lock-step yet"),
    ):
        done = _run(*args)
        assert done.returncode == 2, (args, done.stderr)
        assert len(done.stderr.splitlines()) == 1 and says in done.stderr, (args, done.stderr)
