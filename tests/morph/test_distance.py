import math

import pytest

from neatm.morph.config import MorphConfig
from neatm.morph.distance import SensorDistance, sensor_differences
from neatm.neat.config import NEATConfig
from neatm.neat.genome import LinkGene, NodeGene, NodeType
from neatm.neat.speciation import neat_distance
from neatm.sim.morphology import Morphology, Sensor, SensorType

from .morph_helpers import genome_with

IR, US = SensorType.IR, SensorType.ULTRASONIC


def pair(sensors_a, sensors_b):
    return genome_with(Morphology(tuple(sensors_a))), genome_with(Morphology(tuple(sensors_b)))


def test_equation_4_adds_the_mean_normalised_sensor_differences_by_hand():
    a, b = pair(
        [Sensor(IR, 0.0, 0.0), Sensor(US, math.pi / 2, 0.5)],
        [Sensor(IR, math.pi / 2, math.pi / 4), Sensor(US, -math.pi / 2, -0.5)],
    )
    # Same links and weights: delta_n = 0. Sensor 1: bearing pi/2 -> 0.5, orientation pi/4 -> 0.5.
    # Sensor 2: bearing pi apart -> 1.0, orientation 1.0 rad -> 1 / (pi/2) = 0.63662.
    assert neat_distance(a, b, NEATConfig()) == 0.0
    assert sensor_differences(a, b) == pytest.approx((0.75, (0.5 + 2 / math.pi) / 2))
    assert SensorDistance(NEATConfig(), MorphConfig())(a, b) == pytest.approx(
        0.4 * 0.75 + 0.1 * 0.568310, abs=1e-6
    )
    assert SensorDistance(NEATConfig(), MorphConfig())(b, a) == pytest.approx(0.356831, abs=1e-6)


def test_bearing_difference_is_taken_around_the_circle():
    a, b = pair([Sensor(IR, 3.0, 0.0)], [Sensor(IR, -3.0, 0.0)])
    # 6.0 rad apart one way, 2 pi - 6 = 0.28319 the other: normalised 0.090140.
    assert sensor_differences(a, b) == pytest.approx((0.090140, 0.0), abs=1e-6)
    assert SensorDistance(NEATConfig(), MorphConfig(c4=1.0))(a, b) == pytest.approx(0.090140, abs=1e-6)


def test_equation_4_on_top_of_equation_3_with_configured_constants():
    a, b = pair([Sensor(IR, 0.0, 1.0)], [Sensor(IR, 0.0, -1.0)])  # orientation 2 rad -> 4 / pi = 1.27324
    b.links[0].weight = 0.0  # one matching link 0.5 apart (2 matching links: mean 0.25)
    b.links.append(LinkGene(99, 1, 4, 0.3))  # one excess link
    neat = NEATConfig(c1=1.0, c3=0.4)
    # delta_n = 1 * 1 excess + 0.4 * 0.25 = 1.1; + c4 * 0 + c5 * 1.27324 with c5 = 0.5.
    assert neat_distance(a, b, neat) == pytest.approx(1.1)
    assert SensorDistance(neat, MorphConfig(c5=0.5))(a, b) == pytest.approx(1.1 + 0.5 * 4 / math.pi)


def test_only_sensors_on_the_same_node_match():
    a, b = pair([Sensor(IR, 0.0, 0.0)], [Sensor(IR, 1.0, 0.0)])
    # b gains a sensor node a does not have, far from everything: it does not enter B or O.
    b.nodes.insert(3, NodeGene(77, NodeType.INPUT, 77, Sensor(US, -3.0, 1.5)))
    assert sensor_differences(a, b) == pytest.approx((1.0 / math.pi, 0.0))
    # Without any matching positioned sensor both terms are 0 (the bottom sensor has no position).
    a, b = pair([], [])
    assert sensor_differences(a, b) == (0.0, 0.0)


def test_genomes_incompatible_by_equation_3_stay_incompatible():
    a, b = pair([Sensor(IR, 0.0, 0.0)], [Sensor(IR, 0.0, 0.0)])
    b.links = [LinkGene(200, 1, 5, 0.1)]
    assert SensorDistance(NEATConfig(), MorphConfig())(a, b) == math.inf
