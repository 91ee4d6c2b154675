"""conf/ composes for every experiment x method x scale, and bad values are refused before any work."""

from __future__ import annotations

import itertools

import pytest
from hydra.errors import ConfigCompositionException, MissingConfigException

from neatm.sim.config import EXPERIMENTS
from neatm.train import ConfigError, TrainConfig, to_container, to_train_config

from .helpers import CONF, SWEEPS, compose_cfg, train_config

SCALES = sorted(p.stem for p in (CONF / "scale").glob("*.yaml"))


def test_every_scale_file_is_tested():
    assert {"paper", "quick", "tiny"} <= set(SCALES)


@pytest.mark.parametrize(
    ("experiment", "method", "scale"), list(itertools.product(sorted(EXPERIMENTS), ("neat", "neatm"), SCALES))
)
def test_composes(experiment: str, method: str, scale: str):
    config = train_config(f"+experiment={experiment}", f"method={method}", f"scale={scale}")
    assert isinstance(config, TrainConfig)
    assert config.experiment == experiment and config.method == method and config.scale == scale
    # Table 5's resource mix comes with the experiment.
    assert (config.task.n_small, config.task.n_medium, config.task.n_large) == EXPERIMENTS[experiment]
    # NEAT keeps the Khepera morphology; NEAT-M starts minimal and says so to its own config.
    expected_morphology = "khepera" if method == "neat" else "minimal"
    assert config.morphology.name == expected_morphology
    if method == "neatm":
        assert config.morph.start_morphology == "minimal"
    # A config survives the trip through plain values (checkpoints and resumes rely on it).
    assert to_train_config(to_container(config)) == config


def test_paper_scale_is_the_report():
    config = train_config("+experiment=exp2", "method=neatm")
    assert config.scale == "paper"
    assert config.neat.population_size == 100  # table 6
    assert config.generations == 250  # table 12
    assert config.evaluator.runs == 5
    assert config.task.max_steps == 10_000
    assert config.stop_fitness == 110.0


def test_quick_is_smaller_than_paper():
    quick, paper = train_config("+experiment=exp2", "scale=quick"), train_config("+experiment=exp2")
    work = lambda c: c.generations * c.neat.population_size * c.evaluator.runs * c.task.max_steps  # noqa: E731
    assert work(quick) * 100 < work(paper)


def test_morphology_choice():
    assert (
        train_config("+experiment=exp3", "method=neatm", "morphology=khepera").morph.start_morphology
        == "khepera"
    )
    config = train_config("+experiment=exp3", "morphology=file", "morphology.name=m.json")
    assert config.morphology.name == "m.json"


def test_start_morphology_is_chosen_with_morphology_only():
    """morph.start_morphology copies morphology.name for NEAT-M: overriding the copy alone is refused."""
    with pytest.raises(
        ConfigError,
        match=r"^invalid configuration: morph.start_morphology=khepera differs "
        r"from morphology.name=minimal: choose NEAT-M's start morphology with morphology=",
    ):
        train_config("+experiment=exp1", "method=neatm", "morph.start_morphology=khepera")
    agreed = train_config(
        "+experiment=exp1", "method=neatm", "morphology=khepera", "morph.start_morphology=khepera"
    )
    assert agreed == train_config("+experiment=exp1", "method=neatm", "morphology=khepera")


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("neat.population_size=-1", "population_size must be >= 2"),
        ("neat.survival_rate=1.5", "survival_rate must be in [0, 1]"),
        ("morph.max_sensors=0", "max_sensors must be >= 1"),
        ("morph.new_sensor_connection_density=2", "new_sensor_connection_density must be in (0, 1]"),
        ("evaluator.runs=0", "runs must be >= 1"),
        ("evaluator.backend=gpu", "backend must be one of"),
        ("task.max_steps=0", "max_steps"),
        ("generations=0", "generations must be >= 1"),
        ("seed=-3", "seed must be >= 0"),
        ("method=neat", None),  # control: the base is valid
    ],
)
def test_bad_values_are_refused_with_the_field_named(override: str, message: str | None):
    cfg = compose_cfg("+experiment=exp2", override)
    if message is None:
        to_train_config(cfg)
        return
    with pytest.raises(ConfigError, match="invalid configuration") as info:
        to_train_config(cfg)
    assert message in str(info.value)


@pytest.mark.parametrize(
    ("override", "error"),
    [
        ("neat.no_such_key=1", ConfigCompositionException),  # a wrong key: Hydra's message
        ("neat.population_size=many", ConfigCompositionException),  # a wrong type
        ("method=evolution", MissingConfigException),  # no such group option
        ("scale=huge", MissingConfigException),
    ],
)
def test_wrong_keys_and_types_fail_at_composition(override: str, error: type):
    with pytest.raises(error):
        compose_cfg("+experiment=exp2", override)


def test_unknown_experiment_fails_at_composition():
    with pytest.raises(MissingConfigException, match="experiment/exp4"):
        compose_cfg("+experiment=exp4")


def test_a_file_morphology_needs_its_path():
    with pytest.raises(ConfigError, match="morphology.name"):
        train_config("+experiment=exp2", "morphology=file")


def test_experiment_files_match_table_5():
    for name, mix in EXPERIMENTS.items():
        task = train_config(f"+experiment={name}").task
        assert task.name == name and (task.n_small, task.n_medium, task.n_large) == mix


@pytest.mark.parametrize("sweep", ["report_grid", "fixed_morphology"])
def test_sweep_files_compose(sweep: str):
    cfg = compose_cfg(
        f"hydra.searchpath=[file://{CONF}]",
        "+experiment=exp2",
        config_dir=SWEEPS,
        config_name=sweep,
        return_hydra_config=True,
    )
    params = cfg.hydra.sweeper.params
    if sweep == "report_grid":
        assert params["+experiment"] == "exp1,exp2,exp3" and params["method"] == "neat,neatm"
        assert params["seed"] == "range(10)"
    else:
        assert cfg.method == "neat" and cfg.hydra.runtime.choices.morphology == "file"
        assert params["+experiment"] == "exp2,exp3"
        assert params["morphology.name"].count(".json") == 2
    assert cfg.tracking.sweep


@pytest.mark.parametrize("world", ["report", "original"])
def test_world_presets_compose_as_the_presets_module_reads_them(world: str):
    from neatm.sim.presets import world_config

    overrides = [f"world={world}"] if world != "report" else []  # report is the default
    config = train_config("+experiment=exp2", *overrides)
    assert config.world == world and config.sim == world_config(world)
    assert to_train_config(to_container(config)) == config
