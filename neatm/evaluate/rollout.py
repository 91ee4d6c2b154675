"""One unit of evaluation work: a few genomes, each in all the generation's scenarios, in one WorldBatch.

The unit's decoder turns its genomes into one compiled network and their robots; world w = (genome
w // runs, run w % runs) carries that genome's morphology and its 20 robots are driven by copies of its
network, so the agents of genome g are its runs x robots. Each step: sense -> activate -> act (the pickup
heuristic overrides attached robots) -> physics, until every world is done. A unit's result depends on
its contents alone, never on where it runs: it always runs on one thread.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numba
import numpy as np
import torch

from neatm.neat.genome import Genome
from neatm.nn import BatchedNetwork
from neatm.sim import EpisodeResult, Morphology, SimConfig, TaskConfig, WorldBatch
from neatm.sim.world import Scenario

from .decoder import GenomeDecoder

#: The parts of a unit's time: physics (pymunk stepping), sensing (the sensor kernel) and control (drive
#: law, pickup heuristic, bookkeeping) as the WorldBatch measures them, activation (the networks), other
#: (compiling the networks, building the worlds, the loop itself).
TIMING_KEYS = ("physics", "sensing", "control", "activation", "other")


@dataclass(frozen=True)
class Unit:
    genomes: list[Genome]
    #: One per run, the same for every genome (common random numbers): ``seeding.generation_scenarios``
    #: or ``seeding.heldout_scenarios``.
    scenarios: list[Scenario]
    task: TaskConfig
    sim: SimConfig
    decoder: GenomeDecoder


@dataclass
class UnitResult:
    episodes: list[list[EpisodeResult]]  # [genome][run]
    timings: dict[str, float]  # seconds, TIMING_KEYS


@contextmanager
def single_threaded() -> Iterator[None]:
    """Torch and numba on one thread: one worker per core, and the same arithmetic in every process."""
    torch_threads, numba_threads = torch.get_num_threads(), numba.get_num_threads()
    torch.set_num_threads(1)
    numba.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(torch_threads)
        numba.set_num_threads(numba_threads)


def network_commands(
    network: BatchedNetwork, observations: np.ndarray, outputs: np.ndarray | None = None
) -> np.ndarray:
    """Wheel commands (W, R, 2) in [-1, 1] for observations (W, R, inputs), genome g driving worlds
    g*k .. g*k+k-1 (every robot of a genome's worlds is one agent of its network).

    ``outputs``: a float32 (W, R, 2) array to hold the network outputs, kept by a loop that calls this
    every step so that nothing is allocated for them.
    """
    n_worlds, n_robots, width = observations.shape
    if outputs is None:
        outputs = np.empty((n_worlds, n_robots, network.n_outputs), dtype=np.float32)
    # A reshape of C-ordered arrays: views, no copies. Outputs in (0, 1) per genome and agent.
    network.activate_into(
        np.ascontiguousarray(observations).reshape(network.n_genomes, -1, width),
        outputs.reshape(network.n_genomes, -1, network.n_outputs),
    )
    commands = np.empty(outputs.shape)
    _wheel_commands(outputs, commands)
    return commands


@numba.njit(cache=True)
def _wheel_commands(outputs, commands):
    """commands = 2 * outputs - 1, rounded in float32 (the outputs' precision) as before, then widened."""
    flat_in, flat_out = outputs.reshape(-1), commands.reshape(-1)
    for i in range(flat_in.size):
        flat_out[i] = np.float32(2.0) * flat_in[i] - np.float32(1.0)


def genome_commands(
    genome: Genome, decoder: GenomeDecoder
) -> tuple[Morphology, Callable[[np.ndarray], np.ndarray]]:
    """A replay's robot and command source: one genome decoded and driving every robot as the evaluator
    decodes and drives it."""
    network, (morphology,) = decoder.decode([genome])
    return morphology, functools.partial(network_commands, network)


def drive(worlds: WorldBatch, network: BatchedNetwork, on_step: Callable[[], None] | None = None) -> float:
    """Run ``worlds`` to the end with ``network``'s genomes (see ``network_commands``).

    ``on_step`` is called after each control step (a replay takes its frames there). Returns the seconds
    spent in activation.
    """
    if worlds.n_worlds % network.n_genomes:
        raise ValueError(f"{worlds.n_worlds} worlds cannot be shared by {network.n_genomes} genomes")
    activation = 0.0
    outputs = np.empty((worlds.n_worlds, worlds.n_robots, network.n_outputs), dtype=np.float32)
    while not worlds.done.all():
        observations = worlds.observe()
        t0 = time.perf_counter()
        commands = network_commands(network, observations, outputs)
        activation += time.perf_counter() - t0
        worlds.act(commands)
        worlds.step()
        if on_step is not None:
            on_step()
    return activation


def distinct_scenarios(scenarios: list[Scenario], sim: SimConfig) -> list[Scenario]:
    """The scenarios whose episodes can differ: all, but the first alone where all start from one shared
    layout in a world that draws nothing from its seed afterwards. Those runs are one episode, bit for
    bit (the physics and the networks are deterministic, and an agent's outputs do not depend on its
    place in the batch), so one world per genome scores them all."""
    first = scenarios[0]
    shared = first.layout is not None and all(s.layout == first.layout for s in scenarios)
    if shared and not sim.draws_during_episode:
        return scenarios[:1]
    return scenarios


def distinct_runs(unit: Unit) -> list[Scenario]:
    """The unit's scenarios whose episodes can differ (``distinct_scenarios``)."""
    return distinct_scenarios(unit.scenarios, unit.sim)


def unit_worlds(
    unit: Unit, morphologies: list[Morphology], scenarios: list[Scenario] | None = None
) -> WorldBatch:
    """The unit's worlds for ``scenarios`` (default: all its runs'), genome-major: world
    g * len(scenarios) + r is genome g's run r."""
    scenarios = unit.scenarios if scenarios is None else scenarios
    worlds = [m for m in morphologies for _ in scenarios]
    return WorldBatch(worlds, scenarios * len(unit.genomes), unit.task, unit.sim)


def run_unit(unit: Unit) -> UnitResult:
    """The unit's episodes, a world per genome and distinct run (``distinct_runs``)."""
    return run_scenarios(unit, distinct_runs(unit))


def run_scenarios(unit: Unit, scenarios: list[Scenario]) -> UnitResult:
    """The unit's episodes from a world per genome and scenario of ``scenarios``: its runs', or the first
    of them where that one scores them all (``distinct_runs``); each genome's episodes are repeated to
    the unit's run count."""
    with single_threaded():
        start = time.perf_counter()
        n_genomes = len(unit.genomes)
        network, morphologies = unit.decoder.decode(unit.genomes)
        worlds = unit_worlds(unit, morphologies, scenarios)
        activation = drive(worlds, network)
        results = worlds.results()
        total = time.perf_counter() - start
    k, repeats = len(scenarios), len(unit.scenarios) // len(scenarios)
    episodes = [results[g * k : (g + 1) * k] * repeats for g in range(n_genomes)]
    timings = {key: worlds.timings[key] for key in ("physics", "sensing", "control")}
    timings["activation"] = activation
    timings["other"] = max(0.0, total - sum(timings.values()))
    return UnitResult(episodes, timings)
