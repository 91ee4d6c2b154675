import pytest

from analysis.runs import AnalysisError, Query
from analysis.select_morphology import main, select
from neatm.sim.morphology import Morphology, get_morphology


def test_round_trip_to_the_file_a_fixed_morphology_sweep_loads(store, tmp_path, capsys):
    out = tmp_path / "exp2-best.json"
    assert main(["--case", "exp2", "--out", str(out), "--tracking-uri", store.uri, "--sweep", "grid"]) == 0
    loaded = get_morphology(str(out))  # how a sweep's morphology=<path> is resolved
    assert loaded.sensors == store.best_exp2.sensors
    assert loaded.name == "exp2-best"
    text = capsys.readouterr().out
    assert "best fitness 100.41" in text and "seed 2" in text
    # The failed exp2 NEAT-M run (and the restarted seed's first run) are reported, not chosen.
    assert "status FAILED" in text and "superseded" in text


def test_falls_back_to_the_next_best_run_with_a_morphology(store):
    sel = select(store.client, "exp1", Query(sweeps=("grid",)), name="m1")
    assert sel.run.final_best == pytest.approx(111.2)  # the best run (112.6) has no artifact
    assert sel.morphology == Morphology(store.second_exp1.sensors, "m1")
    assert any("no usable best/morphology.json" in line for line in sel.notes.lines)


def test_no_neatm_runs_is_a_clear_error(store, tmp_path, capsys):
    with pytest.raises(AnalysisError, match="no usable neatm runs of 'exp9'"):
        select(store.client, "exp9", Query())
    out = tmp_path / "x.json"
    assert main(["--case", "exp9", "--out", str(out), "--tracking-uri", store.uri]) == 1
    assert "no usable neatm runs" in capsys.readouterr().err and not out.exists()


def test_bad_output_paths_are_refused_before_reading(store, tmp_path):
    with pytest.raises(SystemExit):
        main(["--case", "exp2", "--out", str(tmp_path), "--tracking-uri", store.uri])
    with pytest.raises(SystemExit):
        main(["--case", "exp2", "--out", str(tmp_path / "no" / "x.json"), "--tracking-uri", store.uri])
