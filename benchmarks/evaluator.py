"""Evaluator throughput at the report's scale, per world, against bare pymunk and a naive evaluator.

Three measurements, all printed with their ratios (the machine may be shared: only ratios taken side by
side in one run mean anything, and CPU times, not wall times, are what a core would spend).

1. Full-length samples, per world (``--worlds``: presets of ``conf/world``, or ``today`` for
   ``SimConfig()``, neatm's values before the two worlds) and per method (neat, neatm), each the
   evaluator's first ``--units`` units of one generation (a unit is as many genomes as the evaluator puts
   in one, ``EvaluatorConfig.unit_genomes``: by default one genome x ``runs`` worlds) run for ``--steps``
   control steps (the report's 10,000), driven exactly as the evaluator drives them (``rollout.drive``'s
   loop). Two generations per method: generation
   0, the first genomes of the population a run of ``--seed`` draws (``make_population`` with the
   trainer's config for ``setup=<world>``, where conf/setup has one: its protocol and start morphology,
   e.g. NEAT from ``khepera-original`` in ``setup=original``, NEAT-M from its minimal morphology with the
   protocol's start positions; other worlds take the default config's), and genomes of evolved size
   (5-10 hidden nodes, 30-60 links): on the run's fixed morphology for NEAT, on random morphologies of 7-11
   sensors for NEAT-M. Each sample is decoded as its run decodes it (its protocol's sigmoid slope).
   Beside the evolved NEAT-M sample's worlds (every sample's with ``--all-shadows``), in a second pass,
   run two bare shadows, pymunk only: each control step they take the real world's
   bodies as they were before the step (one bulk write: positions, angles, velocities, the kinematic
   bodies' new velocities), replay its joint events and step, with no sensing, drive law, heuristic or
   bookkeeping. ``bare`` steps with the world's own physics settings, ``floor60`` with today's (six
   1/60 s steps per control step, 10 solver iterations, the default spatial index, no sleeping, 5 mm
   slop), the yardstick the issue fixes. That sample's cost per world-step is printed over the episode
   (in ``--bucket``-step slices) and for its first 500 steps, which is what a short benchmark would
   have extrapolated from.
2. ``speedup_2_workers``: ``--speedup-genomes`` genomes x runs x ``--speedup-steps`` steps on the serial
   backend and on ``--workers`` processes (the fastest of ``--speedup-rounds`` alternating rounds of
   each), with the check that fitness is identical, and the bound from the busiest worker's CPU time
   (what the wall clock would show on idle cores).
3. ``vs_naive``: one world at a time (a one-world WorldBatch, so physics, heuristic and bookkeeping are
   the same code), the reference activation robot by robot, sensing by pymunk queries under the world's
   own sensor rules (checked over 20 steps: the readings agree with the compiled kernel's; under
   ``stale_contacts`` the check reads what was in a field from a twin world one step behind, which the
   timed run leaves out, so there the naive side does a little less work), per core against the batched
   serial run of the same episodes.

The projection: a report-scale generation is 100 genomes x 5 runs x 10,000 steps, every episode to the
step limit; its core-minutes are the sample's CPU per world-step (set-up per episode included) x
5,000,000, from a first pass of each unit run alone, as the evaluator runs it; the phases' shares
(activation's among them) come from that pass too. It samples the first ``--units`` x the unit's
genomes of a generation, not all 100, on the benchmark's layouts (``--seed``'s scenarios, not the
protocol's fixed layout). The ratios to the bare shadows come from a second pass of the evolved NEAT-M
sample (of every sample with ``--all-shadows``), side by side with them: there each real step finds the
caches filled by the shadows' worlds, and costs more than in a run.
The last line's ``<world>_core_minutes`` and ratios are the evolved NEAT-M sample's, as before the
other samples were added; ``<world>_<sample>_core_minutes`` are the other three's.

    python benchmarks/evaluator.py [--worlds report,original] [--experiment exp2] [--units 5]
        [--chunk-worlds 5] [--steps 10000] [--speedup-genomes 20] [--speedup-steps 300] [--workers 2]
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import psutil
import pymunk
import pymunk.batch as pb
from activation import evolved_genome  # the sibling benchmark's genomes of evolved size
from hydra import compose, initialize_config_dir
from naive_sensing import isolate_robots, pymunk_observe, twins

from neatm.evaluate import EvaluatorConfig, GenomeDecoder, make_evaluator, scenario_seeds
from neatm.evaluate.rollout import TIMING_KEYS, Unit, drive, network_commands, single_threaded, unit_worlds
from neatm.morph import morphology_of, with_morphology
from neatm.morph.population import make_population
from neatm.neat import InnovationTable, NEATConfig, ReproductionContext
from neatm.neat.activation import activate
from neatm.sim import (
    Morphology,
    Scenario,
    Sensor,
    SensorType,
    SimConfig,
    TaskConfig,
    WorldBatch,
    get_morphology,
    task_for,
)
from neatm.sim.native import NativeWorlds
from neatm.sim.physics import STATE_COLUMNS, World
from neatm.sim.presets import world_config
from neatm.train.config import TrainConfig, to_train_config
from neatm.train.loop import EVOLUTION_STREAM

REPORT_STEPS = 10_000  # table 12
REPORT_EPISODES = 500  # 100 genomes x 5 runs (section 4.3)
REPORT_GENERATIONS = 250  # table 12
PREFIX_STEPS = 500  # what the benchmark used to extrapolate from
CONF = Path(__file__).resolve().parents[1] / "conf"
METHODS = ("neat", "neatm")
#: world_samples' order; the last one, evolved NEAT-M, is the sample the last line's
#: ``<world>_core_minutes`` and ratios have always come from.
SAMPLES = tuple(f"{generation}_{method}" for method in METHODS for generation in ("gen0", "evolved"))
MAIN_SAMPLE = SAMPLES[-1]


def population(n: int, seed: int, morphology: Morphology | None = None) -> list:
    """Genomes of evolved size, each with a random morphology of as many sensors as it has inputs (an
    evolved NEAT-M population), or all on ``morphology`` (an evolved NEAT population)."""
    rng = np.random.default_rng(seed)
    ids = iter(range(n * 1000))
    ctx = ReproductionContext(rng, InnovationTable(1000, 1000), NEATConfig(), 0, lambda: next(ids))
    genomes = []
    for i in range(n):
        n_inputs = int(rng.integers(8, 13)) if morphology is None else morphology.n_inputs
        genome = evolved_genome(ctx, n_inputs, int(rng.integers(5, 11)), int(rng.integers(30, 61)))
        if morphology is None:
            sensors = [
                Sensor(
                    SensorType.IR if rng.random() < 0.5 else SensorType.ULTRASONIC,
                    float(rng.uniform(-math.pi, math.pi)),
                    float(rng.uniform(-math.pi / 2, math.pi / 2)),
                )
                for _ in range(n_inputs - 1)
            ]
            genome = with_morphology(genome, Morphology(tuple(sensors), name=f"random-{i}"))
        else:
            genome = with_morphology(genome, morphology)
        genome.id = i
        genomes.append(genome)
    return genomes


def run_config(world: str, method: str, experiment: str) -> TrainConfig:
    """The trainer's config of a ``method`` run in ``world``: ``setup=<world>`` where conf/setup has one
    (its protocol and start morphology), else the default config's."""
    overrides = [f"+experiment={experiment}", f"method={method}"]
    if (CONF / "setup" / f"{world}.yaml").exists():
        overrides.append(f"setup={world}")
    with initialize_config_dir(version_base="1.3", config_dir=str(CONF)):
        return to_train_config(compose("config", overrides=overrides))


