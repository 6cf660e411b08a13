# Program 1's parameterised plan group drive_and_avoid(), instantiated several times,
# with a stub motion layer and scripted obstacles (one on a Dijkstra drive, one on a straight one).
from profeta_lang import *
from stubworld import (WORLD, activate_scanner, dijkstra_move_to, dijkstra_move_to_excluding, move_to,
                       obstacle_sensor, path_sensor, pose_sensor, stop_robot, stop_scanner)


class moving_to(SingletonBelief):
    pass


class pose(SingletonBelief):
    pass


class path_completed(Reactor):
    pass


class obstacle(Reactor):
    pass


class drive_to(Goal):
    pass


class pick_new_pallet(Goal):
    pass


def drive_and_avoid(move_command, target, next_actions):
    drive_to(target) >> [ move_command(target), +moving_to(target) ]
    +path_completed() / moving_to(target) >> next_actions
    if move_command == dijkstra_move_to:
        +obstacle() / (moving_to(target) & pose("X", "Y", "_") ) >> \
              [ stop_robot(),
               dijkstra_move_to_excluding(target, "X", "Y") ]
    if move_command == move_to:
        +obstacle() / moving_to(target) >> [ stop_robot(), wait_seconds(30),
                                                drive_to(target) ]


PROFETA.start(VirtualClock())

pick_new_pallet() >> [ set_stage("area-scan") ]

stage("area-scan")
+start() >> [ drive_to("start") ]
drive_and_avoid(dijkstra_move_to, "start", [activate_scanner(),drive_to("c8")] )
drive_and_avoid(move_to, "c8", [stop_scanner(),set_stage("to-parking")] )

stage("to-parking")
+start() >> [ drive_to("p") ]
drive_and_avoid(dijkstra_move_to, "p", [ show_line("parked at", "p"), halt() ])

PROFETA.add_sensor(path_sensor(path_completed))
PROFETA.add_sensor(obstacle_sensor(obstacle))
PROFETA.add_sensor(pose_sensor(pose))
WORLD.obstacles = {"start": 2, "c8": 1}
PROFETA.achieve(pick_new_pallet())
PROFETA.run()
print("plans:", len(PROFETA.engine.plans), "stages:", PROFETA.engine.stages())
