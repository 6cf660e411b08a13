# The paper's Fig. 2 plans, with a scripted pallet scanner.
from profeta_lang import *
from stubworld import activate_bumpers, forward_slow, rotate_to, stop_robot


class pallet(SingletonBelief):
    pass


class pick_new_pallet(Goal):
    pass


class drive_to(Goal):
    pass


class Scanner(Sensor):
    def __init__(self):
        self.polls = 0

    def sense(self):
        self.polls += 1
        return pallet(2.5, 0.4) if self.polls == 4 else None


PROFETA.start()
drive_to("T") >> [show_line("driving to", "T")]

pick_new_pallet() >> [ set_stage("area-scan") ]

stage("area-scan")

+start() >> [ drive_to("start") ]

#...
+pallet("X","Y") >> [ stop_robot(), set_stage("pick") ]

stage("pick")
+start() / pallet("X", "Y") >> [ rotate_to(90), forward_slow("X"), activate_bumpers(), halt() ]

PROFETA.add_sensor(Scanner())
PROFETA.achieve(pick_new_pallet())
PROFETA.run()
