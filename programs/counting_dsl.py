"""counting.pfa in the Python DSL."""

from profeta_lang import *

LIMIT = 10


class count(Goal):
    pass


class counter(SingletonBelief):
    pass


PROFETA.start()
count() / (counter("N") & (lambda: N < LIMIT)) >> ["N = N + 1", +counter("N"), show_line("N"), count()]  # noqa: F821
count() / counter("N") >> [show_line("counted to", "N"), halt()]
PROFETA.assert_belief(counter(0))
PROFETA.achieve(count())
PROFETA.run()
