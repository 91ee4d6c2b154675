"""NEAT-M's two operators (report s. 3.2.2): sensor position mutation (table 11) and add sensor.

Both follow the NEAT core's operator protocol (``n_parents``, ``op(parents, ctx) -> child``), clone the
parent and change the clone, and, like NEAT's structural mutations, return the unchanged clone when there
is nothing to do (no positioned sensor to move; the sensor cap reached).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from neatm.neat.context import ReproductionContext, weighted_choice
from neatm.neat.genome import Genome, LinkGene, NodeGene, NodeType
from neatm.neat.operators import RemoveLink, WeightMutation, sort_links
from neatm.sim.morphology import Sensor, SensorType

from .config import MorphConfig, MutationKind, PositionMutation
from .genes import sensor_nodes

BEARING_LIMIT = math.pi
ORIENTATION_LIMIT = math.pi / 2


def wrap_bearing(b: float) -> float:
    """Into [-pi, pi): the rim is a circle, so a bearing pushed past pi comes back from -pi."""
    return (b + math.pi) % (2 * math.pi) - math.pi


def clamp_orientation(o: float) -> float:
    """Into [-pi/2, pi/2]: a sensor cannot face into the body, so the orientation stops at the limit."""
    return min(ORIENTATION_LIMIT, max(-ORIENTATION_LIMIT, o))


def random_sensor_position(rng: np.random.Generator) -> tuple[float, float]:
    """(bearing, orientation), uniform over the valid ranges."""
    return float(rng.uniform(-BEARING_LIMIT, BEARING_LIMIT)), float(
        rng.uniform(-ORIENTATION_LIMIT, ORIENTATION_LIMIT)
    )


def move_sensor(sensor: Sensor, mutation: PositionMutation, rng: np.random.Generator) -> Sensor:
    """One table-11 change of one sensor's position; its type never changes."""
    if mutation.kind == MutationKind.reset:
        bearing, orientation = random_sensor_position(rng)
    else:
        db, do = rng.standard_normal(2)
        bearing = wrap_bearing(sensor.bearing + mutation.sigma_bearing * float(db))
        orientation = clamp_orientation(sensor.orientation + mutation.sigma_orientation * float(do))
    return Sensor(sensor.type, bearing, orientation)


class SensorPositionMutation:
    """Table 11: one sub-operator drawn by probability moves one or two distinct random sensors."""

    n_parents = 1

    def __init__(self, config: MorphConfig) -> None:
        rows = list(config.position_mutations)
        if config.swap_small_sigmas:  # the original's argument order for table 11's first two rows
            rows[:2] = [
                dataclasses.replace(m, sigma_bearing=m.sigma_orientation, sigma_orientation=m.sigma_bearing)
                for m in rows[:2]
            ]
        self.mutations = [m for m in rows if m.probability > 0]

    def choose(self, rng: np.random.Generator) -> PositionMutation:
        return weighted_choice(self.mutations, [m.probability for m in self.mutations], rng)

    def __call__(self, parents: Sequence[Genome], ctx: ReproductionContext) -> Genome:
        child = parents[0].copy(ctx.new_genome_id())
        mutation = self.choose(ctx.rng)
        nodes = sensor_nodes(child)
        k = min(mutation.n_sensors, len(nodes))
        for i in ctx.rng.choice(len(nodes), size=k, replace=False) if k else ():
            nodes[i].payload = move_sensor(nodes[i].payload, mutation, ctx.rng)
        return child


class AddSensor:
    """A new input node carrying a random sensor, linked into the network sparsely (s. 3.2.2, table 9).

    The sensor's type is drawn with ``new_sensor_types`` (IR 60 %, ultrasonic 40 %), its position uniformly.
    The node comes from ``InnovationTable.new_node()`` and goes after the last input, so it becomes the
    last observation column. Each output and hidden node gets a link from it with probability
    ``new_sensor_connection_density``; when none does, one random target is linked (as NEAT's initial
    genomes guarantee an input link), since a sensor without links could not change behaviour. The links
    start at weight 0 and then get the weight mutation configured for the sensor's type.
    """

    n_parents = 1

    def __init__(self, config: MorphConfig) -> None:
        self.max_sensors = config.max_sensors
        self.density = config.new_sensor_connection_density
        types = [(SensorType(t), p) for t, p in config.new_sensor_types.items() if p > 0]
        self.types = [t for t, _ in types]
        self.type_probabilities = [p for _, p in types]
        self.weights = {t: WeightMutation(config.new_sensor_weights[t.value]) for t in self.types}

    def __call__(self, parents: Sequence[Genome], ctx: ReproductionContext) -> Genome:
        child = parents[0].copy(ctx.new_genome_id())
        sensor_nodes(child)  # a genome without NEAT-M's input layout is refused before anything changes
        # The cap counts every sensor, the bottom one included (MorphConfig.max_sensors).
        if child.n_inputs >= self.max_sensors:
            return child
        rng = ctx.rng
        sensor_type = weighted_choice(self.types, self.type_probabilities, rng)
        sensor = Sensor(sensor_type, *random_sensor_position(rng))
        node_id, innovation = ctx.innovations.new_node()
        last_input = max(i for i, n in enumerate(child.nodes) if n.type == NodeType.INPUT)
        child.nodes.insert(last_input + 1, NodeGene(node_id, NodeType.INPUT, innovation, sensor))

        targets = [n.id for n in child.nodes if n.type in (NodeType.OUTPUT, NodeType.HIDDEN)]
        chosen = [t for t, u in zip(targets, rng.random(len(targets)), strict=True) if u < self.density]
        if not chosen:
            chosen = [targets[int(rng.integers(len(targets)))]]
        links = [LinkGene(ctx.innovations.link(node_id, t), node_id, t, 0.0, True) for t in chosen]
        self.weights[sensor_type].mutate(links, rng, ctx.config.weight_range)
        child.links.extend(links)
        sort_links(child)
        return child


class RemoveLinkAndSensors(RemoveLink):
    """The original NEAT-M's remove link: a positioned sensor left without links goes with the link.

    The bottom sensor stays (every robot's observation column 0), unlike the original's
    (``MorphConfig.remove_orphaned_sensors``).
    """

    def prunable(self, node: NodeGene) -> bool:
        return super().prunable(node) or (node.type == NodeType.INPUT and isinstance(node.payload, Sensor))


def randomise_positions(genome: Genome, rng: np.random.Generator) -> None:
    """Every positioned sensor of ``genome`` at a uniformly random place (the original's start genomes)."""
    for node in sensor_nodes(genome):
        node.payload = Sensor(node.payload.type, *random_sensor_position(rng))
