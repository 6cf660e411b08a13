"""What the lock-step fleet's agents say first on each line: the time on their engine's clock."""

import sys

from profeta_lang.core.entities import Action


class stamp(Action):
    """``stamp()``: ``t=<engine clock>`` and a space, no newline (a ``show_line`` follows)."""

    def execute(self) -> None:
        prefix = getattr(self.engine, "output_prefix", "")
        sys.stdout.write(f"{prefix}t={self.engine.clock.now():.3f} ")
        sys.stdout.flush()
