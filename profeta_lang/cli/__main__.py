"""``python -m profeta_lang.cli``: the same as ``profeta``."""

import sys

from .main import main

sys.exit(main())
