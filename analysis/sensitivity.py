"""``python -m analysis.sensitivity``: which of a set-up's quirks carry its champions' scores.

Evaluation only, no evolution. Each training run's final champion (its ``best/genome.json`` and
``config.yaml`` artifacts) is scored
(a) on its training layouts: the generation it was first scored in, which reproduces its training score;
(b) on the run's held-out layouts, which reproduces its ``heldout_fitness``;
(c) on the same held-out layouts with one *switch* flipped at a time from its set-up's value to the other
    set-up's (``setup=original`` <-> ``setup=report``).

A switch is a named group of the config fields that differ between the two set-ups and change behaviour
(the world's ``sim.*`` fields and the decoder's), found by composing both set-ups with Hydra and comparing
them field by field (``SWITCHES`` names the groups; a differing field no group names is a switch of its
own, so nothing is left out silently). A flip the config refuses (a combination the world cannot run) is
recorded with its reason instead of a score.

Every score is logged as soon as it is known, on one MLflow run per training run and code version (tags
``kind=sensitivity``, ``source_run``), so an interrupted study goes on where it stopped and
``python -m analysis.reproduce`` reads the table from the store.
"""

from __future__ import annotations

import argparse
import fnmatch
import math
import sys
import tempfile
import time
from collections.abc import Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from mlflow.entities import Metric, Param
from mlflow.exceptions import MlflowException
from mlflow.tracking import MlflowClient
from omegaconf import OmegaConf

from analysis.runs import (
    AnalysisError,
    Notes,
    Query,
    RunRecord,
    command_parser,
    find_experiment,
    load_runs,
    run_command,
    search_all,
)
from analysis.stats import summarise
from neatm.track.mlflow_tracker import code_version, flatten

SETUPS = ("original", "report")
KIND = "sensitivity"
TRAINING, HELDOUT = "training", "heldout"
CONF_DIR = Path(__file__).resolve().parents[1] / "conf"
#: The fields that change what a champion does: the world's, and how its genome becomes a network.
BEHAVIOUR_FIELDS = ("sim.*", "neat.sigmoid_slope", "neat.activation_cycles", "evaluator.stateful")
#: Named switches: id -> (what it is, the fields it flips together). Fields that only make sense together
#: flip together (the force drive with the robots' ground friction it works against; the weld with its
#: force limit). A pattern with no dot is a world field's name (fnmatch), in whichever part of ``sim`` holds
#: it; one with dots is a whole dotted key.
SWITCHES: dict[str, tuple[str, tuple[str, ...]]] = {
    "drive": (
        "drive model: force per wheel with ramp, damping and the robots' ground friction, or kinematic",
        (
            "drive",
            "model",
            "axle_length",
            "ramp_*",
            "forward_damping*",
            "spin_cut",
            "robot_friction_*",
            "robot_spin_friction_*",
        ),
    ),
    "shuffled_order": ("MASON's shuffled update order", ("shuffled_order",)),
    "physics_rate": (
        "physics steps per control step and solver iterations",
        ("physics_hz", "solver_iterations"),
    ),
    "rotation_cap": ("JBox2D's cap on rotation per step", ("max_rotation",)),
    "resource_friction": (
        "resources' ground friction (static and kinetic, and when static applies)",
        ("resource_friction_*", "resource_spin_friction_*", "static_*"),
    ),
    "restitution": ("bounciness of robots, resources and walls", ("*_restitution",)),
    "placement_quirk": ("the original's placement wall quirk", ("placement_wall_quirk",)),
    "pickup_field": (
        "where the pickup field is and how aligned a robot must be",
        ("pickup_in_front", "pickup_skin", "pickup_alignment", "pickup_depth", "pickup_width"),
    ),
    "joint": (
        "how a carrier holds its resource (weld or tow bar) and the hold's force limit",
        ("joint", "pickup_max_force"),
    ),
    "weld_bounce": ("the welded pair as JBox2D's solver leaves it (separating)", ("weld_bounce",)),
    "steering": ("how a carrier is steered home (quadrant rule or turn to target)", ("steering",)),
    "sensor_field": ("sensor fields as triangles or cones", ("sensor_field",)),
    "resource_sensing": ("how resources are read (three rays or exact nearest point)", ("resource_sensing",)),
    "robot_sensing": ("how robots are read", ("robot_sensing",)),
    "wall_sensing": ("how walls are read", ("wall_sensing",)),
    "stale_contacts": ("what is in a field decided before the step", ("stale_contacts",)),
    "sigmoid_slope": (
        "the networks' sigmoid slope (4.9 as coded, 4.924273 as Encog's default)",
        ("neat.sigmoid_slope",),
    ),
}


