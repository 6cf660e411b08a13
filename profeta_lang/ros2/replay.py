"""A ROS 2 run, recorded and replayed (docs/ros2.md, "Replaying a ROS 2 run").

What comes from ROS reaches the engine as external input (R15: a topic's
message, a service's reply, a goal's answer, feedback and result, the
``action_failed`` of a timeout), so ``--record`` keeps it as it keeps any
input. What the program sends to ROS is kept too: each publish, call and
goal is the trace event ``output`` (:func:`sent`), which the recorder writes.

In a replay the engine carries the recording's
:class:`~profeta_lang.replay.player.RecordedOutputs` as
``engine.replayed_outputs``; a bridge attached to such an engine opens no
node (:func:`attach_replayed`: no rclpy node, no graph, any clock), and its
actions build the message they would send, so that a wrong value fails the
plan as it did, and hand it to the recording to compare (:func:`replayed`)
instead of sending it. The answers come back as the recording's input, at
the cycles they came, so the replay makes the same decisions.
"""

from __future__ import annotations

from typing import Any

from ..core.trace import TraceKind

__all__ = ["attach_replayed", "replayed", "replay_outputs", "sent"]


def replay_outputs(engine: Any) -> Any:
    """The recording's outputs when ``engine`` replays one (``prepare_replay`` sets them), else None."""
    return getattr(engine, "replayed_outputs", None)


def attach_replayed(bridge: Any, engine: Any, outputs: Any) -> None:
    """Attach ``bridge`` to a replaying ``engine`` without a node (called by ``RosBridge.attach``, under its lock)."""
    bridge.engine = engine
    bridge.replayed = outputs


def sent(binding: Any, op: str, to: str, args: tuple) -> None:
    """After ``binding`` sent ``op`` (publish, call, goal) to ``to``: the ``output`` trace event, when observed."""
    engine = binding.bridge.engine
    if engine is not None and engine._observers:
        engine._emit(TraceKind.OUTPUT, via="ros2", op=op, to=to, name=binding.name, args=tuple(args))


def replayed(binding: Any, op: str, to: str, args: tuple) -> None:
    """In a replay: what ``binding`` would send is traced and checked against the recording, not sent."""
    sent(binding, op, to, args)
    engine = binding.bridge.engine
    binding.bridge.replayed.check(engine, "ros2", op, to, binding.name, tuple(args))
