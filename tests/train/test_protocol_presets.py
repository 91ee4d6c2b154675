"""conf/protocol (report, the default; original) and conf/setup/original set only protocol fields, each
part's own, and leave today's behaviour reachable: every protocol field at its schema default is neatm
as it was before the presets."""

from __future__ import annotations

import dataclasses

import pytest

from neatm.evaluate.config import EvaluatorConfig
from neatm.morph.config import MorphConfig
from neatm.neat.config import NEATConfig
from neatm.train import to_container, to_train_config

from .helpers import train_config

#: The protocol fields of each part and their values under protocol=original (method-specific ones apart).
ORIGINAL = {
    "neat": {"initial_innovations": "per_genome", "sigmoid_slope": 4.9},  # and today's distance_n: one
    "morph": {
        "random_start_positions": True,
        "remove_orphaned_sensors": True,
        "wrap_bearing_difference": False,
        "count_bottom_sensor": True,
        "swap_small_sigmas": True,
        "link_weight_proportion": 0.004,
    },
    "evaluator": {"layouts": "fixed"},
}
ORIGINAL_NEAT_ONLY = {"first_link_always": True, "guarantee_input_link": False}
DEFAULTS = {"neat": NEATConfig(), "morph": MorphConfig(), "evaluator": EvaluatorConfig()}


def differences(config, part: str) -> dict:
    ours, default = getattr(config, part), DEFAULTS[part]
    return {
        f.name: getattr(ours, f.name)
        for f in dataclasses.fields(default)
        if getattr(ours, f.name) != getattr(default, f.name)
    }


def test_report_is_the_default_and_differs_from_today_only_in_equation_3s_n():
    config = train_config("+experiment=exp1")
    assert config.protocol == "report"
    assert differences(config, "neat") == {"distance_n": "larger"}
    assert differences(config, "morph") == {}
    assert differences(config, "evaluator") == {}
    assert config.evaluator.layouts == "per_generation"
    assert train_config("+experiment=exp1", "protocol=report") == config


@pytest.mark.parametrize("method", ["neat", "neatm"])
def test_original_sets_the_facts_sheets_values(method: str):
    config = train_config("+experiment=exp2", f"method={method}", "protocol=original")
    assert config.protocol == "original"
    neat = dict(ORIGINAL["neat"], **(ORIGINAL_NEAT_ONLY if method == "neat" else {}))
    assert differences(config, "neat") == neat
    morph = differences(config, "morph")
    morph.pop("start_morphology", None)  # method=neatm's own choice
    assert morph == ORIGINAL["morph"]
    assert config.evaluator.layouts == "fixed"
    assert to_train_config(to_container(config)) == config


def test_setup_original_is_the_reports_set_up_as_it_ran():
    setup = train_config("+experiment=exp1", "setup=original")
    spelled = ("world=original", "protocol=original", "morphology=khepera-original")
    assert setup == train_config("+experiment=exp1", *spelled)
    assert (setup.world, setup.protocol, setup.method) == ("original", "original", "neat")
    assert setup.morphology.name == "khepera-original"
    # NEAT-M keeps its minimal start under the set-up
    assert train_config("+experiment=exp1", "setup=original", "method=neatm").morphology.name == "minimal"
