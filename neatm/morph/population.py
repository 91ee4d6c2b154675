"""The two methods as NEAT Populations: NEAT-M, and standard NEAT on a fixed morphology.

Both evolve the same genomes (input nodes carrying sensor genes, saved through ``SENSOR_CODEC``) from a
seed genome that carries the morphology. ``neatm`` adds the sensor operators with table 10's
probabilities and speciates with equation 4; ``neat`` is the same code with the sensor operators off:
table 7's operators and equation 3, so its morphology never changes.
"""

from __future__ import annotations

import dataclasses
import functools
from enum import StrEnum
from pathlib import Path
from typing import Any

import numpy as np

from neatm.neat.config import NEATConfig
from neatm.neat.context import Operator
from neatm.neat.genome import Genome
from neatm.neat.operators import RemoveLink, WeightMutation, neat_operators
from neatm.neat.population import Population, minimal_genome
from neatm.sim.morphology import Morphology, get_morphology

from .config import MorphConfig
from .distance import SensorDistance
from .genes import N_OUTPUTS, SENSOR_CODEC, with_morphology
from .operators import AddSensor, RemoveLinkAndSensors, SensorPositionMutation, randomise_positions


class Method(StrEnum):
    NEAT = "neat"  # controllers only, on a fixed morphology
    NEATM = "neatm"  # controllers and sensor morphologies


def neatm_operators(neat_config: NEATConfig, morph_config: MorphConfig) -> list[tuple[float, Operator]]:
    """Table 10: NEAT's operators (weight mutation still table 8's) plus the two sensor operators."""
    p = morph_config.operators
    return neat_operators(
        neat_config,
        p.crossover,
        p.link_weight,
        p.add_node,
        p.add_link,
        p.remove_link,
        (p.sensor_position, functools.partial(SensorPositionMutation, morph_config)),
        (p.add_sensor, functools.partial(AddSensor, morph_config)),
        weight_mutation=functools.partial(link_weight_mutation, neat_config, morph_config),
        remove_link_operator=RemoveLinkAndSensors if morph_config.remove_orphaned_sensors else RemoveLink,
    )


def link_weight_mutation(neat_config: NEATConfig, morph_config: MorphConfig) -> WeightMutation:
    """Table 8's sub-operators, the 4th selecting ``morph_config.link_weight_proportion`` of links if set."""
    specs = list(neat_config.weight_mutations)
    proportion = morph_config.link_weight_proportion
    if proportion is not None:
        if len(specs) < 4 or specs[3].links != 0:
            raise ValueError(
                "MorphConfig.link_weight_proportion needs NEATConfig.weight_mutations[3] to select a "
                "proportion of links (links: 0), as table 8's 4th sub-operator does"
            )
        specs[3] = dataclasses.replace(specs[3], proportion=proportion)
    return WeightMutation(specs)


def population_hooks(
    method: Method | str, neat_config: NEATConfig, morph_config: MorphConfig | None = None
) -> dict[str, Any]:
    """The ``operators``, ``distance`` and ``payload_codec`` a Population of ``method`` is built (or
    loaded) with; None for ``neat`` means the NEAT core's table-7 operators and equation 3."""
    method = Method(method)
    if method == Method.NEAT:
        return {"operators": None, "distance": None, "payload_codec": SENSOR_CODEC}
    morph_config = morph_config or MorphConfig()
    return {
        "operators": neatm_operators(neat_config, morph_config),
        "distance": SensorDistance(neat_config, morph_config),
        "payload_codec": SENSOR_CODEC,
    }


def resolve_morphology(
    method: Method | str, morph_config: MorphConfig | None, morphology: Morphology | str | Path | None
) -> Morphology:
    """The morphology every initial genome carries (a Morphology, a name or a JSON file)."""
    if isinstance(morphology, Morphology):
        return morphology
    if morphology is None:
        if Method(method) == Method.NEAT:
            raise ValueError(
                "the fixed-morphology method 'neat' needs a morphology ('khepera' or a JSON file)"
            )
        morphology = (morph_config or MorphConfig()).start_morphology
    return get_morphology(morphology)


def seed_genome(morphology: Morphology, n_outputs: int = N_OUTPUTS) -> Genome:
    """The genome every initial genome derives from: bias, the morphology's inputs, the outputs."""
    return with_morphology(minimal_genome(morphology.n_inputs, n_outputs), morphology)


def make_population(
    method: Method | str,
    neat_config: NEATConfig,
    morph_config: MorphConfig | None = None,
    morphology: Morphology | str | Path | None = None,
    seed: int | np.random.SeedSequence | np.random.Generator = 0,
    n_outputs: int = N_OUTPUTS,
) -> Population:
    """A Population of ``method`` (``neatm`` or ``neat``) starting from ``morphology``.

    ``morphology`` is a Morphology, a name (``khepera``, ``minimal``) or a JSON file; for ``neatm`` it
    defaults to ``morph_config.start_morphology``, ``neat`` needs it. ``seed`` seeds the evolution stream.
    Bad input (method, morphology, too many sensors for the cap) is refused before anything is built.
    """
    method = Method(method)
    morph_config = morph_config or MorphConfig()
    start = resolve_morphology(method, morph_config, morphology)
    if method == Method.NEATM and start.n_inputs > morph_config.max_sensors:
        raise ValueError(
            f"start morphology {start.name!r} has {start.n_inputs} sensors (bottom included), more than "
            f"max_sensors = {morph_config.max_sensors}"
        )
    random_start = method == Method.NEATM and morph_config.random_start_positions
    return Population(
        neat_config,
        start.n_inputs,
        n_outputs,
        seed,
        seed_genome=seed_genome(start, n_outputs),
        on_initial_genome=randomise_positions if random_start else None,
        **population_hooks(method, neat_config, morph_config),
    )


def load_population(
    path: str | Path, method: Method | str, neat_config: NEATConfig, morph_config: MorphConfig | None = None
) -> Population:
    """A saved Population of ``method``, with the same operators, distance and codec it was made with."""
    population = Population.load(path, **population_hooks(method, neat_config, morph_config))
    if population.config != neat_config:
        raise ValueError(f"{path}: saved with a different NEATConfig than the one given")
    return population
