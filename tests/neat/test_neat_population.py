"""The ask/tell Population: exact size, seeded determinism, save/load continuity, errors, extension points."""

import json
from dataclasses import dataclass

import numpy as np
import pytest

from neatm.neat import (
    Genome,
    NEATConfig,
    NodeGene,
    NodeType,
    Population,
    PopulationFileError,
    evolve,
    minimal_genome,
)
from neatm.neat.population import REBUILT, SAVED
from neatm.neat.xor import xor_score

from .neat_helpers import assert_valid

CFG = NEATConfig(population_size=40, p_add_node=0.05, p_add_link=0.1, p_remove_link=0.02)


def score(genomes):
    """A cheap deterministic fitness that rewards structure and weights (keeps species busy)."""
    return [len(g.links) * 0.1 + sum(abs(lk.weight) for lk in g.links) for g in genomes]


def fingerprint(pop):
    return [
        (
            g.id,
            g.fitness,
            [(n.id, int(n.type)) for n in g.nodes],
            [(lk.innovation, lk.weight, lk.enabled) for lk in g.links],
        )
        for g in pop.genomes
    ]


def test_initial_genomes():
    pop = Population(NEATConfig(), 6, 2, seed=1)
    assert len(pop.genomes) == 100
    for g in pop.genomes:
        assert_valid(g, pop.config)
        assert [n.type for n in g.nodes] == [NodeType.BIAS] + [NodeType.INPUT] * 6 + [NodeType.OUTPUT] * 2
        assert any(pop.genomes[0].node(lk.source).type == NodeType.INPUT for lk in g.links)
    # the same (source, target) has the same innovation in every genome
    numbers = {}
    for g in pop.genomes:
        for lk in g.links:
            assert numbers.setdefault((lk.source, lk.target), lk.innovation) == lk.innovation
    density = np.mean([len(g.links) for g in pop.genomes]) / (7 * 2)
    assert density == pytest.approx(0.5, abs=0.06)


def test_population_size_stays_exact_and_genomes_valid():
    pop = Population(CFG, 4, 2, seed=3)
    for _ in range(15):
        asked = pop.ask()
        assert len(pop.genomes) == CFG.population_size
        assert len({g.id for g in pop.genomes}) == CFG.population_size
        pop.tell(score(asked))
        for g in pop.genomes:
            assert_valid(g, CFG)
        assert sum(s.offspring_count for s in pop.species) == CFG.population_size
        assert pop.best is max(pop.genomes, key=lambda g: g.fitness) or pop.best.fitness >= max(
            g.fitness for g in pop.genomes
        )
    assert pop.generation == 14


def test_elites_and_the_best_are_not_asked_again():
    pop = Population(CFG, 4, 2, seed=4)
    pop.tell(score(pop.ask()))
    best = pop.best
    asked = pop.ask()
    assert best in pop.genomes and best not in asked
    assert all(np.isnan(g.fitness) for g in asked)
    assert pop.ask() == asked  # asking twice gives the same genomes
    again = Population(NEATConfig(population_size=40, reevaluate_elites=True), 4, 2, seed=4)
    again.tell(score(again.ask()))
    assert len(again.ask()) == 40


def test_seeded_determinism():
    a, b, c = (Population(CFG, 3, 2, seed=s) for s in (7, 7, 8))
    for pop in (a, b, c):
        evolve(CFG, score, 8, population=pop)
    assert fingerprint(a) == fingerprint(b)
    assert fingerprint(a) != fingerprint(c)


@pytest.mark.parametrize("stop_after_ask", [False, True])
def test_save_load_continues_exactly(tmp_path, stop_after_ask):
    straight = Population(CFG, 3, 2, seed=11)
    evolve(CFG, score, 12, population=straight)

    pop = Population(CFG, 3, 2, seed=11)
    evolve(CFG, score, 5, population=pop)
    if stop_after_ask:
        pop.ask()
    pop.save(tmp_path / "pop.json")
    resumed = Population.load(tmp_path / "pop.json")
    if stop_after_ask:
        resumed.tell(score(resumed.ask()))
        evolve(CFG, score, 6, population=resumed)
    else:
        evolve(CFG, score, 7, population=resumed)
    assert fingerprint(resumed) == fingerprint(straight)
    assert resumed.generation == straight.generation
    assert [s.to_dict() for s in resumed.species] == [s.to_dict() for s in straight.species]
    assert resumed.innovations.to_dict() == straight.innovations.to_dict()
    assert resumed.best.id == straight.best.id


