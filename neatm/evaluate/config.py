"""The evaluator's configuration: how many runs per genome, where the episodes run, how work is split."""

from __future__ import annotations

from dataclasses import dataclass

from neatm.checks import check_number

#: serial: in this process (tests, debugging); processes: persistent local worker processes; ray: Ray
#: actors, locally or on a cluster (the optional `ray` extra). Plain strings so Hydra overrides read well.
BACKENDS = ("serial", "processes", "ray")
START_METHODS = ("spawn", "forkserver")
LAYOUTS = ("per_generation", "fixed")


@dataclass
class EvaluatorConfig:
    #: Where the episodes run.
    backend: str = "processes"
    #: Worker processes (or Ray actors); 0 = one per usable core (of the Ray cluster, for Ray). Ignored by
    #: the serial backend.
    workers: int = 0
    #: Episodes per genome; fitness is their mean (report section 4.2.6, table 12: 5 runs).
    runs: int = 5
    #: Worlds per unit of work: a unit holds as many genomes (each with all its runs) as fill this many
    #: worlds, at least one; a genome takes a world per run that can differ (``rollout.distinct_scenarios``:
    #: one where every run starts alike in a world that draws nothing afterwards). The split depends on the
    #: config alone, never on the worker count; and since an agent's network outputs do not depend on the
    #: batch (neatm.nn.batched), fitness is the same for any number of workers and any split. Documented
    #: default: 5 worlds. Lock-step batches of 25 worlds leave the pymunk spaces out of the core's cache
    #: between their steps: units of 5 cost 0.57x (world=report) and 0.99x (world=original) per world-step
    #: on a loaded machine, 0.92x and 0.93x idle (``benchmarks/unit_size.py``, docs/performance.md); below
    #: 5 the per-step calls are paid over too few worlds (1 world: 1.7x of 5 in a profile of the step).
    chunk_worlds: int = 5
    #: Genomes per unit, in place of ``chunk_worlds``' rule; None: by ``chunk_worlds``.
    chunk_genomes: int | None = None
    #: Times a unit of work may kill its worker before the generation fails (documented default).
    max_retries: int = 2
    #: Where the runs start. ``per_generation`` (neatm, the report's reading): each generation draws
    #: ``runs`` fresh layouts, the same for every genome of it (common random numbers; elites keep the
    #: score of their own generation's layouts). ``fixed`` (the report's runs, facts sheet (a) "Same start
    #: every run?" and (d) "Averaging over runs"): one layout drawn from the run seed, where every run of
    #: every genome in every generation starts; the runs then differ only through the world's own noise
    #: (each run's seed still seeds it, e.g. world=original's shuffled update order).
    layouts: str = "per_generation"
    #: Held-out layouts the run's best genome is scored on, at the end and every ``heldout_every``
    #: generations (``heldout_fitness``): drawn from their own stream of the run seed, so evolution never
    #: saw them. 0: no held-out scoring. neatm's addition (documented default); neither the original nor
    #: the report scores held-out layouts.
    heldout_layouts: int = 20
    #: Score the best genome on the held-out layouts after every this many generations (and always after
    #: the last); 0: only after the last.
    heldout_every: int = 10
    #: Carry the network state between control steps (Encog resets it at every call: off).
    stateful: bool = False
    #: Show a progress bar with an ETA per generation (only when stderr is a terminal).
    progress: bool = True
    #: How local workers are started; fork is unsafe with torch's threads.
    start_method: str = "forkserver"
    #: Ray cluster to join (`ray.init(address=...)`, e.g. "auto"); None starts a local Ray.
    ray_address: str | None = None

    def __post_init__(self) -> None:
        if self.backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {self.backend!r}")
        for name, low in (
            ("workers", 0),
            ("runs", 1),
            ("chunk_worlds", 1),
            ("max_retries", 0),
            ("heldout_layouts", 0),
            ("heldout_every", 0),
        ):
            check_number(name, getattr(self, name), low=low, integer=True)
        if self.chunk_genomes is not None:
            check_number("chunk_genomes", self.chunk_genomes, low=1, integer=True)
        if self.layouts not in LAYOUTS:
            raise ValueError(f"layouts must be one of {LAYOUTS}, got {self.layouts!r}")
        if self.start_method not in START_METHODS:
            raise ValueError(f"start_method must be one of {START_METHODS}, got {self.start_method!r}")

    def unit_genomes(self, worlds_per_genome: int) -> int:
        """Genomes per unit of work when each genome takes ``worlds_per_genome`` worlds."""
        if self.chunk_genomes is not None:
            return self.chunk_genomes
        return max(1, self.chunk_worlds // worlds_per_genome)
