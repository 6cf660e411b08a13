# The factorial with goals: recursion through goals in tail position (R07).
from profeta_lang import *


class fact(Goal):
    pass


PROFETA.start()
fact("N") >> [show("computing factorial of "), show_line("N"), fact("N", 1)]
fact(1, "X") >> [show("the resulting factorial is "), show_line("X"), halt()]
fact("N", "X") >> ["Y = int(N) * int(X)", "N = int(N) - 1", fact("N", "Y")]
PROFETA.achieve(fact(6))
PROFETA.run()
