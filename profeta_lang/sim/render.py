"""``--render FILE``: the pictures of a simulated run, as a GIF or as PNG frames.

``profeta run --render run.gif`` (or ``PROFETA_RENDER=run.gif``) asks every
world made in the process to keep a picture every few steps; the world writes
them when its last engine stops: ``*.gif`` as one animation, any other path as
a folder of ``frame-0001.png`` files. Pillow writes them (the ``sim`` extra).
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
    import numpy as np
    from PIL import Image

    images = [Image.fromarray(np.asarray(f, dtype=np.uint8)) for f in frames]
    target = Path(path)
    if target.suffix.lower() != ".gif":
        target.mkdir(parents=True, exist_ok=True)
        for i, image in enumerate(images, 1):
            image.save(target / f"frame-{i:04d}.png")
        return
    target.parent.mkdir(parents=True, exist_ok=True)
    # One palette for the whole animation, made from its first and last pictures, and no
    # dithering: each frame is only mapped to it, which keeps writing well under the 2 s a
    # stop() hook may take (R20), and the file small.
    first, last = images[0], images[-1]
    sample = Image.new("RGB", (first.width, first.height + last.height))
    sample.paste(first, (0, 0))
    sample.paste(last, (0, first.height))
    palette = sample.quantize(colors=64, method=Image.Quantize.MEDIANCUT)
    frames_p = [im.quantize(palette=palette, dither=Image.Dither.NONE) for im in images]
    frames_p[0].save(target, save_all=True, append_images=frames_p[1:], duration=max(20, round(seconds * 1000)),
                     loop=0, optimize=False)
