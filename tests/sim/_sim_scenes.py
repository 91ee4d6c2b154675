"""Scripted scenes for the simulator tests: a WorldBatch of one world with given start poses."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from neatm.sim import KHEPERA, Morphology, SimConfig, TaskConfig, WorldBatch


def scene(
    robots,
    resources,
    sizes=(0,),
    sim: SimConfig | None = None,
    morphology: Morphology = KHEPERA,
    max_steps: int = 10_000,
) -> WorldBatch:
    """One world with robots (x, y, heading) and resources (x, y, angle) of the given sizes (0/1/2).

    The task lists resources large first, so give them in that order."""
    counts = [list(sizes).count(k) for k in range(3)]
    assert list(sizes) == sorted(sizes, reverse=True), "resources are ordered large, medium, small"
    task = TaskConfig(
        n_small=counts[0], n_medium=counts[1], n_large=counts[2], n_robots=len(robots), max_steps=max_steps
    )
    starts = [(np.array(resources, dtype=float), np.array(robots, dtype=float))]
    return WorldBatch([morphology], [0], task, sim or SimConfig(), starts=starts)


def drive(batch: WorldBatch, wheels, steps: int) -> None:
    """Drive every robot with the same (left, right) command for a number of control steps."""
    commands = np.broadcast_to(np.asarray(wheels, dtype=float), (batch.n_worlds, batch.n_robots, 2))
    for _ in range(steps):
        batch.act(commands)
        batch.step()


CONF = Path(__file__).resolve().parents[2] / "conf"


def preset(name: str, **overrides) -> SimConfig:
    """The SimConfig of a ``world`` preset (conf/world/NAME.yaml), as a training run composes it."""
    node = OmegaConf.merge(OmegaConf.structured(SimConfig), OmegaConf.load(CONF / "world" / f"{name}.yaml"))
    return OmegaConf.to_object(OmegaConf.merge(node, overrides))
