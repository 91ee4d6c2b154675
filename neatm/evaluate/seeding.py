"""Where every scenario comes from: the run seed's SeedSequence tree (INTERFACES.md, Randomness).

Spawn key (EVALUATION_STREAM,) is the evaluation stream, (EVALUATION_STREAM, generation) one generation,
(EVALUATION_STREAM, generation, run) one scenario: common random numbers, the same for every genome of a
generation. (LAYOUT_STREAM,) is the one start layout of ``EvaluatorConfig.layouts`` = ``fixed``, and
(HELDOUT_STREAM, k) the k-th held-out layout, which no evolution run ever scores on. The evolution stream
(the Population's generator, child 0) sits elsewhere in the tree, so drawing scenarios never shifts
evolution's draws and vice versa.
"""

from __future__ import annotations

import numpy as np

from neatm.sim.world import Scenario

from .config import EvaluatorConfig

#: Children of the run seed: 0 is evolution's (neatm.train.loop.EVOLUTION_STREAM).
EVALUATION_STREAM = 1
LAYOUT_STREAM = 2
HELDOUT_STREAM = 3


def _check(**values: tuple[object, int]) -> None:
    for name, (value, low) in values.items():
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < low:
            raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")


def _seeds(seed: int, key: tuple[int, ...], n: int) -> list[int]:
    sequence = np.random.SeedSequence(int(seed), spawn_key=key)
    return [int(child.generate_state(1, np.uint64)[0]) for child in sequence.spawn(n)]


def scenario_seeds(seed: int, generation: int, runs: int) -> list[int]:
    """One seed per run of ``generation``: every genome meets the same ``runs`` scenarios."""
    _check(seed=(seed, 0), generation=(generation, 0), runs=(runs, 1))
    return _seeds(seed, (EVALUATION_STREAM, int(generation)), runs)


def layout_seed(seed: int) -> int:
    """The seed of the run's one fixed start layout (``layouts`` = ``fixed``)."""
    _check(seed=(seed, 0))
    return _seeds(seed, (LAYOUT_STREAM,), 1)[0]


def heldout_seeds(seed: int, n: int) -> list[int]:
    """The run's ``n`` held-out layouts: the first ``n`` of one sequence, so 20 extend 10."""
    _check(seed=(seed, 0), n=(n, 1))
    return _seeds(seed, (HELDOUT_STREAM,), n)


def generation_scenarios(config: EvaluatorConfig, seed: int, generation: int) -> list[Scenario]:
    """The scenarios every genome of ``generation`` is scored on: one per run, each run's seed seeding
    its world, all starting from the run's one layout when ``layouts`` is ``fixed``. The evaluator and
    the run's replay both take them from here."""
    layout = layout_seed(seed) if config.layouts == "fixed" else None
    return [Scenario(s, layout) for s in scenario_seeds(seed, generation, config.runs)]


def heldout_scenarios(config: EvaluatorConfig, seed: int) -> list[Scenario]:
    """The run's ``heldout_layouts`` held-out scenarios, each its own layout."""
    return [Scenario(s, heldout=True) for s in heldout_seeds(seed, config.heldout_layouts)]
