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

from profeta_lang.entities import Action, Sensor
from profeta_lang.ros2 import RosBridge
from profeta_lang.trace import TraceKind

ros = RosBridge("forklift", virtual_time=True)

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
ros.topic("/forklift/bring_to", "std_msgs/msg/String", "bring_to", kind="belief", qos=_RELIABLE,
          convert=_reading("bring_to", lambda m: +bring_to(*m.data.split(" ", 1))))
for _name in ("path_completed", "obstacle", "bump"):
    ros.topic(f"/forklift/{_name}", "std_msgs/msg/Empty", _name, kind="reactor", fields=(), qos=_RELIABLE,
              convert=_reading(_name, lambda m, n=_name: +ros.classes()[n]()))
ros.topic("/forklift/pose", "geometry_msgs/msg/Pose2D", "pose", kind="singleton", qos=_RELIABLE,
          convert=_reading("pose", lambda m: +pose(m.x, m.y, m.theta)))
ros.topic("/forklift/pallet", "geometry_msgs/msg/Point", "pallet", kind="singleton", qos=_RELIABLE,
          convert=_reading("pallet", lambda m: -pallet(m.x, m.y) if m.z == 0 else +pallet(m.x, m.y)))
ros.topic("/forklift/pallet_type", "std_msgs/msg/String", "pallet_type", kind="singleton", fields="data",
          qos=_RELIABLE, convert=_reading("pallet_type", lambda m: +pallet_type(m.data)))
ros.topic("/forklift/lift", "std_msgs/msg/Int32", "lift", kind="reactor", fields="data", qos=_RELIABLE,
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


_ACTIONS = ("dijkstra_move_to", "dijkstra_move_to_excluding", "move_to", "rotate_to", "forward_slow", "stop_robot",
            "activate_scanner", "stop_scanner", "identify_pallet_type", "activate_bumpers", "lift_up", "lift_down",
            "lift_stop")
for _name in _ACTIONS:
    globals()[_name] = type(_name, (_Command,), {"__doc__": f"{_name}(...): sent to the warehouse node"})

_beliefs = {n: c for n, c in ros.classes().items() if n in ORDER}
globals().update(_beliefs)
__all__ = [*_beliefs, *_ACTIONS, "report_and_halt", "alarm", "forklift_sensors"]
