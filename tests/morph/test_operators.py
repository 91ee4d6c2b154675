import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from neatm.morph.config import MorphConfig, MutationKind, PositionMutation
from neatm.morph.genes import morphology_of, sensor_nodes
from neatm.morph.operators import (
    AddSensor,
    SensorPositionMutation,
    clamp_orientation,
    move_sensor,
    wrap_bearing,
)
from neatm.morph.population import neatm_operators
from neatm.neat import AddLink, AddNode, Crossover, NEATConfig, RemoveLink, WeightMutation
from neatm.neat.config import WeightMutationSpec, WeightMutator
from neatm.neat.genome import NodeType
from neatm.sim.morphology import KHEPERA, MINIMAL, Morphology, Sensor, SensorType

from ..neat.neat_helpers import assert_valid
from .morph_helpers import context, genome_with


def binomial_ok(count: int, n: int, p: float, z: float = 4.5) -> bool:
    """Whether ``count`` successes in ``n`` draws is within z standard deviations of probability ``p``."""
    return abs(count - n * p) <= z * math.sqrt(n * p * (1 - p)) + 1


def test_bearing_wraps_and_orientation_clamps():
    assert wrap_bearing(math.pi + 0.1) == pytest.approx(-math.pi + 0.1)
    assert wrap_bearing(-math.pi - 0.1) == pytest.approx(math.pi - 0.1)
    assert wrap_bearing(0.3) == pytest.approx(0.3)
    assert clamp_orientation(2.0) == math.pi / 2
    assert clamp_orientation(-2.0) == -math.pi / 2
    assert clamp_orientation(0.2) == 0.2


def test_perturbation_near_the_limits_wraps_the_bearing_and_clamps_the_orientation():
    rng = np.random.default_rng(1)
    big = PositionMutation(1.0, MutationKind.perturb, 1, sigma_bearing=0.5, sigma_orientation=0.5)
    edge = Sensor(SensorType.IR, math.pi - 0.01, math.pi / 2 - 0.01)
    moved = [move_sensor(edge, big, rng) for _ in range(2000)]
    bearings = np.array([s.bearing for s in moved])
    orientations = np.array([s.orientation for s in moved])
    assert bearings.min() >= -math.pi and bearings.max() < math.pi
    assert (bearings < 0).mean() > 0.3  # pushed past pi, came back from -pi
    # Wrapped, the bearing change stays small: it is the same N(0, 0.5) step around the circle.
    steps = np.abs([wrap_bearing(b - edge.bearing) for b in bearings])
    assert np.median(steps) == pytest.approx(0.5 * 0.674, rel=0.15)
    assert orientations.max() == math.pi / 2 and orientations.min() >= -math.pi / 2
    assert (orientations == math.pi / 2).mean() > 0.3  # clamped, not wrapped or reflected
    assert all(s.type == SensorType.IR for s in moved)


def test_reset_draws_uniform_positions():
    rng = np.random.default_rng(2)
    reset = PositionMutation(1.0, MutationKind.reset, 1)
    moved = [move_sensor(Sensor(SensorType.ULTRASONIC, 0.0), reset, rng) for _ in range(4000)]
    b = np.array([s.bearing for s in moved])
    o = np.array([s.orientation for s in moved])
    assert b.std() == pytest.approx(2 * math.pi / math.sqrt(12), rel=0.05)
    assert o.std() == pytest.approx(math.pi / math.sqrt(12), rel=0.05)


def test_position_suboperator_frequencies_match_table_11():
    op = SensorPositionMutation(MorphConfig())
    rng = np.random.default_rng(3)
    n = 20000
    chosen = [op.choose(rng) for _ in range(n)]
    for row in MorphConfig().position_mutations:
        assert binomial_ok(sum(c == row for c in chosen), n, row.probability), row


def test_position_mutation_offspring_move_one_or_two_sensors_half_and_half():
    parent = genome_with(KHEPERA)
    op = SensorPositionMutation(MorphConfig())
    ctx = context(parent, seed=4)
    n, moved_counts = 4000, []
    for _ in range(n):
        child = op([parent], ctx)
        before, after = morphology_of(parent).sensors, morphology_of(child).sensors
        moved_counts.append(sum(a != b for a, b in zip(before, after, strict=True)))
        assert [s.type for s in after] == [s.type for s in before]
        assert child.links == parent.links
    # Table 11: 1 sensor in 22.5 + 22.5 + 5 %, 2 sensors in the other half.
    assert set(moved_counts) == {1, 2}
    assert binomial_ok(moved_counts.count(1), n, 0.5)
    assert morphology_of(parent).sensors == KHEPERA.sensors  # the parent is untouched


def test_position_mutation_of_a_genome_without_positioned_sensors_is_the_clone():
    parent = genome_with(Morphology(()))
    child = SensorPositionMutation(MorphConfig())([parent], context(parent))
    assert child.id != parent.id and child.nodes == parent.nodes


def test_add_sensor_appends_an_input_after_the_last_one_with_a_fresh_node():
    parent = genome_with(MINIMAL, n_hidden=3)
    ctx = context(parent, seed=5)
    child = AddSensor(MorphConfig())([parent], ctx)
    assert child.n_inputs == parent.n_inputs + 1
    new = child.input_nodes[-1]
    assert new.id not in {n.id for n in parent.nodes}
    assert new.innovation > max(n.innovation for n in parent.nodes)
    types = [n.type for n in child.nodes]
    assert types == sorted(types)  # bias, inputs, outputs, hidden: the new input is the last input column
    assert isinstance(new.payload, Sensor)
    assert morphology_of(child).sensors[:-1] == MINIMAL.sensors
    assert [lk.innovation for lk in child.links] == sorted(lk.innovation for lk in child.links)
    new_links = [lk for lk in child.links if lk.source == new.id]
    assert new_links and all(ctx.innovations.link(new.id, lk.target) == lk.innovation for lk in new_links)


