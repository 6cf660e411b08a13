"""The world of programs/sim/rware_fleet.pfa: rware's multi-robot warehouse, bound with profeta_lang.sim.

rware (the multi-robot warehouse) is a Gymnasium env with a tuple of
observations and actions, one per robot; :class:`FleetEnv` gives it
PettingZoo's parallel form, the robots named ``r0``, ``r1``... as the
agents of ``profeta run r0=rware_fleet.pfa r1=rware_fleet.pfa rware_dispatcher.pfa``
are. Every agent of the process shares one warehouse (one clock, one
world). What a robot sees (:func:`observe_robot`): ``carrying(S)`` while
it carries shelf ``S``, ``+delivered(S)`` when the environment rewards it
for a requested shelf at a goal, ``+dropped()`` when it sets a shelf down.
What it commands: ``pick(S)``, ``deliver()``, ``put_back()``, each a
policy that plans a shortest route every step (a breadth-first search over
cells and headings) and ends with the load toggled; ``wait_here()``. The
dispatcher sees ``requested(S)`` for the shelves the environment requests.
"""

from __future__ import annotations

from collections import deque

from profeta_lang import Action, Belief, Reactor
from profeta_lang.sim import Sim, episode_over, need

__all__ = ["Robot", "Requests", "pick", "deliver", "put_back", "wait_here", "say", "fleet_report",
           "carrying", "delivered", "dropped", "requested", "episode_over"]

rware = need("rware")
import gymnasium  # noqa: E402 - after need(): the same extra

ROBOTS = 2
NOOP, FORWARD, LEFT, RIGHT, TOGGLE = 0, 1, 2, 3, 4
HEADINGS = ((0, -1), (1, 0), (0, 1), (-1, 0))  # up, right, down, left: rware's wrap order
_DIRS = {0: 0, 1: 2, 2: 3, 3: 1}  # rware's Direction value (UP, DOWN, LEFT, RIGHT) -> index in HEADINGS


class FleetEnv:
    """rware's warehouse in PettingZoo's parallel form: dicts keyed by ``r0``, ``r1``..."""

    def __init__(self, robots: int = ROBOTS) -> None:
        with_warnings_off = gymnasium.make(f"rware-tiny-{robots}ag-v2", disable_env_checker=True)
        self.env = with_warnings_off
        self.possible_agents = [f"r{i}" for i in range(robots)]
        self.agents = list(self.possible_agents)

    @property
    def unwrapped(self):
        return self.env.unwrapped

    def reset(self, seed=None, options=None):
        obs, info = self.env.reset(seed=seed)
        self.agents = list(self.possible_agents)
        return dict(zip(self.agents, obs)), {a: {} for a in self.agents}

    def step(self, actions):
        obs, rewards, done, truncated, info = self.env.step(tuple(actions[a] for a in self.possible_agents))
        names = self.possible_agents
        if done or truncated:
            self.agents = []
        return (dict(zip(names, obs)), dict(zip(names, rewards)), {a: bool(done) for a in names},
                {a: bool(truncated) for a in names}, {a: {} for a in names})

    def close(self):
        self.env.close()


def frame(env):
    """The warehouse as a picture: shelves grey (requested ones teal), goals dark, robots orange (red: loaded)."""
    import numpy as np

    w = env.unwrapped
    rows, cols = w.grid_size
    img = np.full((rows, cols, 3), 250, dtype=np.uint8)
    for gx, gy in w.goals:
        img[gy, gx] = (60, 60, 60)
    requested = {s.id for s in w.request_queue}
    for s in w.shelfs:
        img[s.y, s.x] = (0, 150, 150) if s.id in requested else (170, 170, 170)
    for a in w.agents:
        img[a.y, a.x] = (210, 40, 40) if a.carrying_shelf else (240, 150, 20)
    return np.kron(img, np.ones((16, 16, 1), dtype=np.uint8))


def _route(w, start, heading, goal_cells, loaded):
    """The first action of a shortest route from (start, heading) to any of ``goal_cells``.

    The other robots' cells count as walls (the route is planned again every
    step, so a robot waits or goes round one in its way).
    """
    rows, cols = w.grid_size
    shelves = w.grid[1]  # the shelf layer: a loaded robot cannot pass under another shelf
    robots = {(a.x, a.y) for a in w.agents} - {start}
    first = {(start, heading): None}
    todo = deque([(start, heading)])
    while todo:
        (x, y), h = state = todo.popleft()
        if (x, y) in goal_cells:
            return first[state] if first[state] is not None else NOOP
        dx, dy = HEADINGS[h]
        moves = [(FORWARD, ((x + dx, y + dy), h)), (LEFT, ((x, y), (h - 1) % 4)), (RIGHT, ((x, y), (h + 1) % 4))]
        for action, nxt in moves:
            (nx, ny), _ = nxt
            if not (0 <= nx < cols and 0 <= ny < rows) or nxt in first:
                continue
            if action == FORWARD and ((nx, ny) in robots or (loaded and shelves[ny, nx] and (nx, ny) not in goal_cells)):
                continue
            first[nxt] = first[state] if first[state] is not None else action
            todo.append(nxt)
    return NOOP


