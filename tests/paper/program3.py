# The paper's Program 3: the "pick" stage written without stages, with a belief in_stage().
from profeta_lang import *
from stubworld import (WORLD, activate_bumpers, alarm, fork_sensors, forward_slow, identify_pallet_type,
                       lift_stop, lift_up, rotate_to, stop_robot)


class in_stage(SingletonBelief):
    pass


class pallet(SingletonBelief):
    pass


class bump(Reactor):
    pass


class lift(Reactor):
    pass


class path_completed(Reactor):
    pass


PROFETA.start()

+start() / (in_stage("pick") & pallet("X", "Y")) >> [rotate_to(90),
                                                      forward_slow("X"),
                                                      activate_bumpers() ]
+bump() / in_stage("pick") >> [ stop_robot(), lift_up() ]
+lift("P") / (in_stage("pick") & (lambda : P >=50)) >> [ lift_stop(),
                                                           identify_pallet_type(),
                                                           +in_stage("to-depot"),
                                                           +start() ]
+path_completed() / in_stage("pick") >> [ alarm() ]
+start() / in_stage("to-depot") >> [ show_line("entered to-depot"), halt() ]

for s in fork_sensors(bump, lift):
    PROFETA.add_sensor(s)
PROFETA.assert_belief(in_stage("pick"))
PROFETA.assert_belief(pallet(1.2, 0.3))
PROFETA.assert_belief(start())
PROFETA.run()
print("height", WORLD.height)
