"""NEAT-M's protocol switches (facts sheet (e), (f)): random start positions, remove link dropping
orphaned sensors, equation 4 as the original computed it, table 11's swapped sigmas, the 0.004 typo.
Each changes what it names and nothing else; today's values are the defaults."""

import math

import numpy as np
import pytest

from neatm.morph import MorphConfig, make_population, morphology_of, neatm_operators
from neatm.morph.distance import SensorDistance, sensor_differences
from neatm.morph.operators import RemoveLinkAndSensors, SensorPositionMutation
from neatm.neat import NEATConfig, RemoveLink, WeightMutation
from neatm.neat.genome import LinkGene
from neatm.sim.morphology import KHEPERA, MINIMAL, Morphology, Sensor, SensorType

from .morph_helpers import context, genome_with

IR, US = SensorType.IR, SensorType.ULTRASONIC


def test_random_start_positions_give_each_genome_its_own_uniform_sensors():
    neat = NEATConfig(population_size=50)
    fixed = make_population("neatm", neat, MorphConfig(), seed=0)
    assert {morphology_of(g).sensors for g in fixed.genomes} == {MINIMAL.sensors}
    drawn = make_population("neatm", neat, MorphConfig(random_start_positions=True), seed=0)
    sensors = [morphology_of(g).sensors for g in drawn.genomes]
    assert len(set(sensors)) == 50
    assert [s.type for s in sensors[0]] == [IR, US]  # the minimal morphology's types, in its order
    bearings = np.array([s.bearing for ss in sensors for s in ss])
    orientations = np.array([s.orientation for ss in sensors for s in ss])
    assert bearings.min() >= -math.pi and bearings.max() < math.pi and np.ptp(bearings) > 5
    assert np.abs(orientations).max() <= math.pi / 2 and np.ptp(orientations) > 2
    # nothing else: the same nodes (ids, types, innovations) and as many genomes
    ids = lambda g: [(n.id, n.type, n.innovation) for n in g.nodes]  # noqa: E731
    assert [ids(g) for g in fixed.genomes] == [ids(g) for g in drawn.genomes]
    # the fixed method never draws positions
    neat_pop = make_population("neat", neat, MorphConfig(random_start_positions=True), "khepera", seed=0)
    assert {morphology_of(g).sensors for g in neat_pop.genomes} == {KHEPERA.sensors}


@pytest.mark.parametrize("remove_sensors", [False, True])
def test_remove_link_drops_an_orphaned_sensor_only_under_original(remove_sensors):
    g = genome_with(Morphology((Sensor(IR, 0.5), Sensor(US, -0.5))))
    bottom, ir, us = (n.id for n in g.input_nodes)
    out0, out1 = (n.id for n in g.output_nodes)
    # each input's only link goes to output 0; two more links keep the genome at 5 (remove link's minimum)
    g.links += [LinkGene(30, g.bias_node.id, out1, 0.1), LinkGene(31, ir, out1, 0.1)]
    config = MorphConfig(remove_orphaned_sensors=remove_sensors)
    op = next(op for _, op in neatm_operators(NEATConfig(), config) if isinstance(op, RemoveLink))
    assert isinstance(op, RemoveLinkAndSensors) == remove_sensors
    lost = {}
    for seed in range(40):
        child = op([g], context(g, seed))
        gone = {(lk.source, lk.target) for lk in g.links} - {(lk.source, lk.target) for lk in child.links}
        (edge,) = gone
        lost[edge] = {n.id for n in g.input_nodes} - {n.id for n in child.input_nodes}
        morphology_of(child)  # still a valid NEAT-M genome
    assert lost[(bottom, out0)] == set()  # the bottom sensor (column 0) always stays
    assert lost[(ir, out0)] == set()  # the IR sensor still has its link to output 1
    assert lost[(us, out0)] == ({us} if remove_sensors else set())


def test_equation_4_as_the_original_computed_it():
    a = genome_with(Morphology((Sensor(IR, 3.0, 0.2), Sensor(US, 0.0, 0.0))))
    b = genome_with(Morphology((Sensor(IR, -3.0, -0.2), Sensor(US, 1.0, 0.0))))
    wrapped = (2 * math.pi - 6.0) / math.pi
    today = sensor_differences(a, b)
    assert today == pytest.approx(((wrapped + 1 / math.pi) / 2, (0.4 / (math.pi / 2)) / 2))
    # unwrapped: 6.0 rad is 6 / pi; with the bottom sensor a third, always equal, pair
    assert sensor_differences(a, b, wrap=False) == pytest.approx(((6.0 + 1.0) / math.pi / 2, today[1]))
    assert sensor_differences(a, b, wrap=False, count_bottom=True) == pytest.approx(
        ((6.0 + 1.0) / math.pi / 3, today[1] * 2 / 3)
    )
    original = MorphConfig(wrap_bearing_difference=False, count_bottom_sensor=True)
    delta_n = SensorDistance(NEATConfig(), MorphConfig(c4=0, c5=0))(a, b)
    assert SensorDistance(NEATConfig(), original)(a, b) == pytest.approx(
        delta_n + 0.4 * 7.0 / math.pi / 3 + 0.1 * today[1] * 2 / 3
    )


def test_swap_small_sigmas_swaps_only_table_11s_small_perturbation():
    rows = SensorPositionMutation(MorphConfig()).mutations
    swapped = SensorPositionMutation(MorphConfig(swap_small_sigmas=True)).mutations
    assert [(m.sigma_bearing, m.sigma_orientation) for m in rows[:2]] == [(0.005, 0.01)] * 2
    assert [(m.sigma_bearing, m.sigma_orientation) for m in swapped[:2]] == [(0.01, 0.005)] * 2
    assert swapped[2:] == rows[2:]
    assert [m.probability for m in swapped] == [m.probability for m in rows]


def weight_ops(morph_config):
    (op,) = [op for _, op in neatm_operators(NEATConfig(), morph_config) if isinstance(op, WeightMutation)]
    return [(type(sel).__name__, getattr(sel, "p", None), mut) for sel, mut in op.choices]


def test_link_weight_proportion_changes_only_the_4th_sub_operator():
    today, typo = weight_ops(MorphConfig()), weight_ops(MorphConfig(link_weight_proportion=0.004))
    assert today[3][1] == 0.02 and typo[3][1] == 0.004
    assert typo[:3] == today[:3] and typo[4:] == today[4:]
    with pytest.raises(ValueError, match="link_weight_proportion"):
        MorphConfig(link_weight_proportion=0.0)
