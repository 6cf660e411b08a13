"""hello.pfa in the Python DSL."""

from profeta_lang import *


class main(Goal):
    pass


PROFETA.start()
main() >> [show_line("Hello world"), halt()]
PROFETA.achieve(main())
PROFETA.run()
