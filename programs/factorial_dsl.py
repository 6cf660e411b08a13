"""factorial.pfa in the Python DSL."""

from profeta_lang import *


class factorial(Goal):
    pass


class fact(Goal):
    pass


class done(Goal):
    pass


PROFETA.start()
factorial("N") >> [fact("N", 1, 1)]
fact("N", "I", "Acc") / (lambda: I > N) >> [show_line("N", "! =", "Acc")]  # noqa: F821
fact("N", "I", "Acc") >> ["Acc = Acc * I", "I = I + 1", fact("N", "I", "Acc")]
done() >> [halt()]
for n in (0, 5, 10, 25):
    PROFETA.achieve(factorial(n))
PROFETA.achieve(done())
PROFETA.run()
