"""The tutorial's robot module: an action, a reactor and a sensor."""

from profeta_lang import Action, Reactor, Sensor


class beep(Action):
    def execute(self):
        print("beep", self[0])


class button(Reactor):
    pass


class ButtonSensor(Sensor):
    def __init__(self):
        self.presses = 3

    def sense(self):
        if self.presses:
            self.presses -= 1
            return +button()
        return None
