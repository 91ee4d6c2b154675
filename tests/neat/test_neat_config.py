"""NEATConfig: the report's defaults, Stanley's settings, range checks, OmegaConf compatibility."""

import pytest
from omegaconf import OmegaConf

from neatm.neat import NEATConfig, WeightMutator


def test_defaults_are_the_reports_tables_6_to_8():
    c = NEATConfig()
    assert c.population_size == 100
    assert (c.survival_rate, c.elite_rate) == (0.3, 0.3)
    assert (c.c1, c.c2, c.c3, c.compat_threshold) == (1.0, 1.0, 0.4, 3.0)
    assert (c.initial_density, c.weight_range) == (0.5, 1.0)
    assert (c.p_crossover, c.p_weights, c.p_add_node, c.p_add_link, c.p_remove_link) == (
        0.5,
        0.493,
        0.001,
        0.005,
        0.001,
    )
    table8 = [(w.mutator, w.sigma, w.links, w.proportion, w.probability) for w in c.weight_mutations]
    perturb = [t for t in table8 if t[0] == WeightMutator.perturb]
    assert sorted({t[1] for t in perturb}) == [0.004, 0.2]
    assert all(t[4] == 0.1125 for t in perturb) and len(perturb) == 8
    reset = [t[4] for t in table8 if t[0] == WeightMutator.reset]
    assert reset == [0.03, 0.03, 0.03, 0.01]
    assert sum(t[4] for t in table8) == pytest.approx(1.0)


def test_stanley_settings():
    s = NEATConfig.stanley()
    assert s.population_size == 150
    assert s.compat_threshold == 3.0
    assert (s.p_add_node, s.p_add_link) == (0.03, 0.05)
    assert s.p_crossover / (s.p_crossover + s.p_weights) == pytest.approx(0.75)
    assert s.weight_mutations[0].proportion == 1.0  # most weight mutations touch every link
    assert s.crossover_mutation_prob == pytest.approx(0.8)
    assert NEATConfig.stanley(population_size=50).population_size == 50


@pytest.mark.parametrize(
    "field, value",
    [
        ("population_size", 1),
        ("survival_rate", 1.5),
        ("c3", -1.0),
        ("weight_range", 0.0),
        ("p_crossover", -0.1),
    ],
)
def test_bad_values_name_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        NEATConfig(**{field: value})


def test_all_zero_operator_probabilities_are_refused():
    with pytest.raises(ValueError, match="operator probabilities"):
        NEATConfig(p_crossover=0, p_weights=0, p_add_node=0, p_add_link=0, p_remove_link=0)


def test_omegaconf_structured_round_trip():
    cfg = OmegaConf.structured(NEATConfig)
    cfg.merge_with({"add_node_weights": "stanley", "weight_mutations": [{"probability": 1.0, "sigma": 0.1}]})
    obj = OmegaConf.to_object(cfg)
    assert isinstance(obj, NEATConfig)
    assert obj.add_node_weights.value == "stanley" and obj.weight_mutations[0].sigma == 0.1
    with pytest.raises(ValueError, match="survival_rate"):
        OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(NEATConfig), {"survival_rate": 2.0}))


def test_dict_round_trip_and_unknown_fields():
    s = NEATConfig.stanley()
    assert NEATConfig.from_dict(s.to_dict()) == s
    with pytest.raises(ValueError, match="unknown NEATConfig fields"):
        NEATConfig.from_dict({"popsize": 3})
