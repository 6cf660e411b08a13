"""Python modules a ``.pfa`` file imports: finding and importing them."""

from __future__ import annotations

import importlib
import sys
import traceback
from pathlib import Path
from typing import Any

from ...core.errors import LoadTimeLimit, ProfetaError
from ...core.faults import describe, safe_repr


def forget_other_copy(top: str, directory: str) -> None:
    """Drop ``top`` (and its submodules) from ``sys.modules`` when it was loaded from
    elsewhere but ``directory`` has a module of that name: the file's own wins.

    Two programs in different folders may each have their own ``actions.py``;
    without this, the second program to load (in one test run, or one REPL
    session) would get the first one's.
    """
    loaded = sys.modules.get(top)
    if loaded is None:
        return
    here = Path(directory)
    local = next((p for p in (here / f"{top}.py", here / top / "__init__.py") if p.is_file()), None)
    if local is None:
        return
    file = getattr(loaded, "__file__", None)
    try:
        if file is not None and Path(file).resolve() == local.resolve():
            return
    except OSError:
        return
    for name in [n for n in sys.modules if n == top or n.startswith(top + ".")]:
        del sys.modules[name]


def import_module(module: str, directory: str) -> tuple[Any, tuple[str, str | None] | None]:
    """Import ``module`` (running its top-level code) for a file in ``directory``.

    Returns ``(module, None)``, or ``(None, (message, hint))`` when importing failed
    (``(message, hint, span)`` when the module refused a declaration of the
    project's own, which is then reported at the user's line).
    """
    # The .pfa file's own folder first, so that its modules win over
    # installed ones and over another program's folder added before.
    if not sys.path or sys.path[0] != directory:
        if directory in sys.path:
            sys.path.remove(directory)
        sys.path.insert(0, directory)
    forget_other_copy(module.split(".")[0], directory)
    try:
        return importlib.import_module(module), None
    except ModuleNotFoundError as exc:
        if exc.name and module.startswith(exc.name):
            return None, (
                f"cannot import Python module `{module}`: no such module",
                "a module next to the .pfa file (or installed) is found; check the spelling",
            )
        return None, (f"importing `{module}` failed: {exc}", None)
    except SyntaxError as exc:
        return None, (f"importing `{module}` failed: Python syntax error in {exc.filename}:{exc.lineno}: {exc.msg}", None)
    except ProfetaError as exc:  # a declaration of ours refused while the module ran (ROS 2 bindings, say)
        if exc.span is not None:
            return None, (exc.message, exc.hint, exc.span)  # reported where it was written
        return None, (f"importing `{module}` failed: {exc.message}", exc.hint)
    except (KeyboardInterrupt, LoadTimeLimit):  # Ctrl-C, or --timeout: the load stops, not just this import
        raise
    except SystemExit as exc:  # the module ended the process: only this import fails
        return None, (f"importing `{module}` failed: it called sys.exit({safe_repr(exc.code)})",
                      "a module a .pfa file imports must not end the process at import")
    except BaseException as exc:  # noqa: BLE001 - the user's module raised while importing: anything may come out
        return None, (f"importing `{module}` failed: {describe(exc)}{_where(exc)}", None)


def _where(exc: BaseException) -> str:
    """`` at file:line`` of the innermost frame that raised, or nothing."""
    try:
        frames = traceback.extract_tb(exc.__traceback__)
    except Exception:  # a traceback we cannot read adds no place
        return ""
    return f" at {frames[-1].filename}:{frames[-1].lineno}" if frames else ""
