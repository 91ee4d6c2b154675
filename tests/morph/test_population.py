import math
from collections import Counter

import numpy as np
import pytest

from neatm.morph import (
    AddSensor,
    Method,
    MorphConfig,
    SensorDistance,
    SensorPositionMutation,
    load_population,
    make_population,
    morphology_of,
    neatm_operators,
    population_hooks,
)
from neatm.neat.config import NEATConfig
from neatm.neat.crossover import Crossover
from neatm.neat.operators import AddLink, AddNode, RemoveLink, WeightMutation
from neatm.neat.population import Population
from neatm.sim.morphology import KHEPERA, MINIMAL, Morphology, MorphologyError, Sensor, SensorType

from .morph_helpers import context, genome_with

TABLE_10 = {
    Crossover: 0.40,
    WeightMutation: 0.465,
    AddNode: 0.01,
    AddLink: 0.01,
    RemoveLink: 0.005,
    SensorPositionMutation: 0.10,
    AddSensor: 0.01,
}


def test_neatm_operator_list_is_table_10():
    ops = neatm_operators(NEATConfig(), MorphConfig())
    assert {type(op): p for p, op in ops} == pytest.approx(TABLE_10)
    assert sum(p for p, _ in ops) == pytest.approx(1.0)


class Counting:
    """Wraps an operator and counts the offspring it makes."""

    def __init__(self, op, counts: Counter) -> None:
        self.op, self.counts, self.n_parents = op, counts, op.n_parents

    def __call__(self, parents, ctx):
        self.counts[type(self.op)] += 1
        return self.op(parents, ctx)


def test_operator_frequencies_over_many_offspring_match_table_10():
    # One big species (no threshold adjustment), so every operator can be drawn for every child.
    neat = NEATConfig(population_size=200, compat_threshold=1e9, adjust_threshold=False)
    hooks = population_hooks("neatm", neat, MorphConfig())
    counts: Counter = Counter()
    hooks["operators"] = [(p, Counting(op, counts)) for p, op in hooks["operators"]]
    pop = Population(
        neat, MINIMAL.n_inputs, 2, seed=5, seed_genome=make_population("neatm", neat).genomes[0], **hooks
    )
    rng = np.random.default_rng(0)
    for _ in range(20):
        genomes = pop.ask()
        pop.tell(rng.random(len(genomes)))
    n = sum(counts.values())
    assert n > 2000
    for op_type, p in TABLE_10.items():
        sd = math.sqrt(n * p * (1 - p))
        assert abs(counts[op_type] - n * p) <= 4.5 * sd + 1, (op_type.__name__, counts[op_type], n * p)


def test_crossover_keeps_each_sensor_with_its_node():
    base = Morphology((Sensor(SensorType.IR, 0.0), Sensor(SensorType.ULTRASONIC, 0.0)))
    mom = genome_with(base, n_hidden=0, genome_id=1)
    # dad: the same nodes with other positions, plus a sensor of its own.
    dad = genome_with(
        Morphology((Sensor(SensorType.IR, 1.0, 0.5), Sensor(SensorType.ULTRASONIC, -2.0))), genome_id=2
    )
    ctx = context(mom, seed=3)
    dad = AddSensor(MorphConfig())([dad], ctx)
    for lk in dad.links:
        lk.weight = -0.25  # so a matching link's origin is visible
    crossover = Crossover()
    for dad_fitter in (False, True):
        mom.fitness, dad.fitness = (1.0, 2.0) if dad_fitter else (2.0, 1.0)
        best = dad if dad_fitter else mom
        for _ in range(50):
            child = crossover([mom, dad], ctx)
            # The child is the fitter parent's robot: its input nodes, in its order, with its sensors.
            assert [n.id for n in child.input_nodes] == [n.id for n in best.input_nodes]
            assert morphology_of(child) == morphology_of(best)
            for node in child.input_nodes:
                assert node.payload == best.node(node.id).payload
            ids = {n.id for n in child.nodes}
            assert all(lk.source in ids and lk.target in ids for lk in child.links)
    # Mixed weights show both parents contributed genes, yet the sensors came from the fitter one only.
    assert {lk.weight for lk in child.links} == {0.5, -0.25}


