"""A command line at the prompt: :class:`LineError`, a bad one (defined in :mod:`profeta_lang.launch.lines`, shared with the inspector)."""

from ..launch.lines import SOURCE, WORD, LineError

__all__ = ["SOURCE", "WORD", "LineError"]
