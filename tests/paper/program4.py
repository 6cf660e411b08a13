# The paper's Program 4: asynchronous actions start two movements; sensors report each end.
from profeta_lang import *
from stubworld import arm_sensor, drive_robot_to, move_arm_to, path_sensor


class path_completed(Reactor):
    pass


class arm_position_reached(Reactor):
    pass


class done(Belief):
    pass


class fetch(Goal):
    pass


PROFETA.start(VirtualClock())
fetch("X", "Y", "X1", "Y1", "Z1") >> [ drive_robot_to("X", "Y"), move_arm_to("X1","Y1","Z1"),
                                        show_line("both movements started") ]
# These two actions trigger two movements that are executed,
# in parallel, by the underlying levels or daughter boards
+path_completed() >> [ show_line("path completed"), +done("path") ] # do other things after path
+arm_position_reached() >> [ show_line("arm in position"), +done("arm") ] # do other things after arm movement
+done("_") / (done("path") & done("arm")) >> [ show_line("all done"), halt() ]
+done("W") >> [ ]

PROFETA.add_sensor(path_sensor(path_completed))
PROFETA.add_sensor(arm_sensor(arm_position_reached))
PROFETA.achieve(fetch(5, 2, 0.3, 0.1, 0.8))
PROFETA.run()
