"""What the two checks of ROS 2 declarations share: whether ROS 2 is installed, and did-you-mean hints.

The ``ros2`` lines of a ``.pfa`` file (:mod:`profeta_lang.pfa.compile.ros2lines`)
and the literal ``RosBridge`` declarations of a Python bindings module
(:mod:`.ros2static`) both ask whether rclpy is there (looked up, not
imported) and add a hint to an unknown type, field path or QoS preset.
"""

from __future__ import annotations

import difflib
import importlib
import importlib.util
from typing import Any

__all__ = ["field_hint", "qos_hint", "type_hint"]


def _ros_missing() -> bool:
    """True when rclpy cannot be found (looked up, not imported)."""
    try:
        return importlib.util.find_spec("rclpy") is None
    except (ImportError, ValueError):
        return True


def qos_hint(value: Any) -> str | None:
    """``did you mean`` for a QoS preset the bridge does not know."""
    # deferred: profeta_lang.ros2 takes ~2.5 ms to import, and only ROS 2 declarations need it
    from ...ros2.qos import PRESETS

    close = difflib.get_close_matches(str(value), list(PRESETS), n=1)
    return f"did you mean `{close[0]}`?" if close else None


def field_hint(path: str, cls: type) -> str | None:
    """``did you mean`` for a field path that is not in the message ``cls``."""
    # deferred: profeta_lang.ros2 takes ~2.5 ms to import, and only ROS 2 declarations need it
    from ...ros2 import messages

    leaves = messages.leaf_paths(cls)
    close = difflib.get_close_matches(path, leaves, n=1, cutoff=0.6)
    if close:
        return f"did you mean `{close[0]}`?"
    if not leaves:
        return "a message with no fields takes none: `name()`"
    # The message names the fields at the level that failed; for a nested message, the whole paths help more.
    return f"its fields: {', '.join(leaves)}" if any("." in leaf for leaf in leaves) else None


def type_hint(name: str, kind: str) -> str | None:
    """``did you mean`` for a type that is not in its package (the package's types are looked at, not run)."""
    parts = name.split("/")
    if len(parts) != 3:
        return f"write `package/{kind}/Type`, as ROS does: `std_msgs/{kind}/...`"
    try:
        module = importlib.import_module(f"{parts[0]}.{kind}")
    except ImportError:
        return None
    known = [n for n in dir(module) if n[:1].isupper()]
    close = difflib.get_close_matches(parts[2], known, n=1)
    return f"did you mean `{parts[0]}/{kind}/{close[0]}`?" if close else None
