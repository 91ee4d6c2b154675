import pytest
from omegaconf import OmegaConf

from neatm.morph.config import MorphConfig, MutationKind
from neatm.neat.config import WeightMutator


def test_defaults_are_tables_9_to_11():
    c = MorphConfig()
    assert (c.new_sensor_connection_density, c.c4, c.c5, c.max_sensors) == (0.1, 0.4, 0.1, 10)
    assert c.operators.as_dict() == {
        "crossover": 0.40,
        "link_weight": 0.465,
        "add_node": 0.01,
        "add_link": 0.01,
        "remove_link": 0.005,
        "sensor_position": 0.10,
        "add_sensor": 0.01,
    }
    rows = [
        (m.probability, m.kind, m.n_sensors, m.sigma_bearing, m.sigma_orientation)
        for m in c.position_mutations
    ]
    perturb, reset = MutationKind.perturb, MutationKind.reset
    assert rows == [
        (0.225, perturb, 1, 0.005, 0.01),
        (0.225, perturb, 2, 0.005, 0.01),
        (0.225, perturb, 1, 0.1, 0.05),
        (0.225, perturb, 2, 0.1, 0.05),
        (0.05, reset, 1, 0.0, 0.0),
        (0.05, reset, 2, 0.0, 0.0),
    ]
    assert c.new_sensor_types == {"ir": 0.6, "ultrasonic": 0.4}
    assert c.start_morphology == "minimal"


def test_hydra_structured_config_overrides_and_checks():
    schema = OmegaConf.structured(MorphConfig)
    yaml = """
    start_morphology: khepera
    position_mutations:
      - {probability: 1.0, kind: reset, n_sensors: 2}
    new_sensor_weights:
      ir: [{probability: 1.0, mutator: perturb, sigma: 0.5, links: 0, proportion: 1.0}]
      ultrasonic: [{probability: 1.0, mutator: perturb, sigma: 0.05, links: 0, proportion: 1.0}]
    """
    c = OmegaConf.to_object(OmegaConf.merge(schema, OmegaConf.create(yaml)))
    assert c.start_morphology == "khepera"
    assert c.position_mutations[0].kind == MutationKind.reset and c.position_mutations[0].n_sensors == 2
    assert c.new_sensor_weights["ir"][0].mutator == WeightMutator.perturb
    bad = OmegaConf.merge(schema, {"new_sensor_connection_density": 0.0})
    with pytest.raises(ValueError, match="new_sensor_connection_density"):
        OmegaConf.to_object(bad)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"c4": -0.1}, "c4 must be >= 0"),
        ({"max_sensors": 0}, "max_sensors must be >= 1"),
        ({"new_sensor_types": {"ir": 0.5, "camera": 0.5}}, "unknown sensor types \\['camera'\\]"),
        ({"new_sensor_types": {"ir": 0.0, "ultrasonic": 0.0}}, "at least one sensor type"),
        ({"new_sensor_weights": {"ir": []}}, "new_sensor_weights\\['ir'\\]: a sensor type that can be added"),
        ({"position_mutations": [{"probability": 1.0, "n_sensors": 3}]}, "n_sensors must be 1 or 2"),
        ({"position_mutations": [{"probability": 1.0, "kind": "perturb"}]}, "needs sigma_bearing"),
        ({"operators": {"crossover": -1.0}}, "operators.crossover"),
        ({"start_morphology": ""}, "start_morphology"),
    ],
)
def test_bad_values_name_the_field(kwargs, message):
    with pytest.raises(ValueError, match=message):
        MorphConfig(**kwargs)
