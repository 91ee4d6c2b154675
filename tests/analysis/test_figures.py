import numpy as np
import pytest

from analysis.figures import mean_band, stacked
from analysis.runs import Group, RunRecord

G = Group("exp1", "neat", "khepera")


def record(curve, status="FINISHED"):
    return RunRecord("r", G, "0", status, 0, max(curve), {"best_fitness": np.array(curve, dtype=float)})


def test_a_converged_run_holds_its_last_value_and_a_running_one_stops():
    values = stacked(
        [record([1, 2, 3, 4]), record([5, np.nan, 7]), record([2, 3], "RUNNING")], "best_fitness"
    )
    np.testing.assert_array_equal(values[0], [1, 2, 3, 4])
    np.testing.assert_array_equal(values[1], [5, np.nan, 7, 7])
    np.testing.assert_array_equal(values[2], [2, 3, np.nan, np.nan])


def test_mean_band_over_the_runs_that_have_each_generation():
    values = np.array([[1.0, 2.0, np.nan], [3.0, np.nan, np.nan], [5.0, 4.0, np.nan]])
    mean, low, high = mean_band(values)
    np.testing.assert_allclose(mean[:2], [3.0, 3.0])
    np.testing.assert_allclose((high - mean)[:2], [2.0, np.std([2.0, 4.0], ddof=1)])
    assert np.isnan(mean[2])


def test_runs_without_the_metric_are_skipped():
    empty = RunRecord("r", G, "0", "FINISHED", 0, 1.0, {"best_fitness": np.empty(0)})
    assert stacked([empty], "best_fitness").size == 0
    assert stacked([empty, record([1.0])], "best_fitness").shape == (1, 1)
    with pytest.raises(KeyError):
        stacked([empty], "coop_share")
