import math
import warnings

import numpy as np
import pytest
from scipy import stats

from analysis.runs import Notes
from analysis.stats import fisher_counts, summarise, t_tests, t_tests_against_summary


def sample_with(mean: float, std: float, n: int = 10, seed: int = 0) -> np.ndarray:
    """n values with exactly this mean and sample standard deviation."""
    x = np.random.default_rng(seed).standard_normal(n)
    return mean + std * (x - x.mean()) / x.std(ddof=1)


def test_summary_matches_numpy_and_scipy():
    x = np.array([110.01, 112.63, 110.5, 111.2, 110.9, 110.3, 111.8, 110.05, 110.7, 111.25])
    s = summarise(x)
    assert s.n == 10
    assert (s.maximum, s.minimum) == (112.63, 110.01)
    assert s.mean == pytest.approx(x.mean())
    assert s.std == pytest.approx(np.std(x, ddof=1))
    assert s.shapiro_p == pytest.approx(stats.shapiro(x).pvalue)
    assert s.caveat == ""  # no ties, 10 runs


def test_known_small_sample():
    s = summarise([1, 2, 3, 4, 5])
    assert s.mean == 3 and s.std == pytest.approx(math.sqrt(2.5))


def test_t_tests_match_scipy():
    a, b = sample_with(89.13, 11.03, seed=1), sample_with(94.75, 11.27, seed=2)
    t = t_tests(a, b)
    assert t.student_p == pytest.approx(stats.ttest_ind(a, b).pvalue)
    assert t.welch_p == pytest.approx(stats.ttest_ind(a, b, equal_var=False).pvalue)
    assert t_tests(b, a) == t  # two-sided: the order of the pair does not matter


# The report's table 13/15 summaries (mean, std, 10 runs each) and the p-values of its tables 14/16: our
# Student test (two-sided, equal variances, sample std) reproduces them, Welch's does not for exp3.
REPORT = [
    ((110.93, 0.94), (111.57, 1.03), 0.17),  # table 14, experiment 1 (means rounded in the report)
    ((89.13, 11.03), (94.75, 11.27), 0.27),  # table 14, experiment 2
    ((53.85, 9.02), (71.93, 15.64), 0.005),  # table 14, experiment 3
    ((94.75, 11.27), (90.61, 8.73), 0.37),  # table 16, exp 2, Khepera vs morphology 1
    ((90.61, 8.73), (96.22, 4.61), 0.09),  # table 16, exp 2, morphology 1 vs 2
    ((72.61, 5.22), (66.05, 7.17), 0.03),  # table 16, exp 3, morphology 1 vs 2
]


@pytest.mark.parametrize(("a", "b", "p"), REPORT)
def test_reproduces_the_reports_p_values(a, b, p):
    t = t_tests(sample_with(*a, seed=3), sample_with(*b, seed=4))
    assert t.student_p == pytest.approx(p, abs=0.007)


def test_a_sample_against_a_published_summary_is_the_test_on_the_full_sample():
    # A sample with table 13's NEAT summary stands in for the report's ten runs: testing against its
    # summary must give what testing against the sample itself gives.
    ours, theirs = [107.20, 110.83, 110.98], sample_with(111.57, 1.03, seed=5)
    t = t_tests_against_summary(ours, 111.57, 1.03, 10)
    assert t.welch_p == pytest.approx(stats.ttest_ind(ours, theirs, equal_var=False).pvalue)
    assert t.student_p == pytest.approx(stats.ttest_ind(ours, theirs).pvalue)
    assert t.welch_p != pytest.approx(t.student_p)  # unequal sizes and spreads: the two differ
    alone = t_tests_against_summary([110.3], 111.57, 1.03, 10)
    assert math.isnan(alone.welch_p) and "1/10" in alone.caveat


def test_counts_of_converged_runs_use_fishers_exact_test():
    assert fisher_counts(2, 3, 10, 10) == pytest.approx(stats.fisher_exact([[2, 1], [10, 0]]).pvalue)
    assert fisher_counts(2, 3, 10, 10) == pytest.approx(3 / 13)  # the one table at least as extreme
    assert fisher_counts(3, 3, 10, 10) == 1.0
    assert math.isnan(fisher_counts(0, 0, 10, 10))


def test_shapiro_needs_three_runs():
    s = summarise([1.0, 2.0])
    assert math.isnan(s.shapiro_p) and "3 runs" in s.caveat
    assert s.std == pytest.approx(math.sqrt(0.5))
    one = summarise([4.0])
    assert one.n == 1 and one.mean == 4.0 and math.isnan(one.std) and math.isnan(one.shapiro_p)
    assert summarise([]).n == 0


def test_undefined_cases_are_nan_with_a_reason_not_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        flat = summarise([110.0, 110.0, 110.0])
        assert math.isnan(flat.shapiro_p) and "same value" in flat.caveat
        both_flat = t_tests([1.0, 1.0], [2.0, 2.0])
        assert math.isnan(both_flat.student_p) and both_flat.caveat
        one_run = t_tests([1.0], [2.0, 3.0])
        assert math.isnan(one_run.welch_p) and "1/2" in one_run.caveat
        # one sample's scores equal up to float rounding (the same sum in another order): a test, as if equal
        rounded = t_tests([0.1 * 3, 0.3, 0.3], [1.0, 2.0, 1.5])
        assert rounded == t_tests([0.3, 0.3, 0.3], [1.0, 2.0, 1.5])
        assert 0 < rounded.welch_p < 1


def test_bad_samples_are_refused():
    with pytest.raises(ValueError, match="finite"):
        summarise([1.0, float("nan"), 2.0])
    with pytest.raises(ValueError, match="1-d"):
        t_tests([[1.0, 2.0]], [1.0, 2.0])


def test_ties_are_flagged():
    # Discrete scores: with 3 runs, one tie alone drives the Shapiro-Wilk p to 0.
    s = summarise([43.33, 43.33, 33.33])
    assert s.shapiro_p == pytest.approx(stats.shapiro([43.33, 43.33, 33.33]).pvalue)
    assert "1 tied value(s) among 3 runs" in s.caveat
    assert summarise([0.1 * 3, 0.3, 0.5]).caveat  # equal up to float rounding


def test_a_note_found_twice_is_said_once():
    notes = Notes()
    for line in ("exp1/neat (khepera): a tie", "exp1: only one group", "exp1/neat (khepera): a tie"):
        notes.add(line)
    assert notes.lines == ["exp1/neat (khepera): a tie", "exp1: only one group"]
