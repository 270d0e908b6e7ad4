"""benchmarks/fuzz_stack.py in CI: 300 mutated stack files, each a clear error or a run with finite commands.

The full run (10,000 files, with the time of each: ``python -m benchmarks.fuzz_stack --files 10000``)
is quoted in docs/robustness.md. Here only what does not depend on the machine's speed is
asserted: no generic exception, no error without the file's name, no message of 500 characters
or more, no non-finite command, no case killed or crashed. Slow cases are the benchmark's to
count, not a test's.
"""

from __future__ import annotations

from benchmarks import fuzz_stack

FILES = 300


def test_mutated_stack_files_get_clear_errors_or_run():
    summary = fuzz_stack.run(FILES, seed=2026, jobs=2, reduce=False, hard_timeout=60.0)
    assert sum(summary.counts.values()) == FILES
    assert summary.counts.get(fuzz_stack.RAN, 0) > 0 and summary.counts.get(fuzz_stack.CLEAN, 0) > 0
    # a slow case counts by what it would have been had it been fast
    bad = [r for r in summary.failures if (r.underlying if r.outcome == fuzz_stack.SLOW else r.outcome)
           not in fuzz_stack.GOOD]
    assert not bad, [(r.outcome, r.message[:200]) for r in bad[:5]]
