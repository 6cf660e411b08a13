"""The Python front end: plans written with the paper's operators, and the ``PROFETA`` object.

``+b("X") / ctx >> [ ... ]`` builds a plan of the Plan IR and hands it to the
engine being defined (``PROFETA``'s, or the one named by ``with defining(...)``).
May import: :mod:`profeta_lang.core` and :mod:`profeta_lang.engine`.
"""
