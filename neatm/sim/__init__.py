"""The collective foraging world: physics, sensors, pickup heuristic, fitness, morphologies."""

from .config import EXPERIMENTS, SimConfig, TaskConfig, task_for
from .episode import EpisodeResult
from .morphology import (
    KHEPERA,
    KHEPERA_ORIGINAL,
    MINIMAL,
    Morphology,
    MorphologyError,
    Sensor,
    SensorType,
    get_morphology,
)
from .world import COLLECTED, PUSHED_OUT, UNCOLLECTED, Scenario, Snapshot, WorldBatch

__all__ = [
    "COLLECTED",
    "EXPERIMENTS",
    "EpisodeResult",
    "KHEPERA",
    "KHEPERA_ORIGINAL",
    "MINIMAL",
    "PUSHED_OUT",
    "UNCOLLECTED",
    "Morphology",
    "MorphologyError",
    "Sensor",
    "SensorType",
    "Scenario",
    "SimConfig",
    "Snapshot",
    "TaskConfig",
    "WorldBatch",
    "get_morphology",
    "task_for",
]
