"""The Python half of the forklift's ROS 2 bindings: converters, the lock-step sensor, Table 3's actions.

``forklift_ros2.pfa`` declares the topics (Table 2's beliefs, with the same
names as ``programs/warehouse``: ``pose``, ``pallet``, ...) and the command
stream; ``profeta check`` checks them. What a declaration cannot say is here:

* two converters: ``bring_to`` travels as ``"T D"`` on a ``std_msgs/String``,
  and a ``pallet`` with ``z == 0`` has gone out of sight (``-pallet``);
* ``forklift_sensors``, the lock-step sensor: the in-process world is polled
  at the start of every cycle (R01) at the engine's (virtual) time, and the
  same run gives the same log every time. To keep that over ROS 2, the
  program keeps its virtual clock (``ros2 node "forklift" lockstep``), and
  at each cycle this sensor asks the warehouse to poll at the program's time
  (``["poll", ns, id]`` on the command stream), waits for that round's end
  marker (``/forklift/round``: ``[id, readings sent]``) and for as many
  readings (DDS does not keep the order between topics: a reading may
  arrive after the marker), and returns them in Table 2's order;
* Table 3's actions, which go in the order the plans run them, stamped with
  the program's time, on one command stream, ``/forklift/command``
  (``std_msgs/String``, JSON): one topic keeps their order, which separate
  topics would not.

A robot that lives in real time needs none of this: plain ``ros2 topic``
lines hand the readings to the engine as they come (``docs/ros2.md``).
"""

from __future__ import annotations

import json
import threading

from profeta_lang.core.entities import Action, Belief, Sensor, SingletonBelief
from profeta_lang.core.trace import TraceKind
from profeta_lang.ros2 import RosBridge

_round = {"done": 0, "readings": 0}
_arrived = threading.Condition()


# The two beliefs the converters make, written here; their `ros2 topic` lines bind these classes.
class bring_to(Belief):
    """bring_to(T, D): pallets of type T belong to depot D."""


class pallet(SingletonBelief):
    """pallet(X, Y): a pallet in the side scanner's beam."""


def bring_to_of(msg):
    """``"T D"`` -> ``+bring_to(T, D)``."""
    return +bring_to(*msg.data.split(" ", 1))


def pallet_of(msg):
    """A pallet in the scanner's beam, or (``z == 0``) gone out of it."""
    return -pallet(msg.x, msg.y) if msg.z == 0 else +pallet(msg.x, msg.y)


def round_done(msg):
    """A round's end marker, ``[round, readings sent]``: the sensor waits for it (nothing for the engine)."""
    with _arrived:
        _round["done"], _round["readings"] = msg.data[0], msg.data[1]
        _arrived.notify_all()


def _send(engine, *item) -> None:
    RosBridge.of(engine).send("send_command", json.dumps([item[0], round(engine.clock.now() * 1e9), *item[1:]]))


class forklift_sensors(Sensor):
    """Table 2's sensors over ROS 2: one lock-step poll of the warehouse node per cycle."""

    def __init__(self) -> None:
        self.asked = 0

    def start(self) -> None:
        self.engine.add_observer(self._stage_changed)  # the warehouse's log shows stage changes, as in-process

    def _stage_changed(self, event) -> None:
        if event.kind is TraceKind.STAGE:
            _send(self.engine, "stage", event.data["new"])

    def sense(self):
        ros = RosBridge.of(self.engine)
        if not self.asked and not ros.wait_matched(("send_command", "round_end"), 30.0):
            raise TimeoutError("no warehouse node (start programs/ros2/warehouse_node.py)")
        self.asked += 1
        _send(self.engine, "poll", self.asked)
        with _arrived:
            if not _arrived.wait_for(lambda: _round["done"] >= self.asked, timeout=10.0):
                raise TimeoutError("the warehouse node did not answer a poll within 10 s (is it running?)")
            count = _round["readings"]
        if not ros.wait_held(count, 10.0):
            raise TimeoutError(f"the warehouse sent {count} readings in round {self.asked}; fewer arrived in 10 s")
        return ros.take()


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
    "bring_to", "pallet", "bring_to_of", "pallet_of", "round_done", "forklift_sensors",
    "dijkstra_move_to", "dijkstra_move_to_excluding", "move_to", "rotate_to", "forward_slow", "stop_robot",
    "activate_scanner", "stop_scanner", "identify_pallet_type", "activate_bumpers", "lift_up", "lift_down", "lift_stop",
    "alarm", "report_and_halt",
]
