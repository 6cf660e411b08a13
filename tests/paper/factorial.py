# The original PROFETA factorial sample: reactor recursion with Python statements.
from profeta_lang import *


class fact(Reactor):
    pass


def factorial():
    +fact("N") >> [+fact("N", 1)]
    +fact(1, "X") >> [show("the resulting factorial is "), show_line("X")]
    +fact("N", "X") >> ["Y = int(N) * int(X)", "N = int(N) - 1", +fact("N", "Y")]


PROFETA.start()
factorial()
+fact(1, "X") >> [show("the resulting factorial is "), show_line("X")]
PROFETA.assert_belief(fact(5))
PROFETA.assert_belief(fact(10))
PROFETA.run(stop_when_idle=True)
