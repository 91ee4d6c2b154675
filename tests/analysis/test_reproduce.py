"""The reproduction page and the sensitivity table on a tiny real study: the sweep file run through the
trainer's CLI (both set-ups x both methods x 2 seeds, scale=tiny), then every figure the page prints
checked against a recomputation straight from the store and from neatm's evaluator."""

from __future__ import annotations

import json
import math
import os
import statistics
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from mlflow.tracking import MlflowClient
from scipy import stats

from analysis import reproduce, sensitivity
from neatm.evaluate import GenomeDecoder, make_evaluator
from neatm.morph.genes import SENSOR_CODEC
from neatm.neat.serialization import load_genome
from neatm.train.config import to_train_config

ROOT = Path(__file__).resolve().parents[2]
SWEEP = "tiny-reproduce"
SWITCHES = ("shuffled_order", "sigmoid_slope")


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> tuple[str, MlflowClient]:
    root = tmp_path_factory.mktemp("study")
    uri = f"sqlite:///{root / 'mlflow.db'}"
    command = [
        sys.executable, "-m", "neatm.train", "-m", "-cd", str(ROOT / "sweeps"), "-cn", "reproduce_exp1",
        "setup=original,report", "method=neat,neatm", "seed=0,1", "scale=tiny", "generations=2",
        "task.max_steps=300", "neat.population_size=8", "evaluator=serial", "evaluator.runs=2",
        "replay.enabled=false", f"tracking.sweep={SWEEP}", f"hydra.sweep.dir={root / 'multirun'}",
    ]  # fmt: skip
    env = {**os.environ, "MLFLOW_TRACKING_URI": uri, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(command, cwd=root, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return uri, MlflowClient(tracking_uri=uri)


def finished_runs(client: MlflowClient) -> list:
    exp = client.get_experiment_by_name("neatm").experiment_id
    return [r for r in client.search_runs([exp], f"tags.sweep = '{SWEEP}'") if not r.data.tags.get("kind")]


def parse_table(md: str, header_start: str) -> dict[str, list[str]]:
    """The Markdown table whose header starts with ``header_start``: first cell -> the other cells."""
    lines = md.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(header_start))
    rows = {}
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[cells[0]] = cells[1:]
    rows["header"] = [c.strip() for c in lines[start].strip("|").split("|")][1:]
    return rows


def sample(client: MlflowClient, setup: str, method: str, metric: str) -> list[float]:
    runs = [
        r for r in finished_runs(client) if (r.data.tags["setup"], r.data.tags["method"]) == (setup, method)
    ]
    return [r.data.metrics[metric] for r in runs]


def heldout_score(config: dict, genome_path: Path, **sim_changes) -> float:
    c = to_train_config(config)
    c.evaluator.backend = "serial"
    sim = c.sim.replace(**sim_changes)
    champion = load_genome(genome_path, SENSOR_CODEC)
    with make_evaluator(c.evaluator, c.task, sim, c.seed, GenomeDecoder.for_run(c.neat, c.evaluator)) as ev:
        return float(ev.evaluate_heldout([champion]).fitness[0])


def test_the_page_recomputes_from_the_store(study, tmp_path, capsys):
    uri, client = study
    runs = finished_runs(client)
    assert len(runs) == 8 and all(r.info.status == "FINISHED" for r in runs)
    # every run says how to run it again: the sweep file and its own swept values
    for r in runs:
        t = r.data.tags
        assert t["command"].startswith("python -m neatm.train -cd ")
        assert f"setup={t['setup']}" in t["command"] and f"seed={t['seed']}" in t["command"]

    out = tmp_path / "docs" / "reproduction.md"
    assert reproduce.main(["--tracking-uri", uri, "--sweep", SWEEP, "--out", str(out)]) == 0
    md = out.read_text()
    assert (tmp_path / "docs" / "reproduction" / "fitness.png").stat().st_size > 10_000
    assert "Not measured yet" in md  # no sensitivity run yet

    table = parse_table(md, "| | report NEAT-M")
    columns = table["header"]
    assert columns[:2] == ["report NEAT-M", "report NEAT"]
    assert table["training max"][:2] == ["112.63", "113.59"]  # table 13, exp1
    for setup in ("original", "report"):
        for method, name in (("neat", "NEAT"), ("neatm", "NEAT-M")):
            col = columns.index(f"{name}, setup={setup}")
            for score, metric in (("training", "final_best_fitness"), ("heldout", "heldout_fitness")):
                values = sample(client, setup, method, metric)
                assert table[f"{score} runs"][col] == "2"
                assert float(table[f"{score} mean"][col]) == pytest.approx(statistics.mean(values), abs=0.006)
                assert float(table[f"{score} max"][col]) == pytest.approx(max(values), abs=0.006)
                assert float(table[f"{score} min"][col]) == pytest.approx(min(values), abs=0.006)
                sd = float(table[f"{score} sd"][col])
                assert sd == pytest.approx(statistics.stdev(values), abs=0.006)

    tests = parse_table(md, "| set-up | score")
    lines = [line for line in md.splitlines() if line.startswith("| original | training")]
    assert len(lines) == 1
    a = sample(client, "original", "neatm", "final_best_fitness")
    b = sample(client, "original", "neat", "final_best_fitness")
    cells = [c.strip() for c in lines[0].strip("|").split("|")]
    student = cells[6]
    if statistics.pstdev(a) + statistics.pstdev(b) > 0:
        expected = stats.ttest_ind(a, b, equal_var=True).pvalue
        assert float(student) == pytest.approx(expected, rel=5e-3)
    else:
        assert student == "n/a"
    assert tests["report (table 14)"][5] == "0.17"

    # neatm against the report's ten runs: Welch's test from table 13's summary, Fisher's on convergence
    against = parse_table(md, "| case | runs | mean | report's mean")
    for setup in ("original", "report"):
        for method, name, mean, sd in (("neat", "NEAT", 111.57, 1.03), ("neatm", "NEAT-M", 110.93, 0.94)):
            row = against[f"{name}, setup={setup}"]
            values = sample(client, setup, method, "final_best_fitness")
            welch = stats.ttest_ind_from_stats(
                statistics.mean(values), statistics.stdev(values), len(values), mean, sd, 10, equal_var=False
            ).pvalue
            assert float(row[4]) == pytest.approx(welch, rel=5e-3)
            converged = sum(
                r.data.metrics["converged"] > 0.5
                for r in finished_runs(client)
                if (r.data.tags["setup"], r.data.tags["method"]) == (setup, method)
            )
            assert row[5] == f"{converged} of {len(values)}"
            fisher = stats.fisher_exact([[converged, len(values) - converged], [10, 0]]).pvalue
            assert float(row[7]) == pytest.approx(fisher, rel=5e-3)
    for r in runs:
        assert r.data.tags["command"] in md


@pytest.mark.slow  # 32 held-out scores of 8 champions and two direct re-scores: 2-4 minutes on 2 cores
def test_the_sensitivity_table_recomputes_with_the_evaluator(study, tmp_path, capsys):
    uri, client = study
    args = ["--tracking-uri", uri, "--sweep", SWEEP, "--workers", "2"]
    args += [a for s in SWITCHES for a in ("--switch", s)]
    assert sensitivity.main(args) == 0
    assert "8 champions, 32 scores to measure" in capsys.readouterr().out  # training, held-out, 2 switches
    assert sensitivity.main(args) == 0  # logged as it went: nothing is measured twice
    assert "8 champions, 0 scores to measure" in capsys.readouterr().out

    out = tmp_path / "reproduction.md"
    assert reproduce.main(["--tracking-uri", uri, "--sweep", SWEEP, "--out", str(out)]) == 0
    md = out.read_text()
    assert "differs from the logged" not in md  # the champions' re-scores equal what their runs logged
    assert f"Measured by `python -m analysis.sensitivity --sweep {SWEEP}` (code `" in md
    table = parse_table(md, "| switch |")
    cases = table["header"][1:]
    # The shuffled order, flipped by hand with neatm's own evaluator, for both setup=original NEAT champions.
    deltas = []
    for r in finished_runs(client):
        if (r.data.tags["setup"], r.data.tags["method"]) != ("original", "neat"):
            continue
        config = yaml.safe_load(
            Path(client.download_artifacts(r.info.run_id, "config.yaml", str(tmp_path))).read_text()
        )
        genome = Path(client.download_artifacts(r.info.run_id, "best/genome.json", str(tmp_path)))
        json.loads(genome.read_text())  # a readable artifact
        base = heldout_score(config, genome)
        assert base == pytest.approx(r.data.metrics["heldout_fitness"], abs=1e-9)
        deltas.append(heldout_score(config, genome, drive={"shuffled_order": False}) - base)
    cell = table["`shuffled_order`"][1 + cases.index("NEAT, setup=original")]
    assert float(cell.split()[0]) == pytest.approx(statistics.mean(deltas), abs=0.006)
    assert f"(n={len(deltas)})" in cell
    if len(set(deltas)) > 1:
        assert float(cell.split()[2]) == pytest.approx(statistics.stdev(deltas), abs=0.006)
    assert not math.isnan(float(cell.split()[0]))
