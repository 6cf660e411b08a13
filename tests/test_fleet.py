"""The fleet in the warehouse (docs/messages.md, programs/README.md "The fleet"): a dispatcher and
two forklifts running the paper's Program 1, in one process on virtual time (golden runs), and
as three `profeta run` processes over Zenoh, which reach the same fleet summary.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PROGRAMS = ROOT / "programs"
FLEET = [f"r1={PROGRAMS / 'fleet_forklift.pfa'}", f"r2={PROGRAMS / 'fleet_forklift.pfa'}",
         str(PROGRAMS / "fleet_dispatcher.pfa")]
SCENARIOS = ["default", "one_pallet", "no_pallets", "obstacle_dijkstra"]


def _fleet(scenario: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PROFETA_SCENARIO=scenario)
    return subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", "-q", *FLEET], capture_output=True,
                          text=True, env=env, timeout=300, cwd=ROOT)


def _summary(text: str) -> list[str]:
    lines = [line.removeprefix("[dispatcher] ") for line in text.splitlines()]
    return lines[lines.index("---- fleet summary ----"):]


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_fleet_in_one_process(profeta, scenario):
    out = _fleet(scenario)
    assert out.returncode == 0, out.stderr
    # Deterministic: one clock, one bus, agents stepped in turn.
    profeta.golden(f"golden/fleet/{scenario}.out", out.stdout)
    assert _summary(out.stdout)[-1] == "[dispatcher] result: OK (every pallet delivered)".removeprefix("[dispatcher] ")
    for robot in ("r1", "r2"):
        assert f"[{robot}] result: OK (every pallet at its depot, robot parked)" in out.stdout


def test_the_fleet_shares_the_pallets_and_each_is_delivered_once():
    out = _fleet("default")
    assert out.returncode == 0, out.stderr
    delivered = [line.split()[1:4] for line in out.stdout.splitlines() if line.startswith("[dispatcher] r") and " delivered " in line]
    stations = sorted(station for _, _, station in delivered)
    assert stations == ["c2", "c3", "c5", "c6", "c8"]  # every pallet of the scenario, once
    assert {robot for robot, _, _ in delivered} == {"r1", "r2"}  # both forklifts worked


def test_the_fleet_over_zenoh_reaches_the_same_summary():
    from profeta_lang.zenoh_transport import zenoh_available

    if not zenoh_available():
        if os.environ.get("CI"):
            raise RuntimeError('CI must run the Zenoh tests: pip install ".[zenoh]"')
        pytest.skip("the zenoh extra is not installed")
    from test_zenoh import PRIVATE

    here = _fleet("default")
    script = ROOT / "tests" / "data" / "zenoh" / "fleet.sh"
    command = ["sh", str(script), sys.executable]
    if PRIVATE:
        command = ["unshare", "-n", "sh", "-c", 'ip link set lo up && exec "$@"', "sh"] + command
    done = subprocess.run(command, capture_output=True, text=True, timeout=300, cwd=ROOT,
                          env=dict(os.environ, PROFETA_SCENARIO="default"))
    assert done.returncode == 0, done.stdout + done.stderr
    assert _summary(done.stdout) == _summary(here.stdout)
