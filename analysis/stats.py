"""The report's statistics (section 4.3.1): per-sample summary with a Shapiro-Wilk normality test, and
two-sided t-tests between samples (Student's, equal variances, as the report; Welch's beside it).

A statistic that is undefined for the sample (too few values, no spread) is NaN with the reason given,
never a scipy warning or a misleading number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

#: Shapiro-Wilk is defined from 3 values on (scipy's lower bound; the report has 10 per sample).
MIN_SHAPIRO = 3
#: A t-test needs a variance estimate from each sample.
MIN_TTEST = 2


@dataclass(frozen=True)
class Summary:
    n: int
    maximum: float
    minimum: float
    mean: float
    #: Sample standard deviation (ddof=1), the usual estimate for 10 runs.
    std: float
    shapiro_p: float
    #: Why a statistic is NaN, or why the Shapiro-Wilk p is to be read with care; empty when neither.
    caveat: str = ""


@dataclass(frozen=True)
class TTest:
    student_p: float
    welch_p: float
    caveat: str = ""


def _sample(values) -> np.ndarray:
    a = np.asarray(values, dtype=float)
    if a.ndim != 1 or not np.isfinite(a).all():
        raise ValueError(f"a sample must be a 1-d array of finite numbers, got {values!r}")
    return a


def _constant(a: np.ndarray) -> bool:
    return bool(np.ptp(a) <= 1e-12 * max(1.0, float(np.max(np.abs(a)))))


def summarise(values) -> Summary:
    a = _sample(values)
    if a.size == 0:
        return Summary(0, *(math.nan,) * 5, caveat="no runs")
    std = float(np.std(a, ddof=1)) if a.size >= 2 else math.nan
    why = ""
    if a.size < MIN_SHAPIRO:
        p, why = math.nan, f"Shapiro-Wilk needs >= {MIN_SHAPIRO} runs, have {a.size}"
    elif _constant(a):
        p, why = math.nan, "Shapiro-Wilk is undefined when every run has the same value"
    else:
        p = float(stats.shapiro(a).pvalue)
        ties = a.size - np.unique(np.round(a, 9)).size  # the same score summed in another order ties too
        if ties:
            # Scores are discrete at small scales; with 3 runs, one tie alone gives p = 0.
            why = f"{ties} tied value(s) among {a.size} runs: the Shapiro-Wilk p ({p:.3g}) is unreliable"
    return Summary(a.size, float(a.max()), float(a.min()), float(a.mean()), std, p, why)


def _moments(a: np.ndarray) -> tuple[float, float, int]:
    """Mean, sample sd and size; a sample equal up to float rounding (the same scores summed in another
    order) has sd 0, where scipy's moments would lose precision over its last bits and warn."""
    return float(a.mean()), 0.0 if _constant(a) else float(np.std(a, ddof=1)), a.size


def _two_sided(a: tuple[float, float, int], b: tuple[float, float, int]) -> TTest:
    student = stats.ttest_ind_from_stats(*a, *b, equal_var=True, alternative="two-sided").pvalue
    welch = stats.ttest_ind_from_stats(*a, *b, equal_var=False, alternative="two-sided").pvalue
    return TTest(float(student), float(welch))


def t_tests(a, b) -> TTest:
    a, b = _sample(a), _sample(b)
    if min(a.size, b.size) < MIN_TTEST:
        return TTest(
            math.nan, math.nan, f"t-tests need >= {MIN_TTEST} runs per sample, have {a.size}/{b.size}"
        )
    if _constant(a) and _constant(b):
        return TTest(math.nan, math.nan, "t-tests are undefined when neither sample varies")
    return _two_sided(_moments(a), _moments(b))


def t_tests_against_summary(values, mean: float, std: float, n: int) -> TTest:
    """The t-tests of a sample against another known only by its mean, sample sd and size (a published
    table's)."""
    a = _sample(values)
    if min(a.size, n) < MIN_TTEST:
        return TTest(math.nan, math.nan, f"t-tests need >= {MIN_TTEST} runs per sample, have {a.size}/{n}")
    if _constant(a) and std == 0:
        return TTest(math.nan, math.nan, "t-tests are undefined when neither sample varies")
    return _two_sided(_moments(a), (mean, std, n))


def fisher_counts(hits_a: int, n_a: int, hits_b: int, n_b: int) -> float:
    """Fisher's exact two-sided p for ``hits_a`` of ``n_a`` against ``hits_b`` of ``n_b`` (nan: an empty
    sample)."""
    if min(n_a, n_b) < 1:
        return math.nan
    return float(stats.fisher_exact([[hits_a, n_a - hits_a], [hits_b, n_b - hits_b]]).pvalue)
