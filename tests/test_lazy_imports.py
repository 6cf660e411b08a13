"""What a process loads: the package's public names are imported at their first use, so a ``.asl`` run never
loads the PROFETA engine or the Python DSL (some 2 MB of its memory), and ``from profeta_lang import *`` still
gives every name."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import fresh_python


def test_an_asl_run_loads_neither_the_profeta_engine_nor_what_it_does_not_use(tmp_path: Path) -> None:
    (tmp_path / "a.asl").write_text("!g.\n+!g <- X = 2 ** 70; .print(done, \" \", X).\n", encoding="utf-8")
    out = fresh_python("""
        import sys
        from profeta_lang.cli import main
        main(["run", "a.asl"])
        print(*(m in sys.modules for m in ("profeta_lang.engine.machine", "profeta_lang.python.dsl",
                                           "importlib.abc", "difflib")))
    """, tmp_path)
    assert out[-4:] == ["False"] * 4
    assert " ".join(out[:-4]) == "[a] done 1.1805916207174113E21"  # (decimal, imported where Java's format needs it)


def test_every_public_name_imports_and_is_its_module_s_own(tmp_path: Path) -> None:
    out = fresh_python("""
        import sys
        import profeta_lang
        loaded = "profeta_lang.engine.machine" in sys.modules
        from profeta_lang import *
        from profeta_lang.engine.machine import Engine as E
        from profeta_lang.python.dsl import stage as s
        print(loaded, Engine is E, stage is s, all(hasattr(profeta_lang, n) for n in profeta_lang.__all__),
              set(profeta_lang.__all__) <= set(dir(profeta_lang)), profeta_lang.clock.__name__)
    """, tmp_path)
    assert out == ["False", "True", "True", "True", "True", "profeta_lang.core.clock"]


def test_a_name_the_package_does_not_have_is_an_attribute_error() -> None:
    import profeta_lang
    import profeta_lang.engine

    with pytest.raises(AttributeError, match="has no attribute 'Engin'"):
        profeta_lang.Engin  # noqa: B018
    with pytest.raises(AttributeError, match="has no attribute 'Machine'"):
        profeta_lang.engine.Machine  # noqa: B018
    assert profeta_lang.engine.Engine is profeta_lang.Engine