@dataclass(frozen=True)
class Genomes:
    """One sample's genomes, and the decoder of the run they belong to."""

    name: str  # one of SAMPLES
    what: str
    genomes: list
    decoder: GenomeDecoder


def world_samples(world: str, experiment: str, n: int, seed: int) -> list[Genomes]:
    """Per method, its first ``n`` genomes of generation 0 as a run of ``seed`` in ``world`` draws them,
    and ``n`` of evolved size (see the module docstring)."""
    samples = []
    for method in METHODS:
        config = run_config(world, method, experiment)
        decoder = GenomeDecoder.for_run(config.neat, config.evaluator)
        start = config.morphology.name
        stream = np.random.SeedSequence(seed, spawn_key=(EVOLUTION_STREAM,))
        first = make_population(method, config.neat, config.morph, start, stream).genomes[:n]
        fixed = get_morphology(start) if method == "neat" else None
        run = f"method={method} protocol={config.protocol}"
        samples += [
            Genomes(f"gen0_{method}", f"generation 0 of a {run} run from {start}", first, decoder),
            Genomes(
                f"evolved_{method}",
                f"genomes of evolved size ({run}) on "
                + (start if fixed else "random morphologies of 7-11 sensors"),
                population(n, seed, fixed),
                decoder,
            ),
        ]
    return samples


