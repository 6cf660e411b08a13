"""A tiny stand-in for a robot's motion layer, driven by polls: for the paper-example tests."""

from profeta_lang import Action, AsyncAction, Sensor


class World:
    def __init__(self):
        self.reset()

    def reset(self):
        self.moving = None  # target being driven to
        self.remaining = 0  # polls left before arrival
        self.elapsed = 0  # polls since the move started
        self.position = "p"
        self.coords = {"p": (0.0, 0.0), "start": (1.0, 5.0), "c8": (9.0, 5.0), "x": (5.0, 2.0)}
        self.obstacles = {}  # target -> poll (since move start) when a person appears
        self.forward_bump = None  # polls until the fork bumpers touch
        self.lift = None  # +20 per poll while lifting
        self.height = 0
        self.arm = None  # polls until the arm is in place


WORLD = World()


class Stub(Action):
    """Prints the call (with the time, on a virtual clock) and lets the world react."""

    def execute(self):
        call = f"{self.name}({', '.join(repr(a) for a in self.args)})"
        if self.engine.clock.virtual:  # simulated time is deterministic: show it
            call = f"t={self.engine.clock.now():6.2f} {call}"
        print(call, flush=True)
        self.act()

    def act(self):
        pass


class dijkstra_move_to(Stub):
    def act(self):
        WORLD.moving, WORLD.remaining, WORLD.elapsed = self[0], 4, 0


class dijkstra_move_to_excluding(Stub):
    def act(self):
        WORLD.moving, WORLD.remaining, WORLD.elapsed = self[0], 6, 0


class move_to(Stub):
    def act(self):
        WORLD.moving, WORLD.remaining, WORLD.elapsed = self[0], 3, 0


class stop_robot(Stub):
    def act(self):
        WORLD.moving = None
        WORLD.forward_bump = None


class rotate_to(Stub):
    pass


class forward_slow(Stub):
    def act(self):
        WORLD.forward_bump = 2


class activate_bumpers(Stub):
    pass


class activate_scanner(Stub):
    pass


class stop_scanner(Stub):
    pass


class lift_up(Stub):
    def act(self):
        WORLD.lift = 20


class lift_stop(Stub):
    def act(self):
        WORLD.lift = None


class identify_pallet_type(Stub):
    pass


class alarm(Stub):
    pass


class drive_robot_to(AsyncAction, Stub):
    def act(self):
        WORLD.moving, WORLD.remaining, WORLD.elapsed = "x", 3, 0


class move_arm_to(AsyncAction, Stub):
    def act(self):
        WORLD.arm = 5


def path_sensor(path_completed):
    class PathSensor(Sensor):
        def sense(self):
            if WORLD.moving is None:
                return None
            WORLD.elapsed += 1
            WORLD.remaining -= 1
            if WORLD.remaining <= 0:
                WORLD.position, WORLD.moving = WORLD.moving, None
                return path_completed()
            return None

    return PathSensor()


def obstacle_sensor(obstacle):
    class ObstacleScanner(Sensor):
        def sense(self):
            if WORLD.moving is not None and WORLD.obstacles.get(WORLD.moving) == WORLD.elapsed:
                del WORLD.obstacles[WORLD.moving]
                return obstacle()
            return None

    return ObstacleScanner()


def pose_sensor(pose):
    class PoseSensor(Sensor):
        def sense(self):
            x, y = WORLD.coords.get(WORLD.position, (0.0, 0.0))
            return pose(x, y, 0)

    return PoseSensor()


def fork_sensors(bump, lift):
    class ForkBumpers(Sensor):
        def sense(self):
            if WORLD.forward_bump is None:
                return None
            WORLD.forward_bump -= 1
            if WORLD.forward_bump == 0:
                WORLD.forward_bump = None
                return bump()
            return None

    class LiftSensor(Sensor):
        def sense(self):
            if WORLD.lift is None:
                return None
            WORLD.height += WORLD.lift
            return lift(WORLD.height)

    return [ForkBumpers(), LiftSensor()]


def arm_sensor(arm_position_reached):
    class ArmSensor(Sensor):
        def sense(self):
            if WORLD.arm is None:
                return None
            WORLD.arm -= 1
            if WORLD.arm == 0:
                WORLD.arm = None
                return arm_position_reached()
            return None

    return ArmSensor()
