"""The genome decoder: a batch of genomes -> the networks and robots the worlds run (SharpNEAT's decoder).

One decoder is built from the run's configs (``GenomeDecoder.for_run``) and handed to everything that
turns genomes into behaviour: the evaluator's units, the replay of a saved genome and the run's replay
GIF. How a network is activated (cycles, slope, state kept or not) and where a robot's sensors come from
are therefore read in one place, so the evaluator, its workers and a replay can never disagree. It is a
frozen dataclass of plain values, so it pickles into worker processes and Ray actors with each unit.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

from neatm.checks import check_number
from neatm.morph.genes import morphology_of
from neatm.neat.config import NEATConfig
from neatm.neat.genome import Genome
from neatm.nn import BatchedNetwork, compile_genomes
from neatm.sim.morphology import Morphology

from .config import EvaluatorConfig


class Phenotypes(NamedTuple):
    """What a batch of genomes decodes to: row g of the network and ``morphologies[g]`` are genome g's."""

    network: BatchedNetwork
    morphologies: list[Morphology]


@dataclass(frozen=True)
class GenomeDecoder:
    #: Synchronous activation cycles per control step (the run's ``NEATConfig.activation_cycles``).
    cycles: int
    #: Sigmoid slope of every node (the run's ``NEATConfig.sigmoid_slope``).
    slope: float
    #: Carry network state from one control step to the next (``EvaluatorConfig.stateful``).
    stateful: bool
    #: None: genomes carry their sensors on their input nodes (both methods' genomes do). A Morphology:
    #: genomes carry no sensors and every one drives this robot (its inputs must match).
    morphology: Morphology | None = None

    def __post_init__(self) -> None:
        check_number("cycles", self.cycles, low=1, integer=True)
        check_number("slope", self.slope, low=0, low_open=True)

    @classmethod
    def for_run(
        cls, neat: NEATConfig, evaluator: EvaluatorConfig, morphology: Morphology | None = None
    ) -> GenomeDecoder:
        """The decoder of a run with these configs (activation as the NEAT operators assume it)."""
        return cls(neat.activation_cycles, neat.sigmoid_slope, evaluator.stateful, morphology)

    def morphology_of(self, genome: Genome) -> Morphology:
        if self.morphology is None:
            return morphology_of(genome)
        if genome.n_inputs != self.morphology.n_inputs:
            raise ValueError(
                f"genome {genome.id} has {genome.n_inputs} inputs but morphology {self.morphology.name!r} "
                f"has {self.morphology.n_inputs} (the bottom sensor plus {len(self.morphology.sensors)})"
            )
        return self.morphology

    def decode(self, genomes: Sequence[Genome]) -> Phenotypes:
        morphologies = [self.morphology_of(genome) for genome in genomes]
        network = compile_genomes(genomes, cycles=self.cycles, slope=self.slope, stateful=self.stateful)
        return Phenotypes(network, morphologies)
