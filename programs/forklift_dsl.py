"""The forklift of the PROFETA paper (section 6, Program 1), in the Python DSL.

Run it from the repository root::

    python programs/forklift_dsl.py                       # the default scenario
    python programs/forklift_dsl.py --scenario one_pallet
    python programs/forklift_dsl.py --svg run.svg         # draw the run
    python programs/forklift_dsl.py --real-time           # at wall-clock speed

The plans are the paper's, with the fixes a program that really runs needs
(each marked "fix:" below). The log is the warehouse's; the exit status is
0 when every pallet is at its depot and the robot is parked.
"""

from __future__ import annotations

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from profeta_lang import *  # noqa: E402,F403
from warehouse import *  # noqa: E402,F403
from warehouse import World, load_scenario  # noqa: E402


# ... beliefs, actions, goals and sensor definition (Table 2 and 3 come from warehouse)
class moving_to(SingletonBelief):
    pass


class drive_to(Goal):
    pass


class pick_new_pallet(Goal):
    pass


def drive_and_avoid(move_command, target, next_actions):
    drive_to(target) >> [move_command(target), +moving_to(target)]
    +path_completed() / moving_to(target) >> next_actions
    if move_command == dijkstra_move_to:
        +obstacle() / (moving_to(target) & pose("X", "Y", "_")) >> [
            stop_robot(),
            dijkstra_move_to_excluding(target, "X", "Y"),
        ]
    if move_command == move_to:
        +obstacle() / moving_to(target) >> [stop_robot(), wait_seconds(30), drive_to(target)]


def main(argv: list[str] | None = None, world: World | None = None) -> int:
    """Run Program 1; ``world`` replaces the one the options would make (tests). Returns the exit status."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", help="scenario name or file (default: $PROFETA_SCENARIO or 'default')")
    ap.add_argument("--svg", metavar="FILE", help="write a picture of the run to FILE")
    ap.add_argument("--real-time", action="store_true", help="run at wall-clock speed (same log)")
    opts = ap.parse_args(argv)
    if world is None:
        world = World(load_scenario(opts.scenario), real_time=opts.real_time, svg_path=opts.svg)
    set_world(world)

    PROFETA.start(VirtualClock())

    pick_new_pallet() >> [set_stage("area-scan")]

    stage("area-scan")
    +start() >> [drive_to("start")]
    drive_and_avoid(dijkstra_move_to, "start", [activate_scanner(), drive_to("c8")])
    drive_and_avoid(move_to, "c8", [stop_scanner(), set_stage("to-parking")])
    # the paper binds "X", "Y" here and "Y" below without using them: "_" says so
    +pallet("_", "_") >> [stop_robot(), set_stage("pick")]

    stage("pick")
    +start() / pallet("X", "_") >> [rotate_to(90), forward_slow("X"), activate_bumpers()]
    +bump() >> [stop_robot(), lift_up()]
    +lift("P") / (lambda: P >= 50) >> [lift_stop(), identify_pallet_type(), set_stage("to-depot")]  # noqa: F821
    +path_completed() >> [alarm()]

    stage("to-depot")
    +start() / (pallet_type("T") & bring_to("T", "D")) >> [drive_to("D")]
    +start() >> [alarm()]
    # fix: the paper writes drive_and_avoid(dijkstra_move_to, "X", ...); "X" would
    # clash with pose("X", "Y", "_") in the obstacle plan, so the target is "D".
    drive_and_avoid(dijkstra_move_to, "D", [lift_down()])
    +lift("P") / (lambda: P <= 5) >> [lift_stop(), forward_slow(-2), set_stage("area-scan")]  # noqa: F821

    stage("to-parking")
    +start() >> [drive_to("p")]
    # fix: the paper's next_actions are [ ]; the run ends with a report instead.
    drive_and_avoid(dijkstra_move_to, "p", [report_and_halt()])

    stage(None)
    for s in sensors():  # DepotMap (the bring_to map), then the sensors of Table 2
        PROFETA.add_sensor(s)
    PROFETA.achieve(pick_new_pallet())
    PROFETA.run()
    return exit_status()


if __name__ == "__main__":
    sys.exit(main())
