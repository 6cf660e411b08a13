"""Compiling a ``.pfa`` program to the Plan IR: pass 1 loads the include tree, pass 2 emits plans in order.

:func:`~.compiler.compile_file` puts the passes together and runs the checks
of :mod:`..analysis` on the result. May import: :mod:`profeta_lang.core`,
:mod:`profeta_lang.engine` (built-in actions, embedded Python), the bridges
whose ``.pfa`` lines it compiles (:mod:`profeta_lang.ros2`), and
:mod:`..syntax` and :mod:`..analysis`; not the other front end,
:mod:`profeta_lang.python`.
"""