def matches(key: str, pattern: str) -> bool:
    """Whether dotted config ``key`` is ``pattern`` (see SWITCHES)."""
    if "." in pattern:
        return fnmatch.fnmatchcase(key, pattern)
    return key.startswith("sim.") and fnmatch.fnmatchcase(key.rsplit(".", 1)[1], pattern)


class FlipError(ValueError):
    """A switch whose flipped config the schema refuses."""


@dataclass(frozen=True)
class Switch:
    id: str
    description: str
    #: dotted key -> (the champion's value, the other set-up's value)
    changes: dict[str, tuple[Any, Any]]

    def summary(self) -> str:
        return "; ".join(f"{k}: {_show(a)} -> {_show(b)}" for k, (a, b) in self.changes.items())


def _show(value: Any) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)


def composed_config(setup: str, experiment: str, method: str) -> dict[str, Any]:
    """The whole config of a run of ``setup`` (conf/setup), as the trainer composes it."""
    from hydra import compose, initialize_config_dir

    from neatm.train.config import to_container, to_train_config

    overrides = [f"+experiment={experiment}", f"method={method}", f"setup={setup}"]
    with initialize_config_dir(str(CONF_DIR), version_base="1.3"):
        return to_container(to_train_config(compose("config", overrides=overrides)))


def _behaviour(keys: Iterable[str]) -> list[str]:
    return [k for k in keys if any(fnmatch.fnmatchcase(k, p) for p in BEHAVIOUR_FIELDS)]


def switches(config: dict[str, Any], other: dict[str, Any]) -> list[Switch]:
    """The named switches between a champion's ``config`` and the ``other`` set-up's, in SWITCHES order, then
    one per differing field that no switch names."""
    mine, theirs = flatten(config), flatten(other)
    differing = [k for k in _behaviour(sorted(set(mine) | set(theirs))) if mine.get(k) != theirs.get(k)]

    def value(tree: dict[str, Any], key: str) -> Any:
        return OmegaConf.select(OmegaConf.create(tree), key)

    out, taken = [], set()
    named = [(sid, desc, pats) for sid, (desc, pats) in SWITCHES.items()]
    named += [(k, f"the field {k}", (k,)) for k in differing]  # the leftovers, matched last
    for sid, desc, patterns in named:
        keys = [k for k in differing if k not in taken and any(matches(k, p) for p in patterns)]
        if keys:
            taken.update(keys)
            out.append(Switch(sid, desc, {k: (value(config, k), value(other, k)) for k in keys}))
    return out


def flipped(config: dict[str, Any], switch: Switch) -> dict[str, Any]:
    """``config`` with ``switch`` set to the other set-up's values, checked by the schema."""
    from neatm.train.config import ConfigError, to_container, to_train_config

    tree = OmegaConf.create(config)
    for key, (_, theirs) in switch.changes.items():
        OmegaConf.update(tree, key, theirs, force_add=True)
    try:
        return to_container(to_train_config(tree))
    except ConfigError as e:
        raise FlipError(str(e)) from None


def score(config: dict[str, Any], genome: dict[str, Any], generation: int | None) -> float:
    """The genome's fitness under ``config``: on generation ``generation``'s layouts, or (None) on the run's
    held-out layouts. In this process (a pool worker), one single-threaded unit."""
    from neatm.evaluate import GenomeDecoder, make_evaluator
    from neatm.morph.genes import SENSOR_CODEC
    from neatm.neat.serialization import genome_from_dict
    from neatm.train.config import to_train_config

    tree = OmegaConf.create(config)
    OmegaConf.update(tree, "evaluator.backend", "serial")
    OmegaConf.update(tree, "evaluator.progress", False)
    c = to_train_config(tree)
    champion = genome_from_dict(genome, SENSOR_CODEC)
    decoder = GenomeDecoder.for_run(c.neat, c.evaluator)
    with make_evaluator(c.evaluator, c.task, c.sim, c.seed, decoder) as evaluator:
        result = (
            evaluator.evaluate_heldout([champion])
            if generation is None
            else evaluator.evaluate([champion], generation)
        )
    return float(result.fitness[0])


