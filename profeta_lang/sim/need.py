"""Importing a simulator that is an optional extra, with one clear line when it is missing."""

from __future__ import annotations

import importlib
import os
from types import ModuleType

from ..core.errors import ProfetaError
from .quiet import quiet

__all__ = ["MissingSimulator", "need"]


class MissingSimulator(ProfetaError):
    """A program's simulator is not installed (the ``sim`` extra)."""


def need(module: str, package: str | None = None) -> ModuleType:
    """Import ``module`` quietly (its import-time prints dropped, matplotlib headless).

    Raises :class:`MissingSimulator` when it is not installed, which a
    ``.pfa`` file's ``from binding import *`` reports at its line as one
    sentence naming the package to install.
    """
    os.environ.setdefault("MPLBACKEND", "Agg")  # no window: runs under CI, ssh and tests alike
    try:
        with quiet():
            return importlib.import_module(module)
    except ImportError as exc:
        name = package or module
        raise MissingSimulator(
            f"the simulator {name} is not installed ({exc})",
            hint="install the simulators' extra: pip install \"profeta_lang[sim]\" (or pip install \".[sim]\" in a checkout)",
        ) from None
