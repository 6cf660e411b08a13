"""hashlib is executed at its first use, not when Lark imports it (profeta_lang/_deferred.py): a run that never
hashes never maps OpenSSL, and one that hashes gets the real module."""

from __future__ import annotations

from pathlib import Path

from conftest import fresh_python

ROOT = Path(__file__).resolve().parent.parent


def test_an_asl_and_a_pfa_run_never_execute_hashlib(tmp_path: Path) -> None:
    (tmp_path / "a.asl").write_text("!g.\n+!g <- .print(done).\n", encoding="utf-8")
    out = fresh_python(f"""
        import sys
        from profeta_lang.cli import main
        main(["run", "a.asl"])
        main(["run", {str(ROOT / "programs" / "hello.pfa")!r}])
        import hashlib  # a later import still gets the module not executed yet
        print("_hashlib" in sys.modules, type(hashlib).__name__)
    """, tmp_path)
    assert out[-2:] == ["False", "_Deferred"]
    assert "[a] done" in " ".join(out)


def test_the_first_use_executes_the_real_module(tmp_path: Path) -> None:
    out = fresh_python("""
        import sys
        import profeta_lang
        import hashlib, hmac
        from hashlib import md5
        real = sys.modules["hashlib"]
        print(hashlib.sha256(b"abc").hexdigest()[:8], md5(b"").hexdigest()[:8],
              hmac.new(b"k", b"m", "sha256").hexdigest()[:8], real is not hashlib, hashlib.sha1 is real.sha1)
    """, tmp_path)
    assert out == ["ba7816bf", "d41d8cd9", "b60090e3", "True", "True"]


def test_a_module_imported_before_is_left_as_it_is(tmp_path: Path) -> None:
    out = fresh_python("""
        import hashlib
        import profeta_lang
        import sys
        print(sys.modules["hashlib"] is hashlib, type(hashlib).__name__)
    """, tmp_path)
    assert out == ["True", "module"]