@dataclass
class Champion:
    """A training run's final best genome and how to score it."""

    run: RunRecord
    config: dict[str, Any]
    genome: dict[str, Any]
    #: The generation it was first scored in (its training layouts).
    generation: int
    setup: str
    other: str
    switches: list[Switch] = field(default_factory=list)


def setup_of(run: RunRecord) -> str | None:
    """``original`` or ``report`` when the run's world and protocol are one set-up's, else None."""
    g = run.group
    return g.world if g.world == g.protocol and g.world in SETUPS else None


def first_generation(run: RunRecord) -> int:
    """Where the run's best was first scored: the first generation whose best equals the final best."""
    best = run.curves["best_fitness"]
    hits = np.flatnonzero(np.isclose(best, run.final_best, rtol=0, atol=1e-9))
    if hits.size == 0:
        raise AnalysisError(f"{run}: no generation's best equals its final best {run.final_best}")
    return int(hits[0])


def load_champion(client: MlflowClient, run: RunRecord, notes: Notes) -> Champion | None:
    from neatm.train.config import to_container, to_train_config

    setup = setup_of(run)
    if setup is None:
        notes.add(
            f"{run}: left out, world {run.group.world} and protocol {run.group.protocol} are no one set-up"
        )
        return None
    with tempfile.TemporaryDirectory() as tmp:
        try:
            config = yaml.safe_load(
                Path(client.download_artifacts(run.run_id, "config.yaml", tmp)).read_text()
            )
            genome = yaml.safe_load(
                Path(client.download_artifacts(run.run_id, "best/genome.json", tmp)).read_text()
            )
        except (MlflowException, OSError) as e:
            notes.add(
                f"{run}: left out, no config.yaml or best/genome.json artifact ({str(e).splitlines()[0]})"
            )
            return None
    other = SETUPS[1 - SETUPS.index(setup)]
    # Every field, the ones the run's code version had no name for at their defaults, so that both
    # set-ups are compared over the same keys.
    config = to_container(to_train_config(config))
    champion = Champion(run, config, genome["genome"], first_generation(run), setup, other)
    champion.switches = switches(config, composed_config(other, run.group.experiment, run.group.method))
    return champion


def sensitivity_runs(client: MlflowClient, query: Query) -> dict[str, Any]:
    """The newest sensitivity run of each training run: source run id -> MLflow Run."""
    exp_id = find_experiment(client, query.experiment)
    found: dict[str, Any] = {}
    for run in search_all(client, exp_id, f"tags.kind = '{KIND}'"):
        if query.sweeps and run.data.tags.get("sweep") not in query.sweeps:
            continue
        if query.methods and run.data.tags.get("method") not in query.methods:
            continue
        source = run.data.tags.get("source_run", "")
        if source and (source not in found or run.info.start_time > found[source].info.start_time):
            found[source] = run
    return found


def _open_run(client: MlflowClient, exp_id: str, champion: Champion, existing) -> tuple[str, set[str]]:
    """This code version's sensitivity run of ``champion`` (resumed if it exists) and the scores it holds."""
    version = code_version()
    if existing is not None and existing.data.tags.get("git_commit") == version["git_commit"]:
        return existing.info.run_id, set(existing.data.metrics) | {
            k.removeprefix("refused/") for k in existing.data.params if k.startswith("refused/")
        }
    r = champion.run
    tags = {
        "kind": KIND,
        "source_run": r.run_id,
        "sweep": r.tags.get("sweep", ""),
        "experiment": r.group.experiment,
        "method": r.group.method,
        "setup": champion.setup,
        "seed": r.seed,
        "mlflow.runName": f"sensitivity-{r.group.experiment}-{r.group.method}-{champion.setup}-s{r.seed}",
        **version,
    }
    run_id = client.create_run(exp_id, tags=tags).info.run_id
    params = [Param("training_generation", str(champion.generation)), Param("flipped_to", champion.other)]
    params += [Param(f"switch/{s.id}", s.summary()[:6000]) for s in champion.switches]
    client.log_batch(run_id, params=params)
    return run_id, set()