def test_make_population_starts_every_genome_from_the_start_morphology(tmp_path):
    pop = make_population("neatm", NEATConfig(population_size=10), seed=1)
    assert all(morphology_of(g).sensors == MINIMAL.sensors for g in pop.ask())
    assert isinstance(pop.distance, SensorDistance)
    path = tmp_path / "m.json"
    KHEPERA.save(path)
    pop = make_population(
        "neatm", NEATConfig(population_size=10), MorphConfig(start_morphology=str(path)), seed=1
    )
    assert all(morphology_of(g).sensors == KHEPERA.sensors for g in pop.ask())


def test_same_seed_same_population():
    a = make_population("neatm", NEATConfig(population_size=10), seed=7).ask()
    b = make_population("neatm", NEATConfig(population_size=10), seed=7).ask()
    assert [g.links for g in a] == [g.links for g in b]


def test_fixed_morphology_neat_never_changes_the_sensors():
    neat = NEATConfig(population_size=30)
    pop = make_population(Method.NEAT, neat, morphology="khepera", seed=2)
    assert not any(isinstance(op, (SensorPositionMutation, AddSensor)) for _, op in pop.operators)
    assert sorted(p for p, _ in pop.operators) == sorted([0.5, 0.493, 0.001, 0.005, 0.001])  # table 7
    rng = np.random.default_rng(1)
    for _ in range(10):
        genomes = pop.ask()
        pop.tell(rng.random(len(genomes)))
    assert all(morphology_of(g) == Morphology(KHEPERA.sensors) for g in pop.genomes)


def test_bad_input_is_refused_before_anything_is_built(tmp_path):
    neat = NEATConfig(population_size=10)
    with pytest.raises(ValueError, match="'neat' needs a morphology"):
        make_population("neat", neat)
    with pytest.raises(ValueError, match="'cmaes' is not a valid Method"):
        make_population("cmaes", neat, morphology="khepera")
    with pytest.raises(MorphologyError, match="unknown morphology 'hexapod'"):
        make_population("neatm", neat, morphology="hexapod")
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "neatm.morphology", "version": 1, "sensors": [{"type": "laser"}]}')
    with pytest.raises(MorphologyError, match="sensor 0 must have exactly the keys"):
        make_population("neat", neat, morphology=bad)
    with pytest.raises(ValueError, match="has 7 sensors .* more than max_sensors = 5"):
        make_population("neatm", neat, MorphConfig(max_sensors=5), morphology="khepera")


def test_saved_population_loads_with_its_sensors(tmp_path):
    neat = NEATConfig(population_size=20)
    morph = MorphConfig()
    morph.operators.add_sensor = 0.3  # many new sensors, so the file holds more than the start morphology
    pop = make_population("neatm", neat, morph, seed=3)
    rng = np.random.default_rng(2)
    for _ in range(5):
        genomes = pop.ask()
        pop.tell(rng.random(len(genomes)))
    assert max(g.n_inputs for g in pop.genomes) > MINIMAL.n_inputs
    path = tmp_path / "population.json"
    pop.save(path)
    loaded = load_population(path, "neatm", neat, morph)
    assert [morphology_of(g) for g in loaded.genomes] == [morphology_of(g) for g in pop.genomes]
    # Going on from the file gives the same run as never stopping.
    assert [g.links for g in loaded.ask()] == [g.links for g in pop.ask()]
    with pytest.raises(ValueError, match="different NEATConfig"):
        load_population(path, "neatm", NEATConfig(population_size=20, c3=0.5), morph)


def test_grown_genomes_feed_each_sensor_column_to_its_node_in_the_batched_network():
    torch = pytest.importorskip("torch")
    from neatm.neat.activation import activate
    from neatm.nn import compile_genomes

    morph = MorphConfig()
    morph.operators.add_sensor, morph.operators.add_node = 0.3, 0.2  # inputs added after hidden nodes
    pop = make_population("neatm", NEATConfig(population_size=30), morph, seed=4)
    rng = np.random.default_rng(0)
    for _ in range(8):
        genomes = pop.ask()
        pop.tell(rng.random(len(genomes)))
    genomes = pop.genomes
    assert len({g.n_inputs for g in genomes}) > 1 and any(g.hidden_nodes for g in genomes)
    net = compile_genomes(genomes)
    x = rng.random((len(genomes), 3, net.max_inputs)).astype(np.float32)
    out = net.activate(torch.from_numpy(x)).numpy()
    for i, g in enumerate(genomes):
        assert morphology_of(g).n_inputs == g.n_inputs  # the simulator's columns are the genome's inputs
        np.testing.assert_allclose(out[i], activate(g, x[i, :, : g.n_inputs])[0], atol=1e-5)
