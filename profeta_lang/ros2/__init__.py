"""ROS 2 for PROFETA programs: topics as beliefs, actions that publish, call services and send goals.

Needs the ``ros2`` extra (``pip install "profeta_lang[ros2]"``); the rest of
the framework does not. See ``docs/ros2.md``. A bridge: it gives the engine
actions and sensors and knows no plan language. May import:
:mod:`profeta_lang.core` and rclpy (the only package that may).
"""

from .bridge import RosAction, RosBridge
from .clock import SimClock
from .errors import Ros2DeclarationError
from .liveness import ros2_lost
from .qos import PRESETS as QOS_PRESETS

__all__ = ["RosBridge", "RosAction", "SimClock", "Ros2DeclarationError", "QOS_PRESETS", "ros2_lost"]
