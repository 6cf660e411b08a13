"""QoS for the bridge's topics: three named presets and a few overrides.

Both ends of a topic must agree, or they exchange nothing (a best-effort
publisher and a reliable subscriber see each other and say so, once). The
presets say what each is for:

* ``"sensor_data"``: best effort, keep the last 5, volatile. Fast streams
  (poses, scans) where a lost reading is replaced by the next one.
* ``"reliable"`` (the default): reliable, keep the last 10, volatile.
  Commands and events. A burst larger than ``depth`` can still overflow
  the history: raise ``depth`` for bursts.
* ``"latched"``: reliable, keep the last 1, transient local. State that a
  subscriber joining later must still see (a map, a mode).

Overrides: ``depth``, ``reliability`` (``"reliable"``/``"best_effort"``),
``durability`` (``"volatile"``/``"transient_local"``), ``history``
(``"keep_last"``/``"keep_all"``).
"""

from __future__ import annotations

from typing import Any

__all__ = ["PRESETS", "check_qos", "make_profile", "describe_qos"]

PRESETS: dict[str, dict[str, Any]] = {
    "sensor_data": {"reliability": "best_effort", "durability": "volatile", "history": "keep_last", "depth": 5},
    "reliable": {"reliability": "reliable", "durability": "volatile", "history": "keep_last", "depth": 10},
    "latched": {"reliability": "reliable", "durability": "transient_local", "history": "keep_last", "depth": 1},
}

_CHOICES = {
    "reliability": ("reliable", "best_effort"),
    "durability": ("volatile", "transient_local"),
    "history": ("keep_last", "keep_all"),
}


def check_qos(qos: Any, depth: Any = None) -> dict[str, Any]:
    """The settings a declaration's ``qos=`` (a preset name or a dict) and ``depth=`` stand for.

    Raises ``ValueError`` saying what is wrong, so that a declaration fails
    where it is written.
    """
    if qos is None:
        qos = "reliable"
    if isinstance(qos, str):
        if qos not in PRESETS:
            raise ValueError(f"unknown QoS preset '{qos}'; the presets are {', '.join(PRESETS)}")
        settings = dict(PRESETS[qos])
    elif isinstance(qos, dict):
        base = qos.get("preset", "reliable")
        if base not in PRESETS:
            raise ValueError(f"unknown QoS preset '{base}'; the presets are {', '.join(PRESETS)}")
        settings = dict(PRESETS[base])
        for key, value in qos.items():
            if key == "preset":
                continue
            if key == "depth":
                settings["depth"] = value
            elif key in _CHOICES:
                if value not in _CHOICES[key]:
                    raise ValueError(f"QoS {key} is one of {', '.join(_CHOICES[key])}, not {value!r}")
                settings[key] = value
            else:
                raise ValueError(f"unknown QoS setting '{key}'; use depth, {', '.join(_CHOICES)} or preset")
    else:
        raise ValueError(f"qos is a preset name ({', '.join(PRESETS)}) or a dict of settings, not {qos!r}")
    if depth is not None:
        settings["depth"] = depth
    if not isinstance(settings["depth"], int) or isinstance(settings["depth"], bool) or settings["depth"] < 1:
        raise ValueError(f"QoS depth is a whole number of messages, at least 1, not {settings['depth']!r}")
    return settings


def make_profile(settings: dict[str, Any]) -> Any:
    """An rclpy ``QoSProfile`` for checked ``settings``."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST if settings["history"] == "keep_last" else HistoryPolicy.KEEP_ALL,
        depth=settings["depth"],
        reliability=(ReliabilityPolicy.RELIABLE if settings["reliability"] == "reliable"
                     else ReliabilityPolicy.BEST_EFFORT),
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if settings["durability"] == "transient_local"
                    else DurabilityPolicy.VOLATILE),
    )


def describe_qos(settings: dict[str, Any]) -> str:
    """``reliable, transient_local, keep_last 1``: how a warning names a QoS."""
    history = settings["history"] + (f" {settings['depth']}" if settings["history"] == "keep_last" else "")
    return f"{settings['reliability']}, {settings['durability']}, {history}"


def incompatible_qos_events(role: str, topic: str, settings: dict[str, Any], warn: Any) -> Any:
    """rclpy event callbacks for a ``role`` ("publisher" or "subscriber") of ``topic`` that call
    ``warn(text, hint)`` once when an end with incompatible QoS is found."""
    from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks

    told = []

    def incompatible(info: Any) -> None:
        if told:
            return
        told.append(True)
        policy = getattr(getattr(info, "last_policy_kind", None), "name", "a QoS policy")
        other = "subscriber" if role == "publisher" else "publisher"
        warn(f"topic {topic}: a {other} with incompatible QoS ({policy}) was found; the two exchange "
             f"nothing. This {role}: {describe_qos(settings)}",
             "make both ends use the same preset (a best-effort publisher cannot feed a reliable "
             "subscriber; transient local needs a transient-local publisher)")

    if role == "publisher":
        return PublisherEventCallbacks(incompatible_qos=incompatible)
    return SubscriptionEventCallbacks(incompatible_qos=incompatible)