def measure(
    client: MlflowClient, query: Query, workers: int, notes: Notes, only: tuple[str, ...] = ()
) -> dict[str, str]:
    """Score every champion the query selects on everything not yet logged (of the switches ``only``
    names, if any); training run id -> its sensitivity run id."""
    runs = load_runs(client, query, notes)
    if not runs:
        raise AnalysisError(f"no usable training runs in {query}")
    exp_id = find_experiment(client, query.experiment)
    existing = sensitivity_runs(client, query)
    champions = [c for c in (load_champion(client, r, notes) for r in runs) if c is not None]
    jobs, ids = [], {}
    for c in champions:
        run_id, done = _open_run(client, exp_id, c, existing.get(c.run.run_id))
        ids[c.run.run_id] = run_id
        wanted = [(TRAINING, c.config, c.generation), (HELDOUT, c.config, None)]
        for s in c.switches:
            if only and s.id not in only:
                continue
            try:
                wanted.append((f"{HELDOUT}/{s.id}", flipped(c.config, s), None))
            except FlipError as e:
                if s.id not in done:
                    client.log_param(run_id, f"refused/{s.id}", str(e)[:6000])
        jobs += [(run_id, key, cfg, c.genome, gen) for key, cfg, gen in wanted if key not in done]
    print(
        f"analysis.sensitivity: {len(champions)} champions, {len(jobs)} scores to measure, {workers} workers"
    )
    start, finished = time.perf_counter(), 0
    with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
        futures = {
            pool.submit(score, cfg, genome, gen): (run_id, key) for run_id, key, cfg, genome, gen in jobs
        }
        for future in as_completed(futures):
            run_id, key = futures[future]
            client.log_batch(run_id, metrics=[Metric(key, future.result(), int(time.time() * 1000), 0)])
            finished += 1
            elapsed = time.perf_counter() - start
            eta = elapsed / finished * (len(jobs) - finished)
            print(
                f"  {finished}/{len(jobs)} {key} of {run_id[:8]}: {future.result():.2f} (eta {eta:.0f} s)",
                flush=True,
            )
    for run_id in ids.values():
        client.set_terminated(run_id)
    return ids


@dataclass(frozen=True)
class Row:
    """One switch in one case (set-up x method): the change of held-out score it makes, over champions."""

    case: str
    switch: str
    description: str
    deltas: tuple[float, ...]
    refused: int

    @property
    def n(self) -> int:
        return len(self.deltas)

    @property
    def mean(self) -> float:
        return float(np.mean(self.deltas)) if self.deltas else math.nan

    @property
    def std(self) -> float:
        return summarise(self.deltas).std if self.deltas else math.nan


METHOD_NAMES = {"neat": "NEAT", "neatm": "NEAT-M"}


def case_label(setup: str, method: str) -> str:
    """A case of a study: a method under one set-up ("NEAT-M, setup=original")."""
    return f"{METHOD_NAMES.get(method, method)}, setup={setup}"


def case_of(tags: dict[str, str]) -> str:
    return case_label(tags.get("setup", "?"), tags.get("method", "?"))


