"""The replay GIF a run stores: the final best genome in one of the last generation's scenarios.

The episode is driven exactly as the evaluator drives it (``neatm.evaluate.rollout.drive``, the same
network settings and scenario seed), so the picture shows what was scored, frame by frame.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from neatm.evaluate.rollout import drive
from neatm.evaluate.seeding import scenario_seeds
from neatm.morph.genes import morphology_of
from neatm.neat.genome import Genome
from neatm.nn import compile_genomes
from neatm.sim import WorldBatch
from neatm.sim.render import render_frame, save_gif

from .config import TrainConfig


def write_replay(genome: Genome, config: TrainConfig, generation: int, path: str | Path) -> Path:
    """Render ``genome`` in the first scenario of ``generation`` to an animated GIF at ``path``."""
    replay = config.replay
    # The robots never see the step limit, so a shorter episode is the same trajectory, cut.
    task = config.task
    if replay.steps is not None and replay.steps < task.max_steps:
        task = dataclasses.replace(task, max_steps=replay.steps)
    seed = scenario_seeds(config.seed, generation, config.evaluator.runs)[0]
    worlds = WorldBatch([morphology_of(genome)], [seed], task, config.sim)
    network = compile_genomes(
        [genome], cycles=config.evaluator.activation_cycles, stateful=config.evaluator.stateful
    )
    frames = [render_frame(worlds.snapshot(0), config.sim, replay.scale)]

    def capture() -> None:
        step = int(worlds.steps[0])
        if step % replay.every == 0 or worlds.done[0]:
            frames.append(render_frame(worlds.snapshot(0), config.sim, replay.scale))

    drive(worlds, network, on_step=capture)
    return save_gif(frames, path, fps=replay.fps)
