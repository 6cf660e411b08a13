"""``python -m profeta_lang.lsp``: the same as ``profeta lsp``."""

from . import main

raise SystemExit(main())