def table(found: dict[str, Any], sources: set[str] | None = None) -> list[Row]:
    """The sensitivity table of ``found`` (``sensitivity_runs``): per case and switch, each champion's
    held-out score with the switch flipped minus its held-out score. ``sources``: only these training runs."""
    per: dict[tuple[str, str], dict[str, Any]] = {}
    for source, run in sorted(found.items()):
        if sources is not None and source not in sources:
            continue
        m, params, case = run.data.metrics, run.data.params, case_of(run.data.tags)
        base = m.get(HELDOUT)
        for key in sorted(k.split("/", 1)[1] for k in params if k.startswith("switch/")):
            cell = per.setdefault((case, key), {"deltas": [], "refused": 0})
            if f"refused/{key}" in params:
                cell["refused"] += 1
            elif base is not None and f"{HELDOUT}/{key}" in m:
                cell["deltas"].append(m[f"{HELDOUT}/{key}"] - base)
    order = list(SWITCHES)
    rows = [
        Row(case, sid, SWITCHES.get(sid, (f"the field {sid}",))[0], tuple(c["deltas"]), c["refused"])
        for (case, sid), c in per.items()
    ]
    return sorted(
        rows, key=lambda r: (r.case, order.index(r.switch) if r.switch in order else len(order), r.switch)
    )


def baselines(found: dict[str, Any]) -> dict[str, dict[str, float]]:
    """Each training run's re-scored training and held-out scores in ``found`` (``sensitivity_runs``):
    source run id -> {training, heldout}."""
    return {
        source: {k: run.data.metrics[k] for k in (TRAINING, HELDOUT) if k in run.data.metrics}
        for source, run in found.items()
    }


def markdown(rows: list[Row]) -> str:
    cases = sorted({r.case for r in rows})
    switches_in = list(dict.fromkeys(r.switch for r in rows))
    cell = {(r.case, r.switch): r for r in rows}
    lines = [
        "| switch | what it flips | " + " | ".join(cases) + " |",
        "|---|---|" + "---|" * len(cases),
    ]
    for sid in switches_in:
        desc = next(r.description for r in rows if r.switch == sid)
        cells = []
        for case in cases:
            r = cell.get((case, sid))
            if r is None or (not r.n and not r.refused):
                cells.append("")
            elif not r.n:
                cells.append(f"refused ({r.refused})")
            else:
                spread = f" +- {r.std:.2f}" if r.n > 1 else ""
                extra = f", {r.refused} refused" if r.refused else ""
                cells.append(
                    f"{r.mean:+.2f}{spread} [{min(r.deltas):+.2f}, {max(r.deltas):+.2f}] (n={r.n}{extra})"
                )
        lines.append(f"| `{sid}` | {desc} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def parse_args(argv: list[str] | None) -> tuple[argparse.Namespace, Query]:
    p = command_parser("analysis.sensitivity", __doc__)
    p.add_argument("--method", action="append", default=[], help="only this method (repeatable)")
    p.add_argument(
        "--workers", type=int, default=0, help="processes scoring in parallel (default: one per core)"
    )
    p.add_argument(
        "--switch", action="append", default=[], help="only this switch (repeatable; see --list for the ids)"
    )
    p.add_argument("--list", action="store_true", help="print each champion's switches and measure nothing")
    args = p.parse_args(argv)
    if args.workers < 0:
        p.error("--workers must be >= 0")
    unknown = [
        s
        for s in args.switch
        if s not in SWITCHES and not any(fnmatch.fnmatchcase(s, f) for f in BEHAVIOUR_FIELDS)
    ]
    if unknown:
        p.error(f"unknown switch {unknown[0]!r}: one of {', '.join(SWITCHES)} or a config field (sim.*)")
    try:
        query = Query(args.experiment, tuple(args.sweep), tuple(args.method))
    except AnalysisError as e:
        p.error(str(e))
    return args, query


def report(client: MlflowClient, args: argparse.Namespace, query: Query) -> str:
    from neatm.evaluate.evaluator import usable_cores

    notes = Notes()
    if args.list:
        lines = []
        for r in load_runs(client, query, notes):
            c = load_champion(client, r, notes)
            if c is not None:
                lines.append(f"{r} (setup={c.setup}, flipped to {c.other}):")
                lines += [f"  {s.id}: {s.summary()}" for s in c.switches]
        return "\n".join(lines + [notes.markdown()])
    ids = measure(client, query, args.workers or usable_cores(), notes, tuple(args.switch))
    return markdown(table(sensitivity_runs(client, query), set(ids))) + "\n" + notes.markdown()


def main(argv: list[str] | None = None) -> int:
    return run_command(argv, parse_args, report)


if __name__ == "__main__":
    sys.exit(main())
