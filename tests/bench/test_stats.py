import math

import numpy as np
import pytest

from armplan.bench.stats import pairwise_tests, summarize, wilson_interval


@pytest.mark.parametrize("s,n,lo,hi", [
    (0, 10, 0.0, 0.27753),        # hand: z^2/(n+z^2) = 3.8415/13.8415
    (10, 10, 0.72247, 1.0),
    (5, 10, 0.23659, 0.76341),
    (8, 10, 0.49016, 0.94332),
    (45, 50, 0.78640, 0.95653),
])
def test_wilson_hand_values(s, n, lo, hi):
    a, b = wilson_interval(s, n)
    assert a == pytest.approx(lo, abs=1e-5)
    assert b == pytest.approx(hi, abs=1e-5)


def test_wilson_edge_cases():
    assert all(math.isnan(x) for x in wilson_interval(0, 0))
    with pytest.raises(ValueError):
        wilson_interval(3, 2)
    a, b = wilson_interval(1, 1)
    assert 0 < a < 1 and b == 1.0


def _rows():
    rng = np.random.default_rng(0)
    rows = []
    for lab, mu in (("a", 10.0), ("b", 11.0)):
        for s in range(12):
            ok = not (lab == "b" and s < 2)
            L = mu + 0.1 * rng.random()
            rows.append(dict(world="w", label=lab, seed=s, success=ok, length=L if ok else None,
                             gap_pct=100 * (L / 10 - 1) if ok else None, optimum=10.0, nodes=3 if ok else None,
                             raw_nodes=20 if ok else None, time_s=0.01 * (s + 1), iterations=5, evaluations=50))
    return rows


def test_summary_and_tests():
    summ = summarize(_rows(), ["b", "a"])
    assert [r["planner"] for r in summ] == ["b", "a"]
    b, a = summ
    assert a["runs"] == 12 and a["successes"] == 12 and b["successes"] == 10
    assert b["success_rate"] == pytest.approx(10 / 12)
    assert a["length_median"] < b["length_median"]
    assert a["gap_median_pct"] == pytest.approx(100 * (a["length_median"] / 10 - 1), rel=1e-6)
    tests = pairwise_tests(_rows(), "length")
    assert len(tests) == 1 and tests[0]["p"] < 1e-3
    assert tests[0]["a12"] == pytest.approx(1.0)  # every 'a' shorter than every 'b'
