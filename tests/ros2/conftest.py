"""ROS 2 tests: discovery kept on this machine, a private DDS domain, real nodes.

Skipped when rclpy is missing, except in CI (CI=true), where a missing
extra is a failure. ``.ci/run`` runs the suite inside a private network
namespace (``unshare -n``) where the machine allows it; here, in every
case, discovery is limited to localhost and static peers are empty.
"""

from __future__ import annotations

import os
import random
import pytest

try:
    import rclpy  # noqa: F401

    HAVE_ROS = True
except ImportError:
    HAVE_ROS = False

if not HAVE_ROS:
    if os.environ.get("CI", "").lower() == "true":
        raise RuntimeError('CI: the ROS 2 tests need the ros2 extra (pip install ".[ros2]")')
    collect_ignore_glob = ["test_*.py"]

# Before any node exists: nothing may leave the machine, and other runs on it do not hear us.
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
os.environ["ROS_STATIC_PEERS"] = ""
os.environ.pop("RMW_IMPLEMENTATION", None)
os.environ.setdefault("ROS_DOMAIN_ID", str(random.Random(os.getpid()).randint(1, 100)))


@pytest.fixture
def peer():
    """A second node in this process, on its own context: the fake robot."""
    from profeta_lang.ros2.node import NodeRuntime

    runtime = NodeRuntime(f"fake_robot_{os.getpid()}", threads=4)
    runtime.start()
    yield runtime.node
    runtime.close()


@pytest.fixture
def topic_prefix(request):
    """Topic names of one test, so that tests never hear each other."""
    return "/t_" + request.node.name.replace("[", "_").replace("]", "").replace("-", "_")[:40]
