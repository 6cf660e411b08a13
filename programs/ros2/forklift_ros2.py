"""The forklift's Table 2 beliefs and Table 3 actions, bound to the warehouse node's ROS 2 topics.

The same names as ``programs/warehouse`` (``pose``, ``pallet``, ...,
``dijkstra_move_to``, ...), so that Program 1's plans run unchanged against
the simulation in its own process (``warehouse_node.py``):

| topic | type | belief |
|---|---|---|
| `/forklift/bring_to` | `std_msgs/String` `"T D"` | belief `bring_to(T, D)` |
| `/forklift/path_completed`, `/obstacle`, `/bump` | `std_msgs/Empty` | reactors `path_completed()`, `obstacle()`, `bump()` |
| `/forklift/pose` | `geometry_msgs/Pose2D` | singleton `pose(X, Y, Theta)` |
| `/forklift/pallet` | `geometry_msgs/Point` | singleton `pallet(X, Y)`; `z == 0` retracts it (out of sight) |
| `/forklift/pallet_type` | `std_msgs/String` | singleton `pallet_type(P)` |
| `/forklift/lift` | `std_msgs/Int32` | reactor `lift(L)` |

Table 3's actions go, in the order the plans run them, on one command
stream, ``/forklift/command`` (``std_msgs/String``, JSON): one topic keeps
their order, which separate topics would not.

**Lock-step.** The in-process world is polled at the start of every cycle
(R01) at the engine's (virtual) time, and the same run gives the same log
every time. To keep that over ROS 2, the program keeps its virtual clock
and the ``forklift_sensors`` sensor stands for Table 2's eight: at each
cycle it asks the warehouse to poll at the program's time (``["poll", id,
ns]`` on the command stream), waits for the round's end marker
(``/forklift/round``), and returns what the topics brought in that round,
in Table 2's order, as the in-process sensors would have. Commands carry
the program's time too. A robot that lives in real time uses the bridge's
ordinary topic -> belief path instead (``docs/ros2.md``).
"""

from __future__ import annotations

import json
import threading

from profeta_lang.entities import Action, Belief, Reactor, Sensor, SingletonBelief
from profeta_lang.ros2 import RosBridge
from profeta_lang.trace import TraceKind

ros = RosBridge("forklift", virtual_time=True)


# Table 2's beliefs, written here so that `profeta check` (which runs no code) sees them; the topics below bind them.
class bring_to(Belief):
    """bring_to(T, D): pallets of type T belong to depot D."""


class path_completed(Reactor):
    """path_completed(): the queued motion is done."""


class obstacle(Reactor):
    """obstacle(): a person ahead while driving."""


class bump(Reactor):
    """bump(): the activated fork bumpers were pressed."""


class pose(SingletonBelief):
    """pose(X, Y, Theta): where the robot is."""


class pallet(SingletonBelief):
    """pallet(X, Y): a pallet in the side scanner's beam."""


class pallet_type(SingletonBelief):
    """pallet_type(P): the type of the pallet on the forks."""


class lift(Reactor):
    """lift(L): the lift reached a new whole cm."""

# The order of Table 2's sensors in programs/forklift.pfa: a round's readings are handed over in it.
ORDER = ("bring_to", "path_completed", "pose", "pallet", "pallet_type", "obstacle", "bump", "lift")
_round = {"done": 0, "readings": []}
_arrived = threading.Condition()


def _reading(name: str, make):
    """A topic's converter: keep the reading for the running round (forklift_sensors returns it)."""
    def convert(msg):
        with _arrived:
            _round["readings"].append((ORDER.index(name), make(msg)))
        return None
    return convert


def _round_done(msg):
    with _arrived:
        _round["done"] = msg.data
        _arrived.notify_all()


_RELIABLE = {"depth": 1000}
ros.topic("/forklift/bring_to", "std_msgs/msg/String", bring_to, qos=_RELIABLE,
          convert=_reading("bring_to", lambda m: +bring_to(*m.data.split(" ", 1))))
for _cls in (path_completed, obstacle, bump):
    ros.topic(f"/forklift/{_cls.name}", "std_msgs/msg/Empty", _cls, fields=(), qos=_RELIABLE,
              convert=_reading(_cls.name, lambda m, c=_cls: +c()))
ros.topic("/forklift/pose", "geometry_msgs/msg/Pose2D", pose, qos=_RELIABLE,
          convert=_reading("pose", lambda m: +pose(m.x, m.y, m.theta)))
