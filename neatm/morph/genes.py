"""Sensor genes: the sensor a NEAT-M input node carries, and genome <-> Morphology.

A sensor gene is the payload of an input node (``NodeGene.payload``): the simulator's own frozen
``Sensor`` (type, bearing, orientation), so a genome's morphology is read off its input nodes without a
translation step. Input 0 is the bottom (target-area) sensor: it has no position and payload None. Inputs
1.. carry a ``Sensor`` each, in input-column order, which is the simulator's observation-column order.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from neatm.jsonio import write_json
from neatm.neat.genome import Genome, NodeGene, NodeType
from neatm.sim.morphology import Morphology, MorphologyError, Sensor

_SENSOR_KEYS = {"type", "bearing", "orientation"}
#: A robot's network outputs: its two wheel commands, left and right (report s. 4.1.3).
N_OUTPUTS = 2


class SensorCodec:
    """The payload codec handed to the NEAT core so that genome files keep each input node's sensor."""

    def encode(self, payload: Sensor) -> dict[str, Any]:
        if not isinstance(payload, Sensor):
            raise TypeError(f"a NEAT-M input payload must be a Sensor, got {payload!r}")
        return payload.to_dict()

    def decode(self, data: Any) -> Sensor:
        if not isinstance(data, dict) or set(data) != _SENSOR_KEYS:
            raise MorphologyError(
                f"a sensor gene must have exactly the keys type, bearing, orientation; got {data!r}"
            )
        return Sensor(data["type"], data["bearing"], data["orientation"])


SENSOR_CODEC = SensorCodec()


def sensor_nodes(genome: Genome) -> list[NodeGene]:
    """The input nodes that carry a sensor (inputs 1..), in input-column order, checked."""
    inputs = genome.input_nodes
    if not inputs:
        raise ValueError(f"genome {genome.id} has no input nodes; NEAT-M needs at least the bottom sensor")
    if inputs[0].payload is not None:
        raise ValueError(
            f"genome {genome.id}: input 0 is the bottom sensor and must carry no sensor gene, "
            f"got {inputs[0].payload!r}"
        )
    for k, node in enumerate(inputs[1:], start=1):
        if not isinstance(node.payload, Sensor):
            raise ValueError(
                f"genome {genome.id}: input {k} (node {node.id}) carries no sensor gene ({node.payload!r})"
            )
    return inputs[1:]


def morphology_of(genome: Genome, name: str = "") -> Morphology:
    """The robot a genome describes: one sensor per input node after the bottom one, in column order."""
    return Morphology(tuple(n.payload for n in sensor_nodes(genome)), name=name)


def with_morphology(genome: Genome, morphology: Morphology) -> Genome:
    """A copy of ``genome`` whose input nodes carry ``morphology``'s sensors (input 0 the bottom one).

    Used to make a seed genome: the NEAT core builds a genome with ``morphology.n_inputs`` inputs, and
    this puts the sensors on them.
    """
    inputs = genome.input_nodes
    if len(inputs) != morphology.n_inputs:
        raise ValueError(
            f"genome {genome.id} has {len(inputs)} inputs but morphology {morphology.name!r} needs "
            f"{morphology.n_inputs} (the bottom sensor plus {len(morphology.sensors)})"
        )
    child = genome.copy()
    payloads = iter((None, *morphology.sensors))
    for node in child.nodes:
        if node.type == NodeType.INPUT:
            node.payload = next(payloads)
    return child


def save_morphology(genome: Genome, path: str | Path, name: str = "") -> Morphology:
    """Write a genome's morphology as the simulator's JSON (atomically), for replay or the fixed method."""
    morphology = morphology_of(genome, name=name or f"genome-{genome.id}")
    write_json(path, morphology.to_dict())
    return morphology
