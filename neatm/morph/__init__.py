"""NEAT-M: sensor genes on input nodes, the sensor operators, equation 4, genome <-> Morphology, figure 18."""

from .config import MorphConfig, MutationKind, OperatorProbabilities, PositionMutation
from .distance import SensorDistance, sensor_differences
from .genes import (
    N_OUTPUTS,
    SENSOR_CODEC,
    SensorCodec,
    morphology_of,
    save_morphology,
    sensor_nodes,
    with_morphology,
)
from .operators import AddSensor, SensorPositionMutation
from .population import (
    Method,
    load_population,
    make_population,
    neatm_operators,
    population_hooks,
    seed_genome,
)

__all__ = [
    "N_OUTPUTS",
    "SENSOR_CODEC",
    "AddSensor",
    "Method",
    "MorphConfig",
    "MutationKind",
    "OperatorProbabilities",
    "PositionMutation",
    "SensorCodec",
    "SensorDistance",
    "SensorPositionMutation",
    "load_population",
    "make_population",
    "morphology_of",
    "neatm_operators",
    "population_hooks",
    "save_morphology",
    "seed_genome",
    "sensor_differences",
    "sensor_nodes",
    "with_morphology",
]