def test_add_sensor_stops_at_the_cap_of_10_sensors():
    config = MorphConfig()
    assert config.max_sensors == 10
    g = genome_with(MINIMAL)
    ctx = context(g, seed=6)
    op = AddSensor(config)
    counts = []
    for _ in range(15):
        g = op([g], ctx)
        counts.append(g.n_inputs)
    # The bottom sensor counts: 10 sensors are the bottom one and 9 positioned sensors.
    assert counts == [4, 5, 6, 7, 8, 9, 10] + [10] * 8
    assert len(morphology_of(g).sensors) == 9
    assert KHEPERA.n_inputs + 3 == 10


def test_add_sensor_types_are_60_percent_ir():
    parent = genome_with(MINIMAL)
    ctx = context(parent, seed=7)
    op = AddSensor(MorphConfig())
    n = 3000
    types = [op([parent], ctx).input_nodes[-1].payload.type for _ in range(n)]
    assert binomial_ok(types.count(SensorType.IR), n, 0.6)
    positions = [op([parent], ctx).input_nodes[-1].payload for _ in range(1000)]
    assert np.std([s.bearing for s in positions]) == pytest.approx(2 * math.pi / math.sqrt(12), rel=0.1)


def test_add_sensor_links_with_density_0_1():
    parent = genome_with(MINIMAL, n_outputs=2, n_hidden=38)  # 40 possible targets
    ctx = context(parent, seed=8)
    op = AddSensor(MorphConfig())
    n = 2000
    counts = []
    for _ in range(n):
        child = op([parent], ctx)
        new = child.input_nodes[-1].id
        targets = [lk.target for lk in child.links if lk.source == new]
        assert len(set(targets)) == len(targets)
        assert all(child.node(t).type in (NodeType.OUTPUT, NodeType.HIDDEN) for t in targets)
        counts.append(len(targets))
    # Binomial(40, 0.1), with the empty draw replaced by one link (probability 0.9 ** 40 = 1.5 %).
    expected = 40 * 0.1 + 0.9**40
    assert np.mean(counts) == pytest.approx(expected, abs=4.5 * math.sqrt(40 * 0.09 / n))
    assert min(counts) == 1


def test_a_new_sensor_is_never_left_without_links():
    parent = genome_with(MINIMAL, n_outputs=1)
    ctx = context(parent, seed=9)
    for _ in range(200):
        child = AddSensor(MorphConfig())([parent], ctx)
        assert sum(lk.source == child.input_nodes[-1].id for lk in child.links) == 1


def _new_link_weights(config: MorphConfig, n: int, seed: int) -> np.ndarray:
    parent = genome_with(MINIMAL, n_hidden=18)
    ctx = context(parent, seed=seed)
    op = AddSensor(config)
    weights = []
    for _ in range(n):
        child = op([parent], ctx)
        weights += [lk.weight for lk in child.links if lk.source == child.input_nodes[-1].id]
    return np.array(weights)


def test_new_sensor_links_start_at_zero_and_get_the_weight_mutation_of_their_type():
    # Ultrasonic: table 8's N(0, 0.2) perturbation applied to every link from weight 0.
    w = _new_link_weights(MorphConfig(new_sensor_types={"ultrasonic": 1.0}), 600, seed=10)
    assert abs(w.mean()) < 0.03 and w.std() == pytest.approx(0.2, rel=0.08)
    assert np.all(w != 0)
    # IR: reset, uniform in the weight range [-1, 1].
    w = _new_link_weights(MorphConfig(new_sensor_types={"ir": 1.0}), 600, seed=11)
    assert w.min() >= -1 and w.max() <= 1 and w.std() == pytest.approx(1 / math.sqrt(3), rel=0.08)
    # A configured tiny perturbation: the weights are that small step away from 0, nothing else.
    config = MorphConfig(
        new_sensor_types={"ir": 1.0},
        new_sensor_weights={"ir": [WeightMutationSpec(1.0, WeightMutator.perturb, 1e-3, 0, 1.0)]},
    )
    w = _new_link_weights(config, 300, seed=12)
    assert np.all(np.abs(w) < 6e-3) and np.all(w != 0)
    assert w.std() == pytest.approx(1e-3, rel=0.1)


#: Every operator there is: NEAT's table 7 and NEAT-M's two, as a NEAT-M run builds them (table 10).
EVERY_OPERATOR = neatm_operators(NEATConfig(max_tries=5), MorphConfig(max_sensors=6))


def test_the_sequence_test_covers_every_operator():
    kinds = {type(op) for _, op in EVERY_OPERATOR}
    assert kinds == {
        Crossover,
        WeightMutation,
        AddNode,
        AddLink,
        RemoveLink,
        SensorPositionMutation,
        AddSensor,
    }


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), steps=st.lists(st.integers(0, len(EVERY_OPERATOR) - 1), max_size=40))
def test_any_operator_sequence_keeps_genomes_valid(seed, steps):
    a = genome_with(MINIMAL, n_hidden=1)
    ctx = context(a, seed, NEATConfig(max_tries=5))
    b = a.copy(1)
    for step in steps:
        op = EVERY_OPERATOR[step][1]
        if op.n_parents == 2:
            a.fitness, b.fitness = ctx.rng.random(), ctx.rng.random()
        a, b = op([a, b][: op.n_parents], ctx), a
        assert_valid(a, ctx.config)
        assert len(sensor_nodes(a)) + 1 == a.n_inputs <= 6  # NEAT-M's input layout and its sensor cap