def _me(reading):
    return reading.env.unwrapped.agents[int(reading.agent[1:])]


def _drive_to(cells_of, loaded_after):
    """A policy: route to the cells ``cells_of(w, robot)`` names, then toggle the load once there."""

    def policy(reading):
        w, robot = reading.env.unwrapped, _me(reading)
        if bool(robot.carrying_shelf) == loaded_after:
            return NOOP  # done: picked up (or set down) already
        cells = cells_of(w, robot)
        here = (robot.x, robot.y)
        if here in cells:
            return TOGGLE
        return _route(w, here, _DIRS[robot.dir.value], cells, bool(robot.carrying_shelf))

    return policy


def _shelf_cell(shelf_id):
    return lambda w, robot: {(s.x, s.y) for s in w.shelfs if s.id == shelf_id}


def _free_shelf_cells(w, robot):
    taken = {(s.x, s.y) for s in w.shelfs if s is not robot.carrying_shelf}
    rows, cols = w.grid_size
    return {(x, y) for y in range(rows) for x in range(cols) if not w.highways[y, x] and (x, y) not in taken}


def _at_goal(w, robot):
    return set(map(tuple, w.goals))


class carrying(Belief):
    """``carrying(S)``: the robot carries shelf ``S``."""


class delivered(Reactor):
    """``+delivered(S)``: the environment rewarded this robot for shelf ``S`` at a goal."""


class dropped(Reactor):
    """``+dropped()``: the robot set its shelf down."""


class requested(Belief):
    """``requested(S)``: the environment requests shelf ``S`` at a goal."""


def observe_robot(reading):
    """A robot's view: what it carries, a delivery the environment rewarded, a shelf set down."""
    robot = _me(reading)
    shelf = robot.carrying_shelf
    out = [carrying(shelf.id)] if shelf is not None else []
    if reading.reward > 0 and shelf is not None:
        out.append(delivered(shelf.id))
    if shelf is None and robot.req_action is not None and robot.req_action.value == TOGGLE and reading.steps:
        out.append(dropped())
    return out


def observe_requests(reading):
    """The dispatcher's view: the shelves the environment requests now."""
    return [requested(s.id) for s in reading.env.unwrapped.request_queue]


sim = Sim(FleetEnv, seed=3, dt=0.5, noop=NOOP, hold=True, max_steps=300, frame=frame, render_every=1)
Robot = sim.sensor("Robot", observe_robot)
Requests = sim.sensor("Requests", observe_requests)


class pick(sim.Command):
    """``pick(S)``: drive under shelf ``S`` and lift it."""

    def command(self, shelf):
        return _drive_to(_shelf_cell(shelf), True)


class deliver(sim.Command):
    """``deliver()``: take the shelf to a goal cell (the environment rewards a requested one there)."""

    def command(self):
        def policy(reading):
            w, robot = reading.env.unwrapped, _me(reading)
            here = (robot.x, robot.y)
            goals = _at_goal(w, robot)
            return NOOP if here in goals else _route(w, here, _DIRS[robot.dir.value], goals, True)

        return policy


class put_back(sim.Command):
    """``put_back()``: set the shelf down in the nearest free shelf place."""

    def command(self):
        return _drive_to(_free_shelf_cells, False)


class wait_here(sim.Command):
    """``wait_here()``: stand still."""

    def command(self):
        return NOOP


class say(Action):
    """``say(Text)``: one line of the log, with the time and the agent."""

    def execute(self):
        print(f"[{self.engine.clock.now():6.1f}] {self[0]}")  # (a system names the agent before the line)


class fleet_report(Action):
    """``fleet_report(N)``: the deliveries the dispatcher counted, beside the environment's own reward."""

    def execute(self):
        world = sim.world_for(self.engine)
        reward = sum(world.total_reward.values())
        print(f"---- fleet summary ----\nsteps: {world.steps}  time: {world.time:.1f} s  deliveries: {self[0]}  "
              f"environment reward: {reward:g}  " + ("(they agree)" if reward == self[0] else "(they DISAGREE)"))
