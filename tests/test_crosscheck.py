"""Random scene-A cases in the paper's ranges against the independent references
(benchmarks/crosscheck.py, fixed seed): exact within 1e-10 and IDA at rtol 1e-10
within 1e-6 of the motion's scale in x3 and x4, the same switches in the same
order (issue 9's bounds).  The benchmark draws 40 or more cases per family; here
six per family, every excitation, on the seed of the benchmark's default run.
"""

import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benchmarks"))
import crosscheck  # noqa: E402


@pytest.mark.parametrize("family", ["impulse", "pulse", "sine", "sweep"])
def test_random_scene_a_cases_agree_with_the_references(family):
    class Args:
        seed, cases = 1, 6
    rows, failures = crosscheck.collect([family], Args)
    assert [r[1] for r in rows] == ["exact", "ida"]
    assert all(r[2] == 6 for r in rows)
    # every case passes outright: none counted as "ref?" (a case where exact and IDA
    # agree with each other and not with the reference could be a fault they share)
    assert [r[3] for r in rows] == ["6", "6"], rows
    assert failures == [], failures
    exact, ida = rows
    assert exact[4] <= crosscheck.BOUND["exact"] and ida[4] <= crosscheck.BOUND["ida"]