ros.topic("/forklift/pallet", "geometry_msgs/msg/Point", pallet, qos=_RELIABLE,
          convert=_reading("pallet", lambda m: -pallet(m.x, m.y) if m.z == 0 else +pallet(m.x, m.y)))
ros.topic("/forklift/pallet_type", "std_msgs/msg/String", pallet_type, fields="data", qos=_RELIABLE,
          convert=_reading("pallet_type", lambda m: +pallet_type(m.data)))
ros.topic("/forklift/lift", "std_msgs/msg/Int32", lift, fields="data", qos=_RELIABLE,
          convert=_reading("lift", lambda m: +lift(m.data)))
ros.topic("/forklift/round", "std_msgs/msg/UInt64", "warehouse_round", kind="reactor", fields="data",
          qos=_RELIABLE, convert=lambda m: _round_done(m))
ros.publisher("/forklift/command", "std_msgs/msg/String", "send_command", fields="data", qos=_RELIABLE)


def _send(engine, *item) -> None:
    ros.send("send_command", json.dumps([item[0], round(engine.clock.now() * 1e9), *item[1:]]))


class forklift_sensors(Sensor):
    """Table 2's sensors over ROS 2: one lock-step poll of the warehouse node per cycle."""

    def __init__(self) -> None:
        self.asked = 0

    def start(self) -> None:
        ros.attach(self.engine)
        self.engine.add_observer(self._stage_changed)  # the warehouse's log shows stage changes, as in-process

    def stop(self) -> None:
        ros.detach(self.engine)

    def _stage_changed(self, event) -> None:
        if event.kind is TraceKind.STAGE:
            _send(self.engine, "stage", event.data["new"])

    def sense(self):
        if not self.asked and not ros.wait_matched(("send_command", "warehouse_round"), 30.0):
            raise TimeoutError("no warehouse node (start programs/ros2/warehouse_node.py)")
        self.asked += 1
        _send(self.engine, "poll", self.asked)
        with _arrived:
            if not _arrived.wait_for(lambda: _round["done"] >= self.asked, timeout=10.0):
                raise TimeoutError("the warehouse node did not answer a poll within 10 s (is it running?)")
            readings, _round["readings"] = _round["readings"], []
        return [change for _, change in sorted(readings, key=lambda r: r[0])]  # sorted() keeps a topic's order


class _Command(Action):
    """A Table 3 action: sent to the warehouse node on the command stream, at the program's time."""

    def execute(self) -> None:
        _send(self.engine, "act", self.name, list(self.args))


class report_and_halt(_Command):
    """End the run: the warehouse prints the summary and exits with the verdict; the program halts."""

    def execute(self) -> None:
        super().execute()
        self.engine.halt()


class alarm(report_and_halt):
    """The program gave up: the warehouse stops the robot and ends the run as failed."""


class dijkstra_move_to(_Command):
    """dijkstra_move_to(T): drive to node T along the shortest route."""


class dijkstra_move_to_excluding(_Command):
    """dijkstra_move_to_excluding(T, X, Y): the same, avoiding the node nearest (X, Y)."""


class move_to(_Command):
    """move_to(T): straight to node T."""


class rotate_to(_Command):
    """rotate_to(A): turn to heading A."""


class forward_slow(_Command):
    """forward_slow(D): D metres at slow speed."""


class stop_robot(_Command):
    """stop_robot(): halt, dropping the queued motion."""


class activate_scanner(_Command):
    """activate_scanner(): the side pallet scanner on."""


class stop_scanner(_Command):
    """stop_scanner(): the side pallet scanner off."""


class identify_pallet_type(_Command):
    """identify_pallet_type(): read the tag of the pallet on the forks."""


class activate_bumpers(_Command):
    """activate_bumpers(): the fork bumpers' sensor on."""


class lift_up(_Command):
    """lift_up(): start the lift going up."""


class lift_down(_Command):
    """lift_down(): start the lift going down."""


class lift_stop(_Command):
    """lift_stop(): stop the lift."""


__all__ = [
    "bring_to", "path_completed", "obstacle", "bump", "pose", "pallet", "pallet_type", "lift", "forklift_sensors",
    "dijkstra_move_to", "dijkstra_move_to_excluding", "move_to", "rotate_to", "forward_slow", "stop_robot",
    "activate_scanner", "stop_scanner", "identify_pallet_type", "activate_bumpers", "lift_up", "lift_down", "lift_stop",
    "alarm", "report_and_halt",
]
