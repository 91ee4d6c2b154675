"""A training run's whole state after a generation, as one versioned JSON file written atomically.

What it holds is enough to go on as if never stopped: the population (the NEAT core's own saved form,
with its random generator), the number of generations done, every generation's metrics (the fitness curve
and a resumed tracker's gaps come from them), each scored genome's episode summary, the
best fitness so far, the MLflow run id and the config.
The evaluator keeps no state between generations (scenario seeds come from the run seed and the generation
number), so none is stored.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from neatm.jsonio import check_header, read_json, write_json

FORMAT = "neatm.checkpoint"
VERSION = 1
FILENAME = "checkpoint.json"


class CheckpointError(ValueError):
    """A checkpoint file is missing, truncated, foreign or of another version."""


@dataclass
class Checkpoint:
    #: Generations completed: the next generation to evaluate.
    generation: int
    #: The run's TrainConfig as plain values.
    config: dict[str, Any]
    #: The population state, in the NEAT core's save format without its NEAT config (``config.neat`` is it).
    population: dict[str, Any]
    #: One metrics dict per completed generation (index = generation).
    history: list[dict[str, float]] = field(default_factory=list)
    #: ``episode_summary`` of each scored genome still in the population, by genome id (JSON keys are
    #: strings): the figures of genomes whose score is carried unevaluated to later generations.
    genome_stats: dict[str, dict[str, float]] = field(default_factory=dict)
    #: The best fitness so far and the generation that found it (the genome is in ``population``).
    best_fitness: float = -math.inf
    best_generation: int = -1
    #: The MLflow run this run logs to; None when tracking is off.
    run_id: str | None = None
    #: True once a genome reached the convergence fitness.
    converged: bool = False

    def __post_init__(self) -> None:
        if self.generation < 0:
            raise CheckpointError(f"checkpoint generation must be >= 0, got {self.generation}")
        if len(self.history) != self.generation:
            raise CheckpointError(
                f"checkpoint has metrics for {len(self.history)} generations but {self.generation} are done"
            )

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "version": VERSION,
            "generation": self.generation,
            "config": self.config,
            "population": self.population,
            "history": self.history,
            "genome_stats": self.genome_stats,
            "best_fitness": self.best_fitness,
            "best_generation": self.best_generation,
            "run_id": self.run_id,
            "converged": self.converged,
        }

    @classmethod
    def from_dict(cls, data: Any, source: str = "checkpoint") -> Checkpoint:
        check_header(data, FORMAT, VERSION, source, CheckpointError)
        expected = {
            "generation": int,
            "config": dict,
            "population": dict,
            "history": list,
            "genome_stats": dict,
            "best_fitness": (int, float),
            "best_generation": int,
            "run_id": (str, type(None)),
            "converged": bool,
        }
        for key, types in expected.items():
            if key not in data:
                raise CheckpointError(f"{source}: missing {key!r}")
            if not isinstance(data[key], types) or (types is int and isinstance(data[key], bool)):
                raise CheckpointError(f"{source}: {key!r} has the wrong type ({type(data[key]).__name__})")
        if not all(isinstance(h, dict) for h in data["history"]):
            raise CheckpointError(f"{source}: 'history' must be a list of metric objects")
        fields = {k: data[k] for k in expected}
        fields["best_fitness"] = float(fields["best_fitness"])
        return cls(**fields)

    def save(self, path: str | Path) -> Path:
        """Write atomically (a temp file beside ``path``, then ``os.replace``): readers never see half."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_json(path, self.to_dict())
        return path

    @classmethod
    def load(cls, path: str | Path) -> Checkpoint:
        """Load ``path``, or ``path/checkpoint.json`` when ``path`` is a folder."""
        path = Path(path)
        if path.is_dir():
            path = path / FILENAME
        return cls.from_dict(read_json(path, CheckpointError), source=str(path))
