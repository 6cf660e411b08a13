"""What the lock-step fleet's agents say: the time on their engine's clock, with each line."""

import sys

from profeta_lang.core.entities import Action


class stamp(Action):
    """``stamp(a, b, ...)``: one line, ``t=<engine clock>`` first, then the arguments."""

    def execute(self) -> None:
        prefix = getattr(self.engine, "output_prefix", "")
        words = " ".join(str(a) for a in self.args)
        sys.stdout.write(f"{prefix}t={self.engine.clock.now():.3f} {words}\n")
        sys.stdout.flush()