def test_bad_files_give_clear_errors(tmp_path):
    pop = Population(CFG, 2, 1, seed=0)
    pop.tell(score(pop.ask()))
    path = tmp_path / "pop.json"
    pop.save(path)
    text = path.read_text()
    (tmp_path / "cut.json").write_text(text[: len(text) // 2])
    with pytest.raises(PopulationFileError, match="truncated"):
        Population.load(tmp_path / "cut.json")
    (tmp_path / "other.json").write_text(json.dumps({"format": "neatm.morphology", "version": 1}))
    with pytest.raises(PopulationFileError, match="not a neatm population file"):
        Population.load(tmp_path / "other.json")
    data = json.loads(text)
    data["version"] = 99
    (tmp_path / "v.json").write_text(json.dumps(data))
    with pytest.raises(PopulationFileError, match="version"):
        Population.load(tmp_path / "v.json")
    data = json.loads(text)
    del data["innovations"]
    (tmp_path / "k.json").write_text(json.dumps(data))
    with pytest.raises(PopulationFileError, match="innovations"):
        Population.load(tmp_path / "k.json")
    data = json.loads(text)
    data["genomes"][0]["links"] = [[1, 2]]
    (tmp_path / "g.json").write_text(json.dumps(data))
    with pytest.raises(PopulationFileError, match="malformed"):
        Population.load(tmp_path / "g.json")


def test_tell_checks_its_input():
    pop = Population(CFG, 2, 1, seed=0)
    with pytest.raises(RuntimeError, match="ask"):
        pop.tell([1.0] * 40)
    asked = pop.ask()
    with pytest.raises(ValueError, match="expects 40"):
        pop.tell([1.0] * 39)
    with pytest.raises(ValueError, match="finite"):
        pop.tell([float("nan")] + [1.0] * 39)
    with pytest.raises(ValueError, match=">= 0"):
        pop.tell([-1.0] + [1.0] * 39)
    pop.tell([1.0] * len(asked))


@dataclass(frozen=True)
class Tag:
    label: str


class TagCodec:
    def encode(self, payload):
        return {"label": payload.label}

    def decode(self, data):
        return Tag(data["label"])


def test_seed_genome_payloads_survive_evolution_and_files(tmp_path):
    seed = minimal_genome(3, 2)
    seed.nodes[2] = NodeGene(seed.nodes[2].id, NodeType.INPUT, seed.nodes[2].innovation, Tag("left"))
    pop = Population(CFG, 3, 2, seed=5, seed_genome=seed, payload_codec=TagCodec())
    evolve(CFG, score, 4, population=pop)
    for g in pop.genomes:
        assert [n.payload for n in g.input_nodes] == [None, Tag("left"), None]
    pop.save(tmp_path / "p.json")
    with pytest.raises(PopulationFileError, match="payload_codec"):
        Population.load(tmp_path / "p.json")
    back = Population.load(tmp_path / "p.json", payload_codec=TagCodec())
    assert [n.payload for n in back.genomes[0].input_nodes] == [None, Tag("left"), None]
    bare = Population(CFG, 3, 2, seed=5, seed_genome=seed)
    with pytest.raises(ValueError, match="payload_codec"):
        bare.save(tmp_path / "q.json")
    with pytest.raises(ValueError, match="inputs"):
        Population(CFG, 4, 2, seed=5, seed_genome=seed)


class Counting:
    """A custom mutation: copies its parent and counts the calls."""

    n_parents = 1

    def __init__(self):
        self.calls = 0

    def __call__(self, parents, ctx):
        self.calls += 1
        assert ctx.generation >= 1 and isinstance(ctx.rng, np.random.Generator)
        return parents[0].copy(ctx.new_genome_id())


def test_custom_operators_and_distance_are_used():
    op = Counting()
    calls = []

    def distance(a: Genome, b: Genome) -> float:
        calls.append(1)
        return 0.0  # everyone compatible: one species

    pop = Population(CFG, 2, 1, seed=0, operators=[(1.0, op)], distance=distance)
    evolve(CFG, score, 3, population=pop)
    assert op.calls > 0 and calls
    assert len(pop.species) == 1
    with pytest.raises(ValueError, match="not an operator"):
        Population(CFG, 2, 1, seed=0, operators=[(1.0, object())])


def test_evolve_validates_and_stops_early():
    with pytest.raises(ValueError, match="population= or"):
        evolve(CFG, score, 2)
    seen = []
    pop = evolve(
        CFG,
        score,
        10,
        n_inputs=2,
        n_outputs=1,
        seed=0,
        on_generation=lambda p: seen.append(1) or len(seen) == 3,
    )
    assert len(seen) == 3 and pop.generation == 2


def test_default_config_runs_a_task():
    """The report's configuration on XOR for a few generations: the machinery, not the quality."""
    cfg = NEATConfig()
    pop = evolve(cfg, lambda gs: [xor_score(g, cfg)[0] for g in gs], 5, n_inputs=2, n_outputs=1, seed=2)
    assert len(pop.genomes) == 100 and pop.best.fitness > 0


def test_seed_forms():
    a = Population(CFG, 2, 1, seed=np.random.SeedSequence(5))
    b = Population(CFG, 2, 1, seed=np.random.default_rng(np.random.SeedSequence(5)))
    assert fingerprint(a) == fingerprint(b)
    with pytest.raises(ValueError, match="PCG64"):
        Population(CFG, 2, 1, seed=np.random.Generator(np.random.MT19937(1)))


def test_every_attribute_is_saved_or_rebuilt_so_none_vanishes_after_a_load():
    pop = Population(CFG, 2, 1, seed=3)
    for _ in range(3):
        pop.tell(score(pop.ask()))
    saved = {attribute for attribute, _, _ in SAVED.values()}
    # A new attribute in __init__ fails here until it is saved (SAVED) or rebuilt on load (REBUILT).
    assert set(vars(pop)) == saved | set(REBUILT)
    loaded = Population.from_state(json.loads(json.dumps(pop.state_dict())))
    for key, (attribute, dump, _) in SAVED.items():
        assert dump(getattr(loaded, attribute)) == dump(getattr(pop, attribute)), key


def test_a_state_saved_without_its_config_needs_the_same_one():
    pop = Population(CFG, 2, 1, seed=3)
    state = pop.state_dict(include_config=False)
    assert "config" not in state
    assert Population.from_state(state, config=CFG).state_dict() == pop.state_dict()
    with pytest.raises(PopulationFileError, match="no 'config'"):
        Population.from_state(state)
    with pytest.raises(PopulationFileError, match="different NEATConfig"):
        Population.from_state(pop.state_dict(), config=NEATConfig())
