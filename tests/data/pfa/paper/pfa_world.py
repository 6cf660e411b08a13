"""A tiny world for the .pfa tests: actions that log, beliefs a module supplies, a sensor."""

from profeta_lang import Action, Goal, Reactor, Sensor, SingletonBelief

LOG: list = []


class _Logged(Action):
    def execute(self):
        LOG.append((type(self).__name__,) + tuple(self.args))
        print(type(self).__name__, *self.args)


class move_to(_Logged):
    pass


class dijkstra_move_to(_Logged):
    pass


class dijkstra_move_to_excluding(_Logged):
    pass


class stop_robot(_Logged):
    pass


class activate_scanner(_Logged):
    pass


class stop_scanner(_Logged):
    pass


class rotate_to(_Logged):
    pass


class forward_slow(_Logged):
    pass


class activate_bumpers(_Logged):
    pass


class lift_up(_Logged):
    pass


class lift_stop(_Logged):
    pass


class lift_down(_Logged):
    pass


class identify_pallet_type(_Logged):
    pass


class alarm(_Logged):
    pass


class drive_robot_to(_Logged):
    pass


class move_arm_to(_Logged):
    pass


class action_a(_Logged):
    pass


class path_completed(Reactor):
    pass


class obstacle(Reactor):
    pass


class pose(SingletonBelief):
    pass


class wander(Goal):
    pass


class PoseSensor(Sensor):
    """Asserts ``pose`` once; the belief class may be the module's or one the .pfa file passes."""

    def __init__(self, belief=pose, x=1, y=2):
        self.belief = belief
        self.value = (x, y, 0)
        self.done = False

    def sense(self):
        if self.done:
            return None
        self.done = True
        return +self.belief(*self.value)


class TickSensor(Sensor):
    """Asserts the reactor the .pfa file passes, ``times`` times, one per poll."""

    def __init__(self, reactor, times=3):
        self.reactor = reactor
        self.times = times

    def sense(self):
        if self.times <= 0:
            return None
        self.times -= 1
        return +self.reactor(self.times)
