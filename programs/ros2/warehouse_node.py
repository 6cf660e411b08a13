"""The simulated warehouse as a ROS 2 node, in its own process: the forklift's world over topics.

    python programs/ros2/warehouse_node.py [--scenario NAME]

It serves the program's command stream (``/forklift/command``) in order,
each item at the program's time: ``poll`` polls the world's own Table 2
sensors and publishes what they report (topics in ``forklift_ros2.py``),
then the round's end marker on ``/forklift/round`` (``[round, readings sent]``); ``act`` runs a Table 3
action; ``stage`` notes the program's stage for the log. The world moves to
the program's time first, in its 10 ms substeps, as in-process. It waits for
the program's node before it starts; when the program reports (or raises an
alarm) it prints the warehouse summary and exits with its verdict (0: every
pallet delivered and the robot parked).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # programs/: the warehouse package

import warehouse  # noqa: E402
from warehouse import bindings as wb  # noqa: E402

from profeta_lang.core.clock import VirtualClock  # noqa: E402
from profeta_lang.core.entities import BeliefChange  # noqa: E402
from profeta_lang.core.ir import TriggerKind  # noqa: E402
from profeta_lang.ros2.node import NodeRuntime  # noqa: E402


class SimEngine:
    """What the world's sensors and actions ask of an engine: its clock, its stage, halt()."""

    def __init__(self) -> None:
        self.clock = VirtualClock()
        self.stage = None
        self.halted: int | None = None

    def halt(self, status: int = 0) -> None:
        self.halted = status


class Warehouse:
    """The node: publishers for Table 2, the command stream in, the tick loop."""

    def __init__(self):
        from geometry_msgs.msg import Point, Pose2D
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from std_msgs.msg import Empty, Int32, String, UInt64MultiArray

        self.msgs = {"Point": Point, "Pose2D": Pose2D, "Empty": Empty, "Int32": Int32, "String": String,
                     "UInt64MultiArray": UInt64MultiArray}
        self.engine = SimEngine()
        self.sensors = warehouse.sensors()
        for sensor in self.sensors:
            sensor._engine = self.engine
        self.runtime = NodeRuntime("warehouse")
        node = self.runtime.start()
        self.node = node
        reliable = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        types = {"pose": Pose2D, "pallet": Point, "pallet_type": String, "path_completed": Empty, "obstacle": Empty,
                 "bump": Empty, "lift": Int32}
        types["bring_to"] = String
        self.pubs = {name: node.create_publisher(cls, f"/forklift/{name}", reliable) for name, cls in types.items()}
        self.finished = threading.Event()
        self.served = 0
        self.round_pub = node.create_publisher(UInt64MultiArray, "/forklift/round", reliable)
        node.create_subscription(String, "/forklift/command", self._command, reliable)

    def _command(self, msg) -> None:
        self.served += 1
        try:
            self._serve(json.loads(msg.data))
        except Exception as exc:  # noqa: BLE001 - a bad item is told, the stream goes on
            print(f"warehouse: cannot serve {msg.data!r}: {exc}", file=sys.stderr)

    def wait_for_program(self, seconds: float = 30.0) -> bool:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if self.served:  # its commands came (the graph this node sees may lag behind what it hears)
                return True
            if self.node.count_subscribers("/forklift/round") and self.node.count_publishers("/forklift/command"):
                time.sleep(0.5)  # every topic matched by then
                return True
            time.sleep(0.05)
        return False

    # ------------------------------------------------------------ one tick

    def _apply(self, name: str, args: list) -> None:
        if name == "stage":
            self.engine.stage = args[0]
            return
        action = getattr(wb, name, None)
        if action is None or name not in wb.__all__:
            print(f"warehouse: unknown command {name}{tuple(args)}", file=sys.stderr)
            return
        step = action(*args)
        step._engine = self.engine
        try:
            step.execute()
        except Exception as exc:  # noqa: BLE001 - as in-process: the action fails, the run goes on
            print(f"warehouse: {name}{tuple(args)} failed: {exc}", file=sys.stderr)

    def _publish(self, result) -> int:
        """Publish what a sensor reported; how many messages that was."""
        if result is None:
            return 0
        items = result if isinstance(result, list) else (result,)
        for item in items:
            retract = isinstance(item, BeliefChange) and item.kind is TriggerKind.DEL
            belief = item.belief if isinstance(item, BeliefChange) else item
            self.pubs[belief.name].publish(self._message(belief, retract))
        return len(items)

    def _message(self, belief, retract: bool):
        m, a = self.msgs, belief.args
        if belief.name == "pose":
            return m["Pose2D"](x=float(a[0]), y=float(a[1]), theta=float(a[2]))
        if belief.name == "pallet":
            return m["Point"](x=float(a[0]), y=float(a[1]), z=0.0 if retract else 1.0)
        if belief.name == "lift":
            return m["Int32"](data=int(a[0]))
        if belief.name in ("pallet_type",):
            return m["String"](data=str(a[0]))
        if belief.name == "bring_to":
            return m["String"](data=f"{a[0]} {a[1]}")
        return m["Empty"]()

    def _serve(self, item: list) -> None:
        """One item of the program's stream, at the program's time (on the executor thread, in order)."""
        world = wb.current_world()
        if world.outcome is not None:
            return
        what, ns, *rest = item
        self.engine.clock.advance_to(ns / 1e9)
        if what == "poll":
            sent = sum(self._publish(sensor.sense()) for sensor in self.sensors)
            # The marker says how many readings the round sent: DDS keeps each topic's order, not the order
            # between topics, so the program waits for the marker and for as many readings.
            self.round_pub.publish(self.msgs["UInt64MultiArray"](data=[rest[0], sent]))
        elif what == "act":
            self._apply(rest[0], rest[1])
        elif what == "stage":
            self.engine.stage = rest[0]
        if world.outcome is not None:
            self.finished.set()

    def run(self, seconds: float = 600.0) -> int:
        """Serve the program until the run ends, the program's node goes away or is silent for ``seconds``."""
        world = wb.current_world()
        quiet = 0.0
        while not self.finished.wait(1.0):
            if not self.node.count_publishers("/forklift/command"):
                print("warehouse: the program's node is gone; stopping", file=sys.stderr)
                return 1
            quiet = 0.0 if self.served else quiet + 1.0
            self.served = 0
            if quiet >= seconds:
                print(f"warehouse: the program went quiet for {seconds:g} s; stopping", file=sys.stderr)
                return 1
        return world.outcome.exit_status


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", help="scenario name or file (default: $PROFETA_SCENARIO or default)")
    args = parser.parse_args(argv)
    if args.scenario:
        os.environ["PROFETA_SCENARIO"] = args.scenario
    node = Warehouse()
    try:
        if not node.wait_for_program():
            print("warehouse: no program came (start programs/ros2/forklift_agent.py)", file=sys.stderr)
            return 2
        return node.run()
    except KeyboardInterrupt:
        return 130
    finally:
        node.runtime.close()


if __name__ == "__main__":
    sys.exit(main())
