"""A small MLflow study written with real MLflow on a temporary sqlite store, following the tracking
contract (docs/INTERFACES.md), with the awkward runs a real study has: still running, failed, no metrics,
no final metric, a restarted seed, untagged, and groups with fewer than 3 runs."""

from __future__ import annotations

import json
from dataclasses import dataclass

import pytest
from mlflow.entities import Metric, Param
from mlflow.tracking import MlflowClient

from neatm.sim.morphology import KHEPERA, MINIMAL, Morphology, Sensor, SensorType

BEST_EXP2 = Morphology(
    (Sensor(SensorType.IR, 0.5, 0.2), Sensor(SensorType.ULTRASONIC, -2.0, -0.4)), "evolved"
)
SECOND_EXP1 = Morphology((Sensor(SensorType.IR, 1.0),), "second")

#: Best-fitness curves per (experiment, method, seed) of the usable "grid" runs; the final best is the max.
CURVES = {
    ("exp2", "neatm", "0"): [50, 70, 80, 78, 79],
    ("exp2", "neatm", "1"): [60, 62, 90, 91, 88],
    ("exp2", "neatm", "2"): [40, 55, 61, 100.41, 99],
    ("exp2", "neatm", "3"): [30, 85, 84, 83, 82],
    ("exp2", "neat", "0"): [70, 95, 93, 94, 92],
    ("exp2", "neat", "1"): [80, 81, 99, 98, 97],
    ("exp2", "neat", "2"): [90, 100, 107.54, 105, 101],
    ("exp2", "neat", "3"): [60, 78.67, 70, 71, 72],
    # Converged early, at different generations: the curves have different lengths.
    ("exp1", "neatm", "0"): [100, 110.5],
    ("exp1", "neatm", "1"): [90, 105, 108, 112.6],
    ("exp1", "neatm", "2"): [95, 111.2, 110.1],
    ("exp1", "neat", "0"): [108, 113.59],
    ("exp1", "neat", "1"): [99, 105, 110.31],
}
#: Finished, with a best_fitness history but no final_best_fitness metric: its best counts.
NO_FINAL = ("exp2", "neat", "5")
NO_FINAL_CURVE = [60, 88.5, 80]


@pytest.fixture(scope="session")
def finals() -> dict[tuple[str, str], list[float]]:
    """The expected table-13 sample of each (experiment, method) group."""
    out: dict[tuple[str, str], list[float]] = {}
    for (exp, method, _), curve in [*CURVES.items(), (NO_FINAL, NO_FINAL_CURVE)]:
        out.setdefault((exp, method), []).append(float(max(curve)))
    return out


@dataclass(frozen=True)
class Store:
    uri: str
    client: MlflowClient
    experiment: str
    ids: dict[str, str]  # name of a special run -> run id
    best_exp2: Morphology = BEST_EXP2
    second_exp1: Morphology = SECOND_EXP1


def log_run(
    client: MlflowClient,
    exp_id: str,
    experiment: str | None,
    method: str,
    seed: str,
    curve: list[float] | None,
    *,
    final: bool = True,
    status: str = "FINISHED",
    sweep: str = "grid",
    morphology: Morphology | None = None,
    morphology_tag: str | None = None,
    params: dict[str, str] | None = None,
    start_time: int | None = None,
    heldout: float | None = None,
) -> str:
    tags = {"method": method, "seed": seed, "sweep": sweep, "scale": "quick"}
    tags["morphology"] = morphology_tag or ("minimal" if method == "neatm" else "khepera")
    if experiment is not None:
        tags["experiment"] = experiment
    run_id = client.create_run(exp_id, start_time=start_time, tags=tags).info.run_id
    if curve:
        metrics = []
        for g, value in enumerate(curve):
            share = min(1.0, 0.1 * g)
            metrics += [
                Metric("best_fitness", value, 0, g),
                Metric("best_so_far", max(curve[: g + 1]), 0, g),
                Metric("coop_share", share, 0, g),
                Metric("best_coop_share", share / 2, 0, g),
            ]
        if heldout is not None:  # an earlier held-out score, then the final one (the one that counts)
            metrics += [
                Metric("heldout_fitness", 0.0, 0, 0),
                Metric("heldout_fitness", heldout, 0, len(curve) - 1),
            ]
        if final:
            metrics += [
                Metric("final_best_fitness", max(curve), 0, len(curve) - 1),
                Metric("generations", len(curve), 0, len(curve) - 1),
            ]
        client.log_batch(run_id, metrics=metrics)
    config = {"seed": seed, "generations": "5", "neat.population_size": "20", "tracking.sweep": sweep}
    config.update(params or {})
    client.log_batch(run_id, params=[Param(k, v) for k, v in config.items()])
    if morphology is not None:
        client.log_text(run_id, json.dumps(morphology.to_dict()), "best/morphology.json")
    if status != "RUNNING":
        client.set_terminated(run_id, status)
    return run_id


@pytest.fixture(scope="session")
def store(tmp_path_factory) -> Store:
    root = tmp_path_factory.mktemp("mlflow")
    uri = f"sqlite:///{root / 'mlflow.db'}"
    client = MlflowClient(tracking_uri=uri)
    exp_id = client.create_experiment("neatm", artifact_location=(root / "artifacts").as_uri())
    ids = {}
    # The restarted seed: an earlier run of exp2/neatm seed 0 with a far better score that must not count.
    ids["superseded"] = log_run(client, exp_id, "exp2", "neatm", "0", [99, 150], start_time=1)
    for (exp, method, seed), curve in CURVES.items():
        if (exp, method, seed) == ("exp2", "neatm", "2"):
            morph = BEST_EXP2
        elif (exp, method, seed) == ("exp1", "neatm", "2"):
            morph = SECOND_EXP1
        elif (exp, method, seed) == ("exp1", "neatm", "1"):
            morph = None  # exp1's best NEAT-M run lost its morphology artifact
        else:
            morph = MINIMAL if method == "neatm" else KHEPERA
        log_run(client, exp_id, exp, method, seed, curve, morphology=morph, start_time=1000)
    ids["no_final"] = log_run(client, exp_id, *NO_FINAL, NO_FINAL_CURVE, final=False, morphology=KHEPERA)
    ids["running"] = log_run(client, exp_id, "exp1", "neat", "2", [100, 120], final=False, status="RUNNING")
    ids["failed"] = log_run(client, exp_id, "exp2", "neatm", "4", [10, 20], status="FAILED")
    ids["no_metrics"] = log_run(client, exp_id, "exp2", "neat", "4", None)
    ids["untagged"] = log_run(client, exp_id, None, "neat", "7", [1, 2])
    # A smoke-test run with another config in the same experiment, outside the sweeps.
    log_run(client, exp_id, "exp2", "neat", "9", [5, 6], sweep="smoke", params={"generations": "2"})
    # Another sweep: one run per method, so its t-test is undefined.
    log_run(client, exp_id, "exp3", "neatm", "0", [40, 50], sweep="followup", morphology=MINIMAL)
    log_run(client, exp_id, "exp3", "neat", "0", [45, 60], sweep="followup", morphology=KHEPERA)
    # The fixed-morphology follow-up: NEAT on a morphology file, its own sweep.
    for seed, curve in enumerate([[70, 90.6], [80, 85], [60, 96.2]]):
        log_run(
            client,
            exp_id,
            "exp2",
            "neat",
            str(seed),
            curve,
            sweep="fixed",
            morphology=BEST_EXP2,
            morphology_tag="morphologies/exp2-best.json",
        )
    client.create_experiment("empty", artifact_location=(root / "empty").as_uri())
    return Store(uri, client, "neatm", ids)
