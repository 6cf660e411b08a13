"""What ``profeta check`` finds besides syntax and name errors, and what tools read without running code.

The checks on a compiled program (:mod:`.check`, which runs those of
:mod:`.reach` and :mod:`.variables` too; :mod:`.findings` makes their
diagnostics), the reference index of every name's definitions and uses
(:mod:`.index`), Python modules read with :mod:`ast` and never run
(:mod:`.pystatic`, :mod:`.ros2static`), the hints that ROS 2 declarations
get here and in ``.pfa`` lines (:mod:`.ros2hints`), and silenced findings. May import: :mod:`profeta_lang.core`,
:mod:`profeta_lang.engine`, :mod:`profeta_lang.ros2` and :mod:`..syntax`;
never :mod:`..compile`, which imports this package.
"""
