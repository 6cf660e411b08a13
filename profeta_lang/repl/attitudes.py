"""``+b(...)``, ``-b(...)`` and ``!g(...)`` at the prompt (defined in :mod:`profeta_lang.launch.attitudes`, shared with the inspector)."""

from ..launch.attitudes import Attitudes

__all__ = ["Attitudes"]
