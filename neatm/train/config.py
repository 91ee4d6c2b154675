"""TrainConfig: the typed schema of conf/ (Hydra structured config) and its conversion to objects.

Each part's config dataclass is a node of it, so a wrong key or type fails at composition with Hydra's
message, and every part's ``__post_init__`` range checks run in ``to_train_config`` before any work.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from neatm.checks import check_number
from neatm.evaluate.config import EvaluatorConfig
from neatm.morph.config import MorphConfig
from neatm.morph.population import Method
from neatm.neat.config import NEATConfig
from neatm.sim.config import SimConfig, TaskConfig, migrate_flat
from neatm.track.config import TrackingConfig

#: The method names (``neatm.morph.Method``): what ``method`` may be.
METHODS = tuple(m.value for m in Method)
SCHEMA_NAME = "train_schema"


class ConfigError(ValueError):
    """The composed configuration cannot run: a value out of range, a missing choice."""


@dataclass
class MorphologyChoice:
    #: ``khepera``, ``khepera-original``, ``minimal`` or a morphology JSON file. The fixed morphology of
    #: ``neat``, the starting one of ``neatm`` (conf/method/neatm.yaml passes it to
    #: ``morph.start_morphology``). Mandatory (conf/morphology/*.yaml set it), so ``morphology=file``
    #: without a path is refused.
    name: str = MISSING

    def __post_init__(self) -> None:
        # MISSING passes here: OmegaConf builds the schema from a default instance, and refuses a
        # still-missing name itself when the config becomes an object.
        if not self.name.strip():
            raise ValueError(
                "morphology.name must be khepera, khepera-original, minimal or a morphology JSON file"
            )


@dataclass
class ReplayConfig:
    #: Render a GIF of the final best genome in its last generation's first scenario at the end of a run.
    enabled: bool = True
    #: Control steps rendered; None means the whole episode (task.max_steps at most).
    steps: int | None = None
    #: One frame every this many control steps: 10 is one frame per simulated second (10 Hz control,
    #: s. 4.1.6), which keeps a 10,000-step episode to 1,000 frames (played at 10 per second).
    every: int = 10
    #: Pixels per metre: 30 draws the 20 m arena in about 600 x 600 pixels, a robot 9 pixels across.
    scale: float = 30.0

    def __post_init__(self) -> None:
        if self.steps is not None:
            check_number("replay.steps", self.steps, low=1, integer=True)
        check_number("replay.every", self.every, low=1, integer=True)
        check_number("replay.scale", self.scale, low=0, low_open=True)


@dataclass
class TrainConfig:
    #: ``neat`` (controllers on a fixed morphology) or ``neatm`` (controllers and morphologies).
    method: str = "neat"
    #: Name of the scale preset (conf/scale), recorded as the run's ``scale`` tag.
    scale: str = "paper"
    #: Name of the world preset (conf/world: ``report``, the report's text, ``original``, the report's
    #: own simulator as it ran, or ``neatm``, every field at its default); it sets ``sim.*.*`` fields only.
    world: str = "report"
    #: Name of the protocol preset (conf/protocol: ``report`` or ``original``), the run's ``protocol`` tag.
    protocol: str = "report"
    #: The run seed: every random draw of the run descends from it (docs/INTERFACES.md, Randomness).
    seed: int = 0
    #: Table 12: at most 250 generations.
    generations: int = 250
    #: Table 12: stop once a genome scores 110 or more; null never stops early.
    stop_fitness: float | None = 110.0
    #: Continue a run: a checkpoint file (or the folder holding checkpoint.json) or an MLflow run id;
    #: ``auto``: the run's own output folder's checkpoint if it has one (a sweep started again with its
    #: ``hydra.sweep.dir``: stopped jobs go on, finished ones are left alone), else a new run.
    resume: str | None = None
    morphology: MorphologyChoice = field(default_factory=MorphologyChoice)
    neat: NEATConfig = field(default_factory=NEATConfig)
    morph: MorphConfig = field(default_factory=MorphConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    evaluator: EvaluatorConfig = field(default_factory=EvaluatorConfig)
    tracking: TrackingConfig = field(default_factory=TrackingConfig)
    replay: ReplayConfig = field(default_factory=ReplayConfig)

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {self.method!r}")
        # NEAT-M starts from morphology.name (conf/method/neatm.yaml copies it to morph.start_morphology):
        # an override of the copy alone would be recorded but not run.
        if self.method == "neatm" and self.morph.start_morphology != self.morphology.name:
            raise ValueError(
                f"morph.start_morphology={self.morph.start_morphology} differs from morphology.name="
                f"{self.morphology.name}: choose NEAT-M's start morphology with morphology=<name> "
                "(or morphology=file morphology.name=<file>)"
            )
        check_number("seed", self.seed, low=0, integer=True)
        check_number("generations", self.generations, low=1, integer=True)
        if self.stop_fitness is not None:
            check_number("stop_fitness", self.stop_fitness)

    @property
    def experiment(self) -> str:
        """The experiment (table 5) this run's task is: the ``experiment`` tag."""
        return self.task.name


def register() -> None:
    """Put the schema in Hydra's ConfigStore (conf/config.yaml's first default)."""
    ConfigStore.instance().store(name=SCHEMA_NAME, node=TrainConfig)


def to_train_config(cfg: DictConfig | dict[str, Any]) -> TrainConfig:
    """The composed (or stored) config as a checked ``TrainConfig``; ``ConfigError`` naming the problem
    otherwise. A stored config whose ``sim`` has the flat shape of neatm before its parts (checkpoints
    and config.yaml files written then) is migrated to the parts first."""
    try:
        if isinstance(cfg, dict) and isinstance(cfg.get("sim"), dict):
            cfg = {**cfg, "sim": migrate_flat(cfg["sim"])}
        merged = OmegaConf.merge(OmegaConf.structured(TrainConfig), cfg)
        return OmegaConf.to_object(merged)
    except (ValueError, TypeError, OmegaConfBaseException) as e:
        raise ConfigError(f"invalid configuration: {e}") from None


def to_container(config: TrainConfig) -> dict[str, Any]:
    """Plain JSON/YAML values of a config (enums as their values): for params, checkpoints, config.yaml."""
    return OmegaConf.to_container(OmegaConf.structured(config), enum_to_str=True)


register()
