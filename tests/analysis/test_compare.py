import csv
import itertools
import math

import numpy as np
import pytest
from mlflow.entities import ViewType
from PIL import Image
from scipy import stats

from analysis.compare import analyse, main
from analysis.runs import AnalysisError, Group, Notes, Query, RunRecord, load_runs
from analysis.tables import pvalue_rows

from .conftest import log_run

OUTPUTS = (
    "summary.csv",
    "pvalues.csv",
    "tables.md",
    "notes.md",
    "fitness.png",
    "cooperation.png",
    "gallery.png",
)


@pytest.fixture(scope="module")
def grid(store, tmp_path_factory):
    out = tmp_path_factory.mktemp("grid")
    return analyse(store.client, Query(sweeps=("grid",)), out), out


def read_csv(path):
    with path.open() as f:
        return list(csv.DictReader(f))


def test_summary_table_matches_the_runs(grid, finals):
    result, out = grid
    expected = finals
    rows = read_csv(out / "summary.csv")
    assert {(r["experiment"], r["method"]) for r in rows} == set(expected)
    for r in rows:
        x = np.array(expected[(r["experiment"], r["method"])])
        assert int(r["runs"]) == x.size
        assert float(r["max"]) == pytest.approx(x.max())
        assert float(r["min"]) == pytest.approx(x.min())
        assert float(r["mean"]) == pytest.approx(x.mean())
        assert float(r["std"]) == pytest.approx(x.std(ddof=1))
        if x.size >= 3:
            assert float(r["shapiro_p"]) == pytest.approx(stats.shapiro(x).pvalue)
        else:
            assert math.isnan(float(r["shapiro_p"]))
    assert r["morphology"] in {"khepera", "minimal"}


def test_pvalue_table_has_every_pair_within_each_experiment(grid, finals):
    result, out = grid
    expected = finals
    rows = read_csv(out / "pvalues.csv")
    assert sorted(r["experiment"] for r in rows) == ["exp1", "exp2"]
    for r in rows:
        a, b = (expected[(r["experiment"], label.split(" ")[0])] for label in (r["a"], r["b"]))
        assert float(r["student_p"]) == pytest.approx(stats.ttest_ind(a, b).pvalue)
        assert float(r["welch_p"]) == pytest.approx(stats.ttest_ind(a, b, equal_var=False).pvalue)
        assert (int(r["runs_a"]), int(r["runs_b"])) == (len(a), len(b))


def test_awkward_runs_are_left_out_and_reported(grid, store):
    result, out = grid
    notes = (out / "notes.md").read_text()
    ids = store.ids
    for key, why in [
        ("running", "still RUNNING"),
        ("failed", "status FAILED"),
        ("no_metrics", "no final_best_fitness and no best_fitness history"),
        ("untagged", "no experiment tag"),
        ("superseded", "superseded by the later run"),
        ("no_final", "no final_best_fitness; using the best of its 3 logged generations (88.50)"),
    ]:
        assert any(line.startswith(f"run {ids[key][:8]}") and why in line for line in result.notes.lines), key
        assert ids[key][:8] in notes
    assert "exp1/neat (khepera): Shapiro-Wilk needs >= 3 runs, have 2" in notes
    # exp1's best NEAT-M run logged no morphology: the gallery says so instead of failing.
    assert "no usable best/morphology.json" in notes
    assert "## Notes" in (out / "tables.md").read_text()


def test_markdown_tables(grid):
    _, out = grid
    md = (out / "tables.md").read_text()
    assert "| exp2 | neatm | minimal | 4 | 100.41 | 80.00 | 89.10 |" in md
    assert "| exp1 | neat | khepera | 2 | 113.59 | 110.31 |" in md and "n/a" in md
    assert md.count("| exp2 | neat (khepera) | neatm (minimal) |") == 1


def test_figures_are_written(grid):
    _, out = grid
    for name in OUTPUTS:
        assert (out / name).stat().st_size > 0, name
    for name in ("fitness.png", "cooperation.png", "gallery.png"):
        with Image.open(out / name) as im:
            assert im.format == "PNG" and min(im.size) > 200


def test_analysis_is_logged_as_its_own_run(grid, store):
    result, _ = grid
    run = store.client.get_run(result.run_id)
    assert run.data.tags["kind"] == "analysis" and run.data.tags["sweep"] == "grid"
    assert run.info.status == "FINISHED"
    keys = {m for m in run.data.metrics}
    assert "p_student/exp2/neat_khepera_vs_neatm_minimal" in keys
    assert "p_welch/exp1/neat_khepera_vs_neatm_minimal" in keys
    row = next(r for r in result.pvalues if r["experiment"] == "exp2")
    assert run.data.metrics["p_student/exp2/neat_khepera_vs_neatm_minimal"] == pytest.approx(row["student_p"])
    logged = {a.path for a in store.client.list_artifacts(result.run_id)}
    assert set(OUTPUTS) <= logged
    # Later analyses read the same experiment and must not take this run for a training run.
    again = load_runs(store.client, Query(sweeps=("grid",)))
    assert result.run_id not in {r.run_id for r in again}


def test_all_sweeps_and_running_runs(store, tmp_path):
    result = analyse(store.client, Query(include_running=True), tmp_path, log=False)
    groups = {(r["experiment"], r["method"]): r["runs"] for r in result.summary}
    assert groups[("exp3", "neatm")] == 1 and groups[("exp1", "neat")] == 3  # the running run counts
    assert any(
        "exp3: neat (khepera) vs neatm (minimal): t-tests need >= 2 runs" in n for n in result.notes.lines
    )
    assert any(
        "exp2/neat (khepera): runs with different configs are pooled: generations ['2', '5']" == n
        for n in result.notes.lines
    )
    running = next(r for r in result.summary if r["experiment"] == "exp1" and r["method"] == "neat")
    assert running["max"] == 120
    assert result.run_id is None


