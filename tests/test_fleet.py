"""The fleet in the warehouse (docs/messages.md, programs/README.md "The fleet"): a dispatcher and
two forklifts running the paper's Program 1, in one process on virtual time (golden runs), and
as three `profeta run` processes over Zenoh in lock-step on one virtual clock (R34), whose
dispatcher says what the one-process run's does, line for line.
"""

from __future__ import annotations

import functools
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


@functools.lru_cache(maxsize=None)
def _fleet(scenario: str) -> subprocess.CompletedProcess:
    """The fleet of one process on ``scenario`` (run once per scenario: several tests read it)."""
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
    from profeta_lang.agents.zenoh import zenoh_available

    if not zenoh_available():
        if os.environ.get("CI"):
            raise RuntimeError('CI must run the Zenoh tests: pip install ".[zenoh]"')
        pytest.skip("the zenoh extra is not installed")
    from test_zenoh import PRIVATE

    # One pallet, not the default five: in lock-step every round is a turn of each process (about
    # 2 ms here), and the default scenario's 61,000 rounds took two minutes; one pallet is the same
    # protocol (jobs offered, taken, delivered, robots parked) in a fraction of the rounds.
    here = _fleet("one_pallet")
    script = ROOT / "tests" / "data" / "zenoh" / "fleet.sh"
    command = ["sh", str(script), sys.executable]
    if PRIVATE:
        command = ["unshare", "-n", "sh", "-c", 'ip link set lo up && exec "$@"', "sh"] + command
    done = subprocess.run(command, capture_output=True, text=True, timeout=300, cwd=ROOT,
                          env=dict(os.environ, PROFETA_SCENARIO="one_pallet"))
    assert done.returncode == 0, done.stdout + done.stderr
    assert _summary(done.stdout) == _summary(here.stdout)
    # In lock-step on one clock (R34), the dispatcher's every line is the one-process run's.
    alone = [line.removeprefix("[dispatcher] ") for line in here.stdout.splitlines() if line.startswith("[dispatcher] ")]
    assert done.stdout.splitlines() == alone


# ---------------------------------------------------------------- one floor, two robots

if str(PROGRAMS) not in sys.path:
    sys.path.insert(0, str(PROGRAMS))
from warehouse.floor import Floor  # noqa: E402
from warehouse.geometry import distance  # noqa: E402
from warehouse.layout import NODES  # noqa: E402
from warehouse.objects import make_pallets  # noqa: E402
from warehouse.robot import MotionController, Pose  # noqa: E402
from warehouse.scenario import parse_scenario  # noqa: E402
from warehouse.world import World  # noqa: E402

_TWO = parse_scenario({"pallets": {"c2": "pallet-type-a", "c5": "pallet-type-b"},
                       "bring_to": {"pallet-type-a": "dep1", "pallet-type-b": "dep2"}}, "two")


def _robots(*poses: tuple[float, float, float]) -> list[World]:
    """Worlds of robots r1, r2, ... on one floor, standing at ``poses``."""
    import io

    floor = Floor(make_pallets(_TWO))
    worlds = []
    for i, (x, y, heading) in enumerate(poses, 1):
        w = World(_TWO, out=io.StringIO(), floor=floor)
        w.robot_name = w.prefix = f"r{i}"
        w.motion = MotionController(Pose(x, y, heading))
        worlds.append(w)
    return worlds


def _together(worlds: list[World], seconds: float) -> None:
    """Advance the worlds side by side, 0.1 s at a time (as a system's agents are)."""
    for _ in range(int(seconds * 10)):
        for w in worlds:
            w.advance(0.1)


def test_two_robots_head_on_in_the_aisle_block_each_other():
    # Without a reservation: r1 drives east along the aisle, r2 west, towards each other.
    r1, r2 = _robots((6.0, 22.0, 0.0), (24.0, 22.0, 180.0))
    r1.drive_straight("c8")
    r2.drive_straight("start")
    _together([r1, r2], 30.0)
    for me, other in ((r1, r2), (r2, r1)):
        log = me.out.getvalue()
        assert f"obstacle: forklift {other.robot_name}" in log
        assert f"safety field: holding" in log and f"short of {other.robot_name}" in log
        assert not me.motion.idle  # neither got through
    gap = distance(r1.motion.pose.point, r2.motion.pose.point)
    assert 1.4 < gap < 1.6  # each keeps its clearance to the other


def test_a_robot_behind_another_waits_and_follows():
    r1, r2 = _robots((9.0, 22.0, 0.0), (6.0, 22.0, 0.0))
    r2.drive_straight("c8")  # r2 catches up with r1, which stands still, then waits
    _together([r1, r2], 5.0)
    assert "short of r1" in r2.out.getvalue()
    r1.drive_straight("c8")
    _together([r1, r2], 40.0)
    assert r1.motion.idle and distance(r1.motion.pose.point, NODES["c8"]) < 0.05  # r1 got there
    # r2 followed it and holds its clearance behind it, at r1's own target
    assert not r2.motion.idle and 1.49 <= distance(r2.motion.pose.point, r1.motion.pose.point) <= 1.51


def test_robots_in_the_parking_yard_do_not_block_each_other():
    r1, r2 = _robots((3.0, 3.0, 90.0), (3.0, 3.0, 90.0))  # both at p, where a fleet starts
    r1.drive_straight("w2")
    _together([r1, r2], 20.0)
    assert r1.motion.idle and distance(r1.motion.pose.point, NODES["w2"]) < 0.05
    assert "short of" not in r1.out.getvalue()


def test_the_floor_shares_the_pallets():
    r1, r2 = _robots((6.0, 22.0, 0.0), (9.0, 22.0, 0.0))  # r2 at c2, facing east: its scanner sees c2's slot
    assert r1.pallets is r2.pallets
    r2.activate_scanner()
    assert r2.scan() is not None and r2.scan()[0] == "c2"
    r1.pallets[0].station = None  # r1 picked the pallet of c2
    assert r2.scan() is None


def test_in_one_process_the_reservation_keeps_the_forklifts_apart():
    out = _fleet("default")
    assert out.returncode == 0, out.stderr
    # They share one floor, and never meet on it.
    assert "obstacle: forklift" not in out.stdout and "short of r" not in out.stdout
    # The dispatcher's word: one holder at a time, each freeing the aisle (or leaving) before the next takes it.
    holder = None
    for line in out.stdout.splitlines():
        words = line.removeprefix("[dispatcher] ").split()
        if line.startswith("[dispatcher] ") and words[1:] == ["takes", "the", "aisle"]:
            assert holder is None, line
            holder = words[0]
        elif line.startswith("[dispatcher] ") and (words[1:] == ["leaves", "the", "aisle"] or words[1:3] == ["is", "done"]):
            if words[0] == holder:
                holder = None
        elif line.startswith("[dispatcher] forklift ") and line.endswith(" is done") and words[1] == holder:
            holder = None
    waits = [line for line in out.stdout.splitlines() if "waits for the aisle" in line]
    assert len(waits) >= 2  # both forklifts wanted the aisle while the other held it
    assert "[r2] " in out.stdout and "dijkstra_move_to(\"p\")" in out.stdout  # the one waiting went to the yard
