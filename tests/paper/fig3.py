# The structure of the paper's Fig. 3, parts A-H, with concrete entities.
# ----- PART A: imports
from profeta_lang import *


# ----- PART B: beliefs and goals
class belief1(Belief):
    pass


class belief2(Belief):
    pass


class goal1(Goal):
    pass


# ----- PART C: user-defined actions
class action_a(Action):
    def execute(self):
        show_line_args = ("action_a", self[0], self[1])
        print(*show_line_args)


# ----- PART D: sensors
class sensor_x(Sensor):
    def __init__(self):
        self.readings = [None, None, +belief1(200, 7), None]

    def sense(self):
        return self.readings.pop(0) if self.readings else None


# ----- PART E: the engine
PROFETA.start()

# ----- PART F: plans
+belief1("X", "Y") / belief2("X") >> [action_a("X", "Y"), goal1()]
goal1() / belief2("X") >> [-belief2("X")]
-belief2("X") >> [show_line("belief2 retracted:", "X"), halt()]

# ----- PART G: sensors and initial beliefs
PROFETA.add_sensor(sensor_x())
PROFETA.assert_belief(belief2(200))
PROFETA.assert_belief(belief2(300))

# ----- PART H: run
PROFETA.run()
print("kb:", sorted(str(b) for b in PROFETA.kb()))