def preset(name: str) -> tuple[SimConfig, str]:
    """A world preset's SimConfig (``today``: ``SimConfig()``, neatm's values before the two worlds)."""
    if name == "today":
        return SimConfig(), "SimConfig() defaults"
    return world_config(name), f"conf/world/{name}.yaml"


def floor60(sim: SimConfig) -> SimConfig:
    """The same world stepped as today: six 1/60 s steps per control step, 10 iterations, 5 mm slop,
    and pymunk's defaults for every other knob."""
    today = SimConfig().physics
    knobs = ("physics_hz", "solver_iterations", "collision_slop")
    return sim.replace(physics={k: getattr(today, k) for k in knobs})


#: A bare shadow's physics: its SimConfig and, for a knob SimConfig has no field for, a change to its space.
Variant = tuple[SimConfig, Callable[[pymunk.Space], None] | None]


def variants(sim: SimConfig, knobs: bool) -> dict[str, Variant]:
    """The bare shadows of a world: its own physics, the floor60 yardstick and, with ``knobs``, one
    change at a time of pymunk's settings (the same motion replayed, so only the stepping cost differs)."""
    out: dict[str, Variant] = {"bare": (sim, None), "floor60": (floor60(sim), None)}
    if knobs:
        physics = sim.physics
        n, iterations = physics.substeps, physics.solver_iterations
        out |= {
            "iterations/2": (sim.replace(physics={"solver_iterations": max(1, iterations // 2)}), None),
            "iterations*2": (sim.replace(physics={"solver_iterations": 2 * iterations}), None),
            "slop*2": (sim.replace(physics={"collision_slop": 2 * physics.collision_slop}), None),
            "hash 0.5 m": (sim, lambda space: space.use_spatial_hash(0.5, 1000)),
            "hash 1 m": (sim, lambda space: space.use_spatial_hash(1.0, 500)),
        }
        if n % 2 == 0:
            out["physics/2"] = (sim.replace(physics={"physics_hz": physics.physics_hz / 2}), None)
            half = {"physics_hz": physics.physics_hz / 2, "solver_iterations": max(1, iterations // 2)}
            out["physics/2 iterations/2"] = (sim.replace(physics=half), None)
        if n > 1:
            out["one step"] = (sim.replace(physics={"physics_hz": physics.control_hz}), None)
    return out


class Shadows:
    """Bare pymunk copies of a batch's worlds in one physics variant, set each control step to the real
    worlds' state before the step and stepped, all worlds in one compiled call as the batch steps them."""

    def __init__(self, variant: Variant, task: TaskConfig, starts: list[tuple[np.ndarray, np.ndarray]]):
        sim, tweak = variant
        self.worlds = [World(sim, task, resources, robots) for resources, robots in starts]
        if tweak is not None:
            for world in self.worlds:
                tweak(world.space)
        self.native = NativeWorlds(self.worlds)
        self.substeps, self.dt = sim.physics.substeps, 1.0 / sim.physics.physics_hz
        self.events: list[list[tuple[str, tuple]]] = [[] for _ in starts]  # during the latest real step
        self._due: list[list[tuple[str, tuple]]] = [[] for _ in starts]  # from the step before: in force

    def step(self, live: np.ndarray) -> None:
        """Step ``live`` from ``native.records`` (filled by the caller), after the joint events the real
        worlds had before this step (applied with the bodies where they were then)."""
        due = np.array([w for w in live if self._due[w]], dtype=np.int64)
        if len(due):
            self._replay(due, 0)
            for w in due:
                for name, args in self._due[w]:
                    getattr(self.worlds[w], name)(*args)
        for w in live:
            self._due[w], self.events[w] = self.events[w], []
        self._replay(live, self.substeps)

    def _replay(self, worlds: np.ndarray, substeps: int) -> None:
        self.native.replay(worlds, substeps, self.dt)


def kinematic_rows(space: pymunk.Space) -> np.ndarray:
    buffer = pb.Buffer()
    pb.get_space_bodies(space, pb.BodyFields.BODY_ID, buffer)
    types = {b.id: b.body_type for b in space.bodies}
    ids = np.frombuffer(buffer.int_buf(), dtype=np.uintp)
    return np.array([types.get(int(i)) == pymunk.Body.KINEMATIC for i in ids])


def record_events(world, w: int, shadows: list[Shadows]) -> None:
    """Forward real world ``w``'s attach/release calls (rare events) to its shadows, arguments included."""
    for name in ("attach", "release"):
        method = getattr(world, name)

        def forward(*args, _method=method, _name=name):
            _method(*args)
            for shadow in shadows:
                shadow.events[w].append((_name, args))

        setattr(world, name, forward)


@dataclass
class Sample:
    world_steps: int = 0
    cpu: float = 0.0  # the evaluator's loop: sensing, activation, act, step (thread CPU seconds)
    alone_cpu: float = 0.0  # the same loop run first with nothing stepped between its steps
    setup_cpu: float = 0.0  # networks compiled and worlds built
    bare: dict[str, float] = field(default_factory=dict)  # variant -> thread CPU seconds
    # Wall seconds of the loop run alone, as the WorldBatch measures them and drive its activation.
    phases: dict[str, float] = field(default_factory=lambda: dict.fromkeys(TIMING_KEYS, 0.0))
    buckets: dict[int, list[float]] = field(default_factory=dict)  # slice -> [cpu, world steps]
    episodes: int = 0
    # CPU seconds of each activation call (network_commands), in the loop and repeated back to back.
    activation_loop: list[float] = field(default_factory=list)
    activation_alone: list[float] = field(default_factory=list)

    @property
    def activation_share(self) -> float:
        """Activation's share of the loop's wall time, run alone."""
        return self.phases["activation"] / sum(self.phases.values())

    @property
    def per_step(self) -> float:
        """CPU seconds per world-step of the loop run alone, as the evaluator runs it, set-up included
        as it is in a full-length episode: what the projection uses."""
        return (self.alone_cpu + self.setup_cpu) / self.world_steps


def unit_batch(genomes, seeds, task: TaskConfig, sim: SimConfig, decoder: GenomeDecoder):
    """A unit's network and worlds, built as the evaluator builds them (``rollout.unit_worlds``)."""
    network, morphologies = decoder.decode(genomes)
    unit = Unit(list(genomes), [Scenario(seed) for seed in seeds], task, sim, decoder)
    return network, unit_worlds(unit, morphologies)


def warm_up(units, experiment: str, sim: SimConfig, decoder: GenomeDecoder) -> None:
    """A few steps of the first unit, so that every kernel this world's settings use is compiled (or
    loaded from numba's cache) before anything is timed."""
    genomes, seeds = units[0]
    network, worlds = unit_batch(genomes, seeds, task_for(experiment, max_steps=3), sim, decoder)
    drive(worlds, network)
    Shadows((sim, None), worlds.task, [(worlds.resources[0, :, :3], worlds.robots[0, :, :3])]).step(
        np.arange(1)
    )


def run_sample(
    units, task: TaskConfig, sim: SimConfig, decoder: GenomeDecoder, bucket: int, knobs: bool, shadows: bool
) -> Sample:
    """The evaluator's loop over whole units, then, with ``shadows``, again with the bare shadows stepped
    beside it (timed apart)."""
    bare_sims = variants(sim, knobs) if shadows else {}
    sample = Sample(bare=dict.fromkeys(bare_sims, 0.0))
    clock = time.thread_time
    for genomes, seeds in units:
        # First the loop alone, as the evaluator runs it: beside the shadows below, every real step
        # finds the caches filled by two other batches of worlds, and costs more than it does in a run.
        t = clock()
        network, worlds = unit_batch(genomes, seeds, task, sim, decoder)
        sample.setup_cpu += clock() - t
        t, wall = clock(), time.perf_counter()
        activation = drive(worlds, network)
        sample.alone_cpu += clock() - t
        wall = time.perf_counter() - wall
        for key in ("physics", "sensing", "control"):
            sample.phases[key] += worlds.timings[key]
        sample.phases["activation"] += activation
        # The loop's own work and the calls' overhead: the world-step's wall time is all five.
        steps = sum(worlds.timings[k] for k in ("physics", "sensing", "control"))
        sample.phases["other"] += wall - activation - steps
        sample.world_steps += int(worlds.steps.sum())
        sample.episodes += worlds.n_worlds
        if not shadows:
            continue
        network, worlds = unit_batch(genomes, seeds, task, sim, decoder)
        starts = [
            (worlds.resources[w, :, :3].copy(), worlds.robots[w, :, :3].copy())
            for w in range(worlds.n_worlds)
        ]
        shadows = [Shadows(v, task, starts) for v in bare_sims.values()]
        for w, world in enumerate(worlds.worlds):
            record_events(world, w, shadows)
        real = worlds.native.records  # every body's state after each step, pymunk.batch's packing
        kinematic = np.flatnonzero(kinematic_rows(worlds.worlds[0].space))
        before = real.copy()
        outputs = np.empty((worlds.n_worlds, worlds.n_robots, network.n_outputs), dtype=np.float32)
        step = 0
        while not worlds.done.all():
            live = np.flatnonzero(~worlds.done)
            t = clock()
            observations = worlds.observe()
            t_act = clock()
            commands = network_commands(network, observations, outputs)
            sample.activation_loop.append(clock() - t_act)
            worlds.act(commands)
            worlds.step()
            spent = clock() - t
            sample.cpu += spent
            slot = sample.buckets.setdefault(step // bucket, [0.0, 0])
            slot[0] += spent
            slot[1] += len(live)
            # The bodies as they were before this step, the kinematic ones with the velocity the step
            # gave them (the drive sets it before the physics runs).
            records = before
            velocity = slice(STATE_COLUMNS[3], STATE_COLUMNS[3] + 3)  # vx, vy, spin: adjacent (physics.py)
            records[:, kinematic, velocity] = real[:, kinematic, velocity]
            # The shadows take turns going first: whichever runs later finds the caches warmer.
            order = list(enumerate(bare_sims))
            order = order[step % len(order) :] + order[: step % len(order)]
            for i, name in order:
                shadows[i].native.records[live] = records[live]
                t = clock()
                shadows[i].step(live)
                sample.bare[name] += clock() - t
            before = real.copy()
            step += 1
        sample.activation_alone += activation_alone(network, observations, outputs)
    return sample


def activation_alone(network, observations: np.ndarray, outputs: np.ndarray, calls: int = 200) -> list[float]:
    """CPU seconds of each of ``calls`` ``network_commands`` calls repeated back to back on the same
    observations (the caches stay warm), each timed as the loop times it: what the call costs alone,
    against what it costs in the loop."""
    for _ in range(10):
        network_commands(network, observations, outputs)
    times = []
    for _ in range(calls):
        start = time.thread_time()
        network_commands(network, observations, outputs)
        times.append(time.thread_time() - start)
    return times


def report_sample(name: str, genomes: Genomes, sample: Sample, bucket: int) -> None:
    per_step = sample.per_step
    wall = sum(sample.phases.values())
    shares = ", ".join(f"{k} {100 * v / wall:.1f} %" for k, v in sample.phases.items())
    print(f"  {name} {genomes.name}: {genomes.what}")
    print(
        f"    {sample.episodes} episodes, {sample.world_steps} world-steps: {1e6 * per_step:.0f} us CPU per "
        f"world-step run alone (set-up {1e3 * sample.setup_cpu / sample.episodes:.1f} ms per episode)"
    )
    print(f"    time shares (wall, the loop run alone): {shares}")
    if not sample.bare:
        return
    print(
        f"    beside the bare shadows {1e6 * sample.cpu / sample.world_steps:.0f} us, "
        f"bare {1e6 * sample.bare['bare'] / sample.world_steps:.0f} us, "
        f"floor60 {1e6 * sample.bare['floor60'] / sample.world_steps:.0f} us (the ratios: side by side)"
    )
    # Medians: on a shared machine a moment of load on the other core's work would decide a mean of
    # the few back-to-back calls.
    in_loop, alone = np.median(sample.activation_loop), np.median(sample.activation_alone)
    print(
        f"    activation: {1e6 * in_loop:.0f} us per call in the loop vs {1e6 * alone:.0f} us alone "
        f"({in_loop / alone:.1f}x; medians per call, mean in the loop "
        f"{1e6 * np.mean(sample.activation_loop):.0f} us; the physics between calls evicts its code and data "
        "from the caches)"
    )
    knobs = [k for k in sample.bare if k not in ("bare", "floor60")]
    if knobs:
        base = sample.bare["bare"]
        print(
            "    pymunk knobs, bare cost against the world's own: "
            + ", ".join(
                f"{k} {sample.bare[k] / base:.2f} ({1e6 * sample.bare[k] / sample.world_steps:.0f} us)"
                for k in knobs
            )
        )
    slices = sorted(sample.buckets)
    profile = " ".join(f"{1e6 * sample.buckets[s][0] / sample.buckets[s][1]:.0f}" for s in slices)
    print(f"    us CPU per world-step over the episode, {bucket}-step slices: {profile}")
    prefix = [s for s in slices if s * bucket < PREFIX_STEPS]
    prefix_cpu = sum(sample.buckets[s][0] for s in prefix) / sum(sample.buckets[s][1] for s in prefix)
    loop_cpu = sample.cpu / sample.world_steps
    print(
        f"    first {PREFIX_STEPS} steps {1e6 * prefix_cpu:.0f} us vs the whole episode "
        f"{1e6 * loop_cpu:.0f} us: a {PREFIX_STEPS}-step prefix would project "
        f"{100 * (prefix_cpu / loop_cpu - 1):+.0f} %"
    )


def naive_world(genome, seed: int, task: TaskConfig, sim: SimConfig) -> WorldBatch:
    batch = WorldBatch([morphology_of(genome)], [seed], task, sim)
    isolate_robots(batch.worlds[0])
    return batch


def naive_run(genome, seed: int, task: TaskConfig, sim: SimConfig) -> int:
    """One episode, one world, one network: returns the control steps it took."""
    batch, morphology = naive_world(genome, seed, task, sim), morphology_of(genome)
    while not batch.done.all():
        outputs, _ = activate(genome, pymunk_observe(batch.worlds[0].space, batch.robots[0], morphology, sim))
        batch.act((2.0 * outputs - 1.0)[None])
        batch.step()
    return int(batch.steps[0])


def naive_sensing_error(genome, seed: int, task: TaskConfig, sim: SimConfig, steps: int = 20) -> float:
    """Largest difference between the naive readings and the compiled kernel's, over a few steps.

    With ``stale_contacts`` (world=original) what is in a field is decided before the last step, so the
    reference reads a twin world that takes the same actions one step behind.
    """
    batch, morphology = naive_world(genome, seed, task, sim), morphology_of(genome)
    lagging = naive_world(genome, seed, task, sim) if sim.sensors.stale_contacts else None
    rng = np.random.default_rng(seed)
    error, last = 0.0, None
    for _ in range(steps):
        before = None
        if lagging is not None and last is not None:
            before = (lagging.worlds[0].space, lagging.robots[0], twins(lagging.worlds[0], batch.worlds[0]))
        naive = pymunk_observe(batch.worlds[0].space, batch.robots[0], morphology, sim, before)
        error = max(error, float(np.abs(naive - batch.observe()[0]).max()))
        if lagging is not None and last is not None:
            lagging.act(last)
            lagging.step()
        last = rng.uniform(-1.0, 1.0, (1, task.n_robots, 2))
        batch.act(last)
        batch.step()
    return error


def peak_rss_mib(pid: int) -> float:
    """Peak resident memory of a live process (Linux VmHWM)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return math.nan


def timed_generation(config: EvaluatorConfig, genomes, task, sim, seed: int):
    """A warm-up generation (starts workers, loads compiled kernels), then the timed one.

    Returns the result, its wall time, this process's CPU time (all of it, for the serial backend), each
    worker's CPU time and peak memory.
    """
    with make_evaluator(config, task, sim, seed, GenomeDecoder.for_run(NEATConfig(), config)) as evaluator:
        evaluator.evaluate(genomes[: 2 * config.unit_genomes(config.runs)], 0)
        workers = [psutil.Process(pid) for pid in evaluator.worker_pids()]
        before = [sum(w.cpu_times()[:2]) for w in workers]
        wall, cpu = time.perf_counter(), time.process_time()
        result = evaluator.evaluate(genomes, 1)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        worker_cpu = [sum(w.cpu_times()[:2]) - b for w, b in zip(workers, before, strict=True)]
        memory = [peak_rss_mib(w.pid) for w in workers]
    return result, wall, cpu, worker_cpu, memory


def speedup(args, task: TaskConfig, sim: SimConfig) -> tuple[float, float]:
    """Serial against ``--workers`` processes; returns the wall-clock speedup and the batched serial CPU
    seconds per world-step."""
    genomes = population(args.speedup_genomes, args.seed)
    base = EvaluatorConfig(runs=args.runs, progress=False)
    # Rounds alternate serial and parallel; each keeps its fastest: on a shared machine the slower rounds
    # are the ones something else ran beside.
    serial_wall = parallel_wall = math.inf
    for _ in range(args.speedup_rounds):
        serial, wall, cpu, _, _ = timed_generation(
            replace(base, backend="serial"), genomes, task, sim, args.seed
        )
        if wall < serial_wall:
            serial_wall, serial_cpu = wall, cpu
        parallel, wall, _, cpus, memory = timed_generation(
            replace(base, backend="processes", workers=args.workers), genomes, task, sim, args.seed
        )
        if wall < parallel_wall:
            parallel_wall, worker_cpu = wall, cpus
    world_steps = sum(e.steps for runs in serial.episodes for e in runs)
    same = np.array_equal(serial.fitness, parallel.fitness) and serial.episodes == parallel.episodes
    ratio = serial_wall / parallel_wall
    episodes = len(genomes) * args.runs
    print(
        f"speedup: {len(genomes)} genomes x {args.runs} runs x {task.max_steps} steps, best of "
        f"{args.speedup_rounds} rounds: serial "
        f"{serial_wall:.1f} s, {args.workers} workers {parallel_wall:.1f} s ({episodes / parallel_wall:.2f} "
        f"episodes/s): {ratio:.2f}x; fitness identical to serial: {same}"
    )
    print(
        f"    workers' CPU time {' + '.join(f'{c:.1f}' for c in worker_cpu)} s vs serial {serial_cpu:.1f} s: "
        f"bound by the busiest worker {serial_cpu / max(worker_cpu):.2f}x (the wall-clock figure depends on "
        f"what else runs on the machine); peak memory per worker: "
        + ", ".join(f"{m:.0f} MiB" for m in memory)
    )
    if not same:
        raise SystemExit("fitness differs between the serial and the process backends")
    return ratio, serial_cpu / world_steps


def naive(args, task: TaskConfig, sim: SimConfig, batched_per_step: float) -> float:
    """The naive evaluator's CPU per world-step against the batched one's (same episodes' first genome)."""
    genomes = population(1, args.seed)
    seeds = scenario_seeds(args.seed, 1, args.runs)
    steps = 0
    with single_threaded():
        error = naive_sensing_error(genomes[0], seeds[0], task, sim)
        start = time.process_time()
        for seed in seeds:
            steps += naive_run(genomes[0], seed, task, sim)
        naive_cpu = time.process_time() - start
    per_step = naive_cpu / steps
    ratio = per_step / batched_per_step
    print(
        f"naive (one world, one network, pymunk queries; readings within {error:.1e} of the kernel's): "
        f"{1e6 * per_step:.0f} us CPU per world-step vs batched serial {1e6 * batched_per_step:.0f} us: "
        f"{ratio:.1f}x per core"
    )
    return ratio


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--worlds", default="report,original", help="comma-separated world presets")
    parser.add_argument("--experiment", default="exp2")
    parser.add_argument("--units", type=int, default=5, help="units of the full-length sample, per world")
    parser.add_argument(
        "--chunk-worlds",
        type=int,
        default=EvaluatorConfig().chunk_worlds,
        help="worlds per unit, as EvaluatorConfig.chunk_worlds (25 with --units 1: the cut before it)",
    )
    parser.add_argument("--steps", type=int, default=REPORT_STEPS)
    parser.add_argument("--bucket", type=int, default=500, help="steps per slice of the cost profile")
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--speedup-genomes", type=int, default=20)
    parser.add_argument("--speedup-steps", type=int, default=300)
    parser.add_argument("--speedup-rounds", type=int, default=2)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--knobs", action="store_true", help="also replay with each pymunk knob changed")
    parser.add_argument(
        "--all-shadows",
        action="store_true",
        help="the bare shadows beside every sample, not only the evolved NEAT-M one (about 4x the time)",
    )
    args = parser.parse_args()

    if args.chunk_worlds < 1:
        raise SystemExit("--chunk-worlds must be at least 1")
    chunk = EvaluatorConfig(chunk_worlds=args.chunk_worlds).unit_genomes(args.runs)
    seeds = scenario_seeds(args.seed, 1, args.runs)
    task = task_for(args.experiment, max_steps=args.steps)
    print(
        f"{args.experiment}, full-length samples: {args.units} unit(s) of {chunk} genomes x {args.runs} runs "
        f"x {task.n_robots} robots, {args.steps} steps, per world and method: generation 0 of a run of "
        f"seed {args.seed}, and genomes of evolved size"
    )
    figures: dict[str, dict[str, dict[str, float]]] = {}
    first_sim = None
    for name in args.worlds.split(","):
        sim, source = preset(name)
        first_sim = first_sim or sim
        physics = sim.physics
        print(
            f"world {name} ({source}): {physics.substeps} x 1/{physics.physics_hz:g} s physics steps, "
            f"{physics.solver_iterations} iterations, slop {physics.collision_slop:g} m"
        )
        figures[name] = {}
        for genomes in world_samples(name, args.experiment, args.units * chunk, args.seed):
            units = [(genomes.genomes[i : i + chunk], seeds) for i in range(0, len(genomes.genomes), chunk)]
            with single_threaded():
                warm_up(units, args.experiment, sim, genomes.decoder)
                shadows = args.all_shadows or genomes.name == MAIN_SAMPLE
                sample = run_sample(units, task, sim, genomes.decoder, args.bucket, args.knobs, shadows)
            report_sample(name, genomes, sample, args.bucket)
            core_minutes = sample.per_step * REPORT_STEPS * REPORT_EPISODES / 60
            figures[name][genomes.name] = {
                "us": 1e6 * sample.per_step,
                "activation": 100 * sample.activation_share,
                "core_minutes": core_minutes,
            }
            ratios = ""
            if shadows:
                figures[name][genomes.name] |= {
                    "vs_bare": sample.cpu / sample.bare["bare"],
                    "vs_floor60": sample.cpu / sample.bare["floor60"],
                }
                ratios = "; vs bare {vs_bare:.2f}, vs floor60 {vs_floor60:.2f}".format(
                    **figures[name][genomes.name]
                )
            print(
                f"    report-scale generation: {core_minutes:.1f} core-minutes "
                f"({core_minutes / args.workers:.1f} min on {args.workers} idle cores; {REPORT_GENERATIONS} "
                f"generations {REPORT_GENERATIONS * core_minutes / args.workers / 60:.1f} h){ratios}"
            )
        print(
            f"  {name}, CPU per world-step run alone / activation's share / core-minutes per report-scale "
            "generation: "
            + "; ".join(
                f"{sample} {f['us']:.0f} us / {f['activation']:.1f} % / {f['core_minutes']:.1f}"
                for sample, f in figures[name].items()
            )
        )

    short = task_for(args.experiment, max_steps=args.speedup_steps)
    sim = first_sim or SimConfig()
    ratio, batched_per_step = speedup(args, short, sim)
    vs_naive = naive(args, short, sim, batched_per_step)

    def column(world: str, key: str, digits: int, sample: str = MAIN_SAMPLE) -> str:
        return f"{figures[world][sample][key]:.{digits}f}" if world in figures else "na"

    def world_figures(w: str) -> str:
        others = [
            f"{w}_{s}_core_minutes={column(w, 'core_minutes', 1, s)}" for s in SAMPLES if s != MAIN_SAMPLE
        ]
        top = f"{max(f['activation'] for f in figures[w].values()):.1f}" if w in figures else "na"
        return (
            f"{w}_core_minutes={column(w, 'core_minutes', 1)} {w}_vs_bare={column(w, 'vs_bare', 2)} "
            f"{w}_vs_floor60={column(w, 'vs_floor60', 2)} {' '.join(others)} {w}_activation_pct_max={top}"
        )

    print(
        f"evaluator: speedup_{args.workers}_workers={ratio:.2f} vs_naive={vs_naive:.1f} "
        + " ".join(world_figures(w) for w in ("report", "original"))
    )


if __name__ == "__main__":
    main()
