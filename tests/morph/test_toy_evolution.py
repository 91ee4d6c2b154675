"""NEAT-M on a toy task where sensor placement matters; no physics, the fitness read off the genome.

A single robot should report a light that sits behind it on its left (bearing 2.0 rad): output 0 high
when the light is on, low when it is off. A sensor reads max(0, cos(angle between the direction it faces
and the light)), so the start morphology's forward-facing sensors (facing 0 rad, 2.0 rad off) never see it
and every starting genome scores 0.5. Only moving (or adding) a sensor so that it faces the light, and
wiring it to output 0, scores more. Run as a script for the figures in the morph note:
``python tests/morph/test_toy_evolution.py``.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from neatm.morph import MorphConfig, make_population, morphology_of
from neatm.morph.operators import wrap_bearing
from neatm.neat.activation import activate
from neatm.neat.config import NEATConfig
from neatm.neat.genome import Genome

LIGHT = 2.0  # radians, left of straight back


def facing_error(genome: Genome) -> float:
    """Angle between the light and the direction of the sensor that faces it best (pi: no sensor)."""
    errors = [abs(wrap_bearing(LIGHT - s.bearing - s.orientation)) for s in morphology_of(genome).sensors]
    return min(errors, default=math.pi)


def toy_fitness(genome: Genome) -> float:
    sensors = morphology_of(genome).sensors
    seen = [max(0.0, math.cos(LIGHT - s.bearing - s.orientation)) for s in sensors]
    light_on = [0.0, *seen]  # column 0: the bottom sensor, dark here
    light_off = [0.0] * (1 + len(sensors))
    out, _ = activate(genome, np.array([light_on, light_off]))
    return 1.0 - 0.5 * (abs(1.0 - out[0, 0]) + abs(out[1, 0]))


def evolve_toy(
    seed: int,
    generations: int = 30,
    population_size: int = 60,
    method: str = "neatm",
    morph: MorphConfig | None = None,
) -> tuple[list[tuple[float, float]], Genome]:
    """Per generation (best fitness, best genome's facing error), and the final best genome."""
    neat = NEATConfig(population_size=population_size)
    pop = make_population(method, neat, morph or MorphConfig(), morphology="minimal", seed=seed)
    history = []
    for _ in range(generations):
        genomes = pop.ask()
        pop.tell([toy_fitness(g) for g in genomes])
        history.append((pop.best.fitness, facing_error(pop.best)))
    return history, pop.best


def test_sensors_move_toward_the_light_they_need():
    start = make_population("neatm", NEATConfig(population_size=60), seed=0).ask()
    assert all(facing_error(g) == LIGHT for g in start)
    assert all(abs(toy_fitness(g) - 0.5) < 1e-12 for g in start)  # blind: no genome can tell on from off
    history, _ = evolve_toy(seed=0)
    fitness, error = history[-1]
    # Generous bounds: the best robot sees the light (within 60 degrees of facing it) and uses it.
    assert error < math.radians(60), history
    assert fitness > 0.65, history


def test_with_the_sensor_operators_off_the_robot_stays_blind():
    history, best = evolve_toy(seed=0, generations=10, method="neat")
    assert all(f == 0.5 and e == LIGHT for f, e in history)
    assert (
        morphology_of(best).sensors == morphology_of(make_population("neatm", NEATConfig()).ask()[0]).sensors
    )


def _report(label: str, runs: list) -> None:
    print(label)
    for g in (0, 4, 9, 19, 29):
        f = [h[g][0] for h, _ in runs]
        e = [math.degrees(h[g][1]) for h, _ in runs]
        print(
            f"  gen {g + 1:2d}: best fitness median {np.median(f):.3f} [{min(f):.3f}, {max(f):.3f}]; "
            f"its facing error median {np.median(e):.0f} deg [{min(e):.0f}, {max(e):.0f}]"
        )
    added = [len(morphology_of(best).sensors) - 2 for _, best in runs]
    print(f"  final best: sensors added {added}")


if __name__ == "__main__":
    seeds = range(int(sys.argv[1]) if len(sys.argv) > 1 else 10)
    _report("NEAT-M, table 10", [evolve_toy(s) for s in seeds])
    no_add = MorphConfig()
    no_add.operators.add_sensor = 0.0
    _report("NEAT-M, add-sensor off (only position mutation)", [evolve_toy(s, morph=no_add) for s in seeds])
    _report("NEAT, fixed minimal morphology", [evolve_toy(s, method="neat") for s in seeds])
