"""Record a run's external input, and replay it so that the program makes the same decisions.

A recording (JSON lines, docs/trace.md) holds what reached the engine from
outside, cycle by cycle: :mod:`.recorder` writes it, :mod:`.recording` reads
and checks it, :mod:`.player` feeds it back on a virtual clock. May import:
:mod:`profeta_lang.core`, :mod:`profeta_lang.engine` and
:mod:`profeta_lang.agents` (a recording stands in for the peers).
"""

from .player import prepare_replay, replay
from .recorder import Recorder, source_digest
from .recording import RECORD_FORMAT, Recording, ReplayError, load_recording

__all__ = ["RECORD_FORMAT", "Recorder", "Recording", "ReplayError", "load_recording", "prepare_replay", "replay",
           "source_digest"]