def test_cli_reads_the_tracking_uri_from_the_environment(store, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("MLFLOW_TRACKING_URI", store.uri)
    assert main(["--sweep", "followup", "--out", str(tmp_path / "o"), "--no-log"]) == 0
    assert "wrote summary.csv" in capsys.readouterr().out
    assert {r["experiment"] for r in read_csv(tmp_path / "o" / "summary.csv")} == {"exp3"}


def test_bad_requests_fail_before_any_work(store, tmp_path, capsys):
    out = tmp_path / "never"
    assert main(["--tracking-uri", store.uri, "--experiment", "nope", "--out", str(out)]) == 1
    assert "MLflow experiment 'nope' does not exist" in capsys.readouterr().err and not out.exists()
    with pytest.raises(SystemExit):
        main(["--tracking-uri", store.uri, "--sweep", "x' OR '1", "--out", str(out)])
    assert "without quotes" in capsys.readouterr().err and not out.exists()
    (tmp_path / "file").write_text("")
    with pytest.raises(SystemExit):
        main(["--tracking-uri", store.uri, "--out", str(tmp_path / "file")])


def test_no_usable_runs_is_an_error_with_notes(store, tmp_path):
    with pytest.raises(AnalysisError, match="no usable training runs"):
        analyse(store.client, Query("empty"), tmp_path)
    assert "none" in (tmp_path / "notes.md").read_text()
    n = len(
        store.client.search_runs(
            [store.client.get_experiment_by_name("empty").experiment_id], run_view_type=ViewType.ALL
        )
    )
    assert n == 0  # nothing logged for an empty analysis


def test_pairs_cover_three_way_comparisons(store, tmp_path):
    # Table 16 compares three morphologies within an experiment: every pair gets a row.

    groups = {
        Group("exp2", "neat", m): [
            RunRecord(f"{m}{i}", Group("exp2", "neat", m), str(i), "FINISHED", 0, float(v), {})
            for i, v in enumerate(values)
        ]
        for m, values in [("khepera", [1, 2, 3]), ("a/exp2-best.json", [2, 3, 4]), ("b.json", [5, 6, 8])]
    }
    rows = pvalue_rows(groups, Notes())
    assert len(rows) == 3
    assert {(r["a"], r["b"]) for r in rows} == set(itertools.combinations([g.label for g in groups], 2))
    assert "neat (exp2-best)" in {r["a"] for r in rows} | {r["b"] for r in rows}


def test_table_15_khepera_beside_the_fixed_morphology_sweep(store, tmp_path):
    out = tmp_path / "t15"
    argv = ["--tracking-uri", store.uri, "--out", str(out), "--no-log"]
    assert main([*argv, "--sweep", "grid", "--sweep", "fixed", "--method", "neat"]) == 0
    rows = {(r["experiment"], r["morphology"]): int(r["runs"]) for r in read_csv(out / "summary.csv")}
    assert rows == {
        ("exp1", "khepera"): 2,
        ("exp2", "khepera"): 5,
        ("exp2", "morphologies/exp2-best.json"): 3,
    }
    (pair,) = read_csv(out / "pvalues.csv")
    assert {pair["a"], pair["b"]} == {"neat (khepera)", "neat (exp2-best)"}


#: (method, seed) -> (best-fitness curve, final held-out score or None) of a study that scored held-out
HELDOUT_RUNS = {
    ("neat", "0"): ([60, 100.0], 70.0),
    ("neat", "1"): ([50, 98.0], 66.5),
    ("neat", "2"): ([70, 99.0], 72.25),
    ("neatm", "0"): ([40, 90.0], 88.0),
    ("neatm", "1"): ([45, 91.0], 85.0),
    ("neatm", "2"): ([30, 89.0], 90.5),
    ("neatm", "3"): ([35, 95.0], None),  # an older run that logged no held-out score
}


def test_tables_13_and_14_on_the_held_out_score(store, tmp_path):
    exp_id = store.client.create_experiment("heldout", artifact_location=(tmp_path / "art").as_uri())
    for (method, seed), (curve, heldout) in HELDOUT_RUNS.items():
        log_run(store.client, exp_id, "exp2", method, seed, curve, heldout=heldout)
    result = analyse(store.client, Query(experiment="heldout"), tmp_path / "out", log=False)
    training = {r["method"]: r for r in read_csv(tmp_path / "out" / "summary.csv")}
    heldout = {r["method"]: r for r in read_csv(tmp_path / "out" / "summary_heldout.csv")}
    assert float(training["neat"]["mean"]) == pytest.approx(99.0)  # the report's table: training scores
    assert float(heldout["neat"]["mean"]) == pytest.approx(np.mean([70.0, 66.5, 72.25]))
    assert (int(training["neatm"]["runs"]), int(heldout["neatm"]["runs"])) == (4, 3)
    (pair,) = read_csv(tmp_path / "out" / "pvalues_heldout.csv")
    expected = stats.ttest_ind([70.0, 66.5, 72.25], [88.0, 85.0, 90.5]).pvalue
    assert float(pair["student_p"]) == pytest.approx(expected)
    assert "exp2/neatm (minimal): 1 run(s) logged no held-out score" in result.notes.lines
    tables = (tmp_path / "out" / "tables.md").read_text()
    assert "Held-out fitness per run" in tables and "Best fitness per run" in tables
