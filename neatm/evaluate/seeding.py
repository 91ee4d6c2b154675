"""Common random numbers: the scenario seeds of a generation, the same for every genome.

The run seed's SeedSequence tree (INTERFACES.md, Randomness): spawn key (EVALUATION_STREAM,) is the
evaluation stream, (EVALUATION_STREAM, generation) one generation, (EVALUATION_STREAM, generation, run)
one scenario. The evolution stream (the Population's generator) sits elsewhere in the tree, so drawing
scenarios never shifts evolution's draws and vice versa.
"""

from __future__ import annotations

import numpy as np

#: Child index of the evaluation stream under the run seed (0 is left to evolution).
EVALUATION_STREAM = 1


def scenario_seeds(seed: int, generation: int, runs: int) -> list[int]:
    """One seed per run of ``generation``: every genome meets the same ``runs`` scenarios."""
    for name, value, low in (("seed", seed, 0), ("generation", generation, 0), ("runs", runs, 1)):
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < low:
            raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    sequence = np.random.SeedSequence(int(seed), spawn_key=(EVALUATION_STREAM, int(generation)))
    return [int(child.generate_state(1, np.uint64)[0]) for child in sequence.spawn(runs)]
