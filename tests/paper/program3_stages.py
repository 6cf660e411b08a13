# Program 3's plans written with the stage abstraction (Program 1, stage "pick"):
# the same behaviour, so the same output as program3.py.
from profeta_lang import *
from stubworld import (WORLD, activate_bumpers, alarm, fork_sensors, forward_slow, identify_pallet_type,
                       lift_stop, lift_up, rotate_to, stop_robot)


class pallet(SingletonBelief):
    pass


class bump(Reactor):
    pass


class lift(Reactor):
    pass


class path_completed(Reactor):
    pass


PROFETA.start()

stage("pick")
+start() / pallet("X", "Y") >> [ rotate_to(90), forward_slow("X"),
                                   activate_bumpers() ]
+bump() >> [ stop_robot(), lift_up() ]
+lift("P") / (lambda : P >=50) >> [ lift_stop(), identify_pallet_type(),
                                      set_stage("to-depot") ]
+path_completed() >> [ alarm() ]

stage("to-depot")
+start() >> [ show_line("entered to-depot"), halt() ]

for s in fork_sensors(bump, lift):
    PROFETA.add_sensor(s)
PROFETA.assert_belief(pallet(1.2, 0.3))
PROFETA.engine.set_stage("pick")
PROFETA.run()
print("height", WORLD.height)
