"""Benchmarks of profeta_lang against python-agentspeak (and Jason, as reference).

Run them all with ``python -m bench``; see ``bench/README.md``. The benchmark
is not part of the test suite (``tests/test_bench_smoke.py`` runs it once
with tiny sizes).
"""
