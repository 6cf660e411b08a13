"""A motion layer for nav_demo.pfa: one obstacle, then the path completes."""

from profeta_lang import Action, Reactor, Sensor

EVENTS: list = []


class path_completed(Reactor):
    pass


class obstacle(Reactor):
    pass


class move_to(Action):
    def execute(self):
        print("move_to", self[0])
        EVENTS.append("move")


class stop_robot(Action):
    def execute(self):
        print("stop")


class MotionSensor(Sensor):
    def __init__(self):
        self.moves_seen = 0

    def sense(self):
        if len(EVENTS) > self.moves_seen:
            self.moves_seen = len(EVENTS)
            return +obstacle() if self.moves_seen == 1 else +path_completed()
        return None
