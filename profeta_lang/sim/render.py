"""``--render FILE``: the pictures of a simulated run, as a GIF or as PNG frames.

``profeta run --render run.gif`` (or ``PROFETA_RENDER=run.gif``) asks every
world made in the process to keep a picture per step; the world writes them
when its last engine stops: ``*.gif`` as one animation, any other path as a
folder of ``frame-0001.png`` files.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Sequence

__all__ = ["render_target", "request_render", "write_frames"]

_requested: str | None = None


def request_render(path: str | None) -> None:
    """Make the worlds made from now on keep pictures for ``path`` (None: stop asking)."""
    global _requested
    _requested = path


def render_target() -> str | None:
    """Where a world made now writes its pictures: the request, else ``PROFETA_RENDER``, else None."""
    return _requested if _requested is not None else (os.environ.get("PROFETA_RENDER") or None)


def write_frames(frames: Sequence[Any], path: str, seconds: float) -> None:
    """Write ``frames`` (RGB arrays) to ``path``: a GIF of ``seconds`` a frame, or a folder of PNGs."""
    import imageio.v3 as iio  # the sim extra

    target = Path(path)
    if target.suffix.lower() == ".gif":
        target.parent.mkdir(parents=True, exist_ok=True)
        iio.imwrite(target, list(frames), duration=max(20, round(seconds * 1000)), loop=0)
        return
    target.mkdir(parents=True, exist_ok=True)
    for i, frame in enumerate(frames, 1):
        iio.imwrite(target / f"frame-{i:04d}.png", frame)
