"""Genomes x runs -> batched worlds -> fitness, on one process, local worker processes or Ray."""

from .base import EpisodeResult, Evaluator, GenerationResult
from .config import EvaluatorConfig
from .dispatch import UnitError, WorkerError
from .evaluator import BatchedEvaluator, make_evaluator
from .seeding import scenario_seeds

__all__ = [
    "BatchedEvaluator",
    "EpisodeResult",
    "EvaluatorConfig",
    "Evaluator",
    "GenerationResult",
    "UnitError",
    "WorkerError",
    "make_evaluator",
    "scenario_seeds",
]
