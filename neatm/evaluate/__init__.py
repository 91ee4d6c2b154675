"""Genomes x runs -> batched worlds -> fitness, on one process, local worker processes or Ray."""

from .base import Evaluator, GenerationResult
from .config import EvaluatorConfig
from .decoder import GenomeDecoder, Phenotypes
from .dispatch import UnitError, WorkerError
from .evaluator import BatchedEvaluator, make_evaluator
from .seeding import scenario_seeds

__all__ = [
    "BatchedEvaluator",
    "EvaluatorConfig",
    "Evaluator",
    "GenerationResult",
    "GenomeDecoder",
    "Phenotypes",
    "UnitError",
    "WorkerError",
    "make_evaluator",
    "scenario_seeds",
]
