"""Where runs start: per-generation layouts (today), the run's one fixed layout (the report's runs), and
the held-out layouts no generation is scored on."""

from __future__ import annotations

import numpy as np
import pytest

from neatm.evaluate import EvaluatorConfig, make_evaluator, rollout
from neatm.evaluate.rollout import run_scenarios, unit_worlds
from neatm.evaluate.seeding import heldout_scenarios, heldout_seeds, layout_seed, scenario_seeds
from neatm.sim import WorldBatch

from .evaluate_scene import DECODER, RUNS, SIM, TASK, forward_genome


def evaluator(layouts="per_generation", seed=7, **config):
    config = EvaluatorConfig(backend="serial", runs=RUNS, progress=False, layouts=layouts, **config)
    return make_evaluator(config, TASK, SIM, seed, DECODER)


def starts(units) -> list[tuple[bytes, bytes]]:
    """Every world's start poses (robots, resources), world by world over the units."""
    out = []
    for unit in units:
        worlds = unit_worlds(unit, [DECODER.morphology_of(g) for g in unit.genomes])
        out += [(worlds.robots[w].tobytes(), worlds.resources[w].tobytes()) for w in range(worlds.n_worlds)]
    return out


def test_fixed_layouts_start_every_run_of_every_genome_of_every_generation_alike(genomes):
    with evaluator("fixed", chunk_genomes=2) as ev:
        poses = [p for generation in (0, 1, 5) for p in starts(ev.units(genomes, generation))]
    assert len(poses) == 3 * len(genomes) * RUNS and len(set(poses)) == 1
    # it is the layout a world seeded with the run's layout seed gets, and the seed decides it
    (alone,) = starts(evaluator("fixed").units(genomes[:1], 0)[:1])[:1]
    world = WorldBatch([DECODER.morphology_of(genomes[0])], [layout_seed(7)], TASK, SIM)
    assert alone == (world.robots[0].tobytes(), world.resources[0].tobytes())
    assert starts(evaluator("fixed", seed=8).units(genomes[:1], 0))[0] != alone


def test_per_generation_layouts_differ_by_run_and_generation_but_not_by_genome(genomes):
    with evaluator() as ev:
        gen0, gen1 = starts(ev.units(genomes, 0)), starts(ev.units(genomes, 1))
    runs0 = gen0[:RUNS]
    assert len(set(runs0)) == RUNS  # each run its own layout
    assert gen0 == runs0 * len(genomes)  # the same ones for every genome (common random numbers)
    assert not set(runs0) & set(gen1)


def test_fixed_layouts_change_the_start_only():
    # the seeds of the runs stay the generation's (they seed the world's noise): only the layout is shared
    with evaluator("fixed") as fixed, evaluator() as today:
        a, b = fixed.units([forward_genome()], 2)[0], today.units([forward_genome()], 2)[0]
    assert [s.seed for s in a.scenarios] == [s.seed for s in b.scenarios] == scenario_seeds(7, 2, RUNS)
    assert {s.layout for s in a.scenarios} == {layout_seed(7)} and {s.layout for s in b.scenarios} == {None}
    # today's world has no noise of its own, so the runs of a fixed layout are one episode repeated
    with evaluator("fixed") as fixed:
        (runs,) = fixed.evaluate([forward_genome()], 2).episodes
    assert len({e.fitness for e in runs}) == 1 and len({e.steps for e in runs}) == 1


@pytest.mark.parametrize("shuffled_order", [False, True])
def test_one_layout_in_a_world_without_noise_is_run_once_per_genome(genomes, monkeypatch, shuffled_order):
    """A fixed layout in a world that draws nothing after placing its bodies: one world per genome runs,
    and its episode is, bit for bit, each run's as every world run would give it. With MASON's shuffled
    order (a draw per step) every run is run."""
    sim = SIM.replace(drive={"shuffled_order": shuffled_order})
    built, real = [], rollout.WorldBatch
    monkeypatch.setattr(
        rollout, "WorldBatch", lambda *args, **kwargs: built.append(real(*args, **kwargs)) or built[-1]
    )
    config = EvaluatorConfig(backend="serial", runs=RUNS, progress=False, layouts="fixed", chunk_genomes=4)
    with make_evaluator(config, TASK, sim, 7, DECODER) as ev:
        units, scored = ev.units(genomes, 3), ev.evaluate(genomes, 3).episodes
    assert sum(w.n_worlds for w in built) == len(genomes) * (RUNS if shuffled_order else 1)
    every = [episodes for unit in units for episodes in run_scenarios(unit, unit.scenarios).episodes]
    assert scored == every


def test_heldout_layouts_are_their_own_and_score_the_mean():
    seeds = heldout_seeds(7, 20)
    assert seeds[:10] == heldout_seeds(7, 10) and len(set(seeds)) == 20
    seen = {layout_seed(7), *(s for g in range(50) for s in scenario_seeds(7, g, 5))}
    assert not seen & set(seeds)
    assert [s.seed for s in heldout_scenarios(EvaluatorConfig(heldout_layouts=4), 7)] == seeds[:4]
    with evaluator(heldout_layouts=4) as ev:
        result = ev.evaluate_heldout([forward_genome(0), forward_genome(1)])
        units = ev._units([forward_genome()], heldout_scenarios(ev.config, 7))
    assert [len(runs) for runs in result.episodes] == [4, 4]
    assert result.fitness[0] == pytest.approx(np.mean([e.fitness for e in result.episodes[0]]))
    assert len(set(starts(units))) == 4  # four distinct layouts
    with evaluator(heldout_layouts=0) as ev, pytest.raises(ValueError, match="heldout_layouts"):
        ev.evaluate_heldout([forward_genome()])


@pytest.mark.parametrize(
    ("field", "value"), [("layouts", "once"), ("heldout_layouts", -1), ("heldout_every", -1)]
)
def test_bad_values_name_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        EvaluatorConfig(**{field: value})
