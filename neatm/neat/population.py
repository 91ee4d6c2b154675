"""The ask/tell driver: Population and evolve().

``ask()`` returns the genomes that need a fitness (the whole first generation; later only the new
children, since Encog keeps the scores of elites and the carried best unless ``reevaluate_elites``);
``tell(fitnesses)`` scores them and speciates. The next ``ask()`` breeds the next generation. The whole
state (genomes, species, innovation table, generation, RNG state) saves to one versioned JSON file, and
loading it and going on gives the same run as never stopping.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from neatm.jsonio import read_versioned, write_json

from .config import InitialInnovations, NEATConfig
from .context import Operator, ReproductionContext
from .genome import Genome, LinkGene, NodeGene, NodeType
from .innovation import InnovationTable
from .operators import default_operators, random_weight
from .reproduction import Reproduction
from .serialization import (
    POPULATION_FORMAT,
    VERSION,
    PayloadCodec,
    PopulationFileError,
    genome_from_dict,
    genome_to_dict,
    require,
)
from .speciation import Distance, Speciation, Species, neat_distance


def minimal_genome(n_inputs: int, n_outputs: int) -> Genome:
    """Bias (id 0), inputs 1..n_inputs, outputs after them; no links. Innovation numbers equal the ids."""
    if n_inputs < 0 or n_outputs < 1:
        raise ValueError(f"need n_inputs >= 0 and n_outputs >= 1, got {n_inputs} and {n_outputs}")
    types = [NodeType.BIAS] + [NodeType.INPUT] * n_inputs + [NodeType.OUTPUT] * n_outputs
    return Genome(id=-1, nodes=[NodeGene(i, t, i) for i, t in enumerate(types)], links=[])


class Population:
    def __init__(
        self,
        config: NEATConfig,
        n_inputs: int,
        n_outputs: int,
        seed: int | np.random.SeedSequence | np.random.Generator,
        operators: Sequence[tuple[float, Operator]] | None = None,
        distance: Distance | None = None,
        seed_genome: Genome | None = None,
        payload_codec: PayloadCodec | None = None,
        on_initial_genome: Callable[[Genome, np.random.Generator], None] | None = None,
    ) -> None:
        """``on_initial_genome(genome, rng)`` may change each initial genome's node payloads before its
        links are drawn, with the evolution generator (NEAT-M's random start positions)."""
        if not isinstance(config, NEATConfig):
            raise TypeError(f"config must be a NEATConfig, got {type(config).__name__}")
        if seed_genome is None:
            seed_genome = minimal_genome(n_inputs, n_outputs)
        elif (seed_genome.n_inputs, seed_genome.n_outputs) != (n_inputs, n_outputs):
            raise ValueError(
                f"seed_genome has {seed_genome.n_inputs} inputs and {seed_genome.n_outputs} outputs, "
                f"not {n_inputs} and {n_outputs}"
            )
        if seed_genome.hidden_nodes:
            raise ValueError("seed_genome must have no hidden nodes (its links are drawn afresh)")
        if not seed_genome.nodes or seed_genome.nodes[0].type != NodeType.BIAS:
            raise ValueError("seed_genome must start with its bias node")
        self.config = config
        self.n_inputs, self.n_outputs = int(n_inputs), int(n_outputs)
        self.operators = list(default_operators(config) if operators is None else operators)
        self.reproduction = Reproduction(self.operators)
        self.distance = distance if distance is not None else partial(neat_distance, config=config)
        self.speciation = Speciation(config, self.distance)
        self.payload_codec = payload_codec
        self._asked: list[Genome] | None = None
        self.rng = np.random.default_rng(seed)
        if not isinstance(self.rng.bit_generator, np.random.PCG64):
            raise ValueError("seed: a Generator must use PCG64 (its state is saved with the population)")
        template = Genome(-1, seed_genome.nodes, [])
        self.innovations = InnovationTable.for_genome(template)
        first_local = self.innovations.next_innovation
        if config.initial_innovations == InitialInnovations.per_genome:
            # every genome-local number lies below the table's: later links never reuse one
            self.innovations.next_innovation += (n_inputs + 1) * n_outputs
        self.generation = 0
        self.best: Genome | None = None
        self._evaluated = False
        self._next_genome_id = 0
        self.genomes = [
            self._initial_genome(template, first_local, on_initial_genome)
            for _ in range(config.population_size)
        ]

    def _new_genome_id(self) -> int:
        self._next_genome_id += 1
        return self._next_genome_id - 1

    def _initial_genome(
        self,
        template: Genome,
        first_local: int,
        on_initial_genome: Callable[[Genome, np.random.Generator], None] | None,
    ) -> Genome:
        """Each bias/input -> output link with probability ``initial_density`` (Encog, section 1.3).

        Sources in node order (bias first), for each the outputs in order: that is also the creation
        order that numbers the links with ``initial_innovations`` = ``per_genome``.
        """
        cfg, rng = self.config, self.rng
        g = template.copy(self._new_genome_id())
        if on_initial_genome is not None:
            on_initial_genome(g, rng)
        sources = [nd for nd in g.nodes if nd.type in (NodeType.BIAS, NodeType.INPUT)]
        inputs = [nd for nd in sources if nd.type == NodeType.INPUT]
        outputs = g.output_nodes
        per_genome = cfg.initial_innovations == InitialInnovations.per_genome

        def add(src: NodeGene, dst: NodeGene) -> None:
            w = random_weight(rng, cfg.init_weight_range)
            number = first_local + len(g.links) if per_genome else self.innovations.link(src.id, dst.id)
            g.links.append(LinkGene(number, src.id, dst.id, w))

        from_input = False
        for src in sources:
            for dst in outputs:
                # Encog 3.3 creates its first candidate (bias -> output 0) without a draw
                if (cfg.first_link_always and not g.links) or rng.random() < cfg.initial_density:
                    add(src, dst)
                    from_input |= src.type == NodeType.INPUT
        if cfg.guarantee_input_link and inputs and not from_input:
            add(inputs[int(rng.integers(len(inputs)))], outputs[int(rng.integers(len(outputs)))])
        g.links.sort(key=lambda lk: lk.innovation)
        return g

    # --- ask / tell ---

    @property
    def species(self) -> list[Species]:
        return self.speciation.species

    @property
    def threshold(self) -> float:
        """The current compatibility threshold."""
        return self.speciation.threshold

    def ask(self) -> list[Genome]:
        """The genomes to evaluate; breeds the next generation first if this one has been told."""
        if self._evaluated:
            self._breed()
        if self.config.reevaluate_elites:
            self._asked = list(self.genomes)
        else:
            self._asked = [g for g in self.genomes if math.isnan(g.fitness)]
        return list(self._asked)

    def tell(self, fitnesses: Sequence[float] | np.ndarray) -> None:
        """One fitness per genome of the last ``ask()``, in order; finite, >= 0, higher is better."""
        if self._asked is None:
            raise RuntimeError("tell() needs a preceding ask()")
        f = np.asarray(fitnesses, dtype=np.float64)
        if f.shape != (len(self._asked),):
            raise ValueError(f"tell() expects {len(self._asked)} fitnesses, got shape {f.shape}")
        if not np.all(np.isfinite(f)) or np.any(f < 0):
            bad = [float(x) for x in f if not (math.isfinite(x) and x >= 0)][:5]
            raise ValueError(
                f"fitnesses must be finite and >= 0 (offspring shares are proportional), got {bad}"
            )
        for g, v in zip(self._asked, f, strict=True):
            g.fitness = g.adjusted_fitness = float(v)
        champion = max(self.genomes, key=lambda g: g.fitness)  # the first of equals, as Encog's scan
        carried = self.best is not None and any(g is self.best for g in self.genomes)
        if not carried or champion.fitness > self.best.fitness:
            self.best = champion
        self.speciation.speciate(self.genomes, self.best)
        self._asked = None
        self._evaluated = True

    def _breed(self) -> None:
        if self.config.innovations_per_generation:
            self.innovations.clear()
        ctx = ReproductionContext(
            self.rng, self.innovations, self.config, self.generation + 1, self._new_genome_id
        )
        assert self.best is not None
        self.genomes = self.reproduction.next_generation(self.species, self.best, ctx)
        self.generation += 1
        self._evaluated = False

    # --- persistence ---

    def genome_pool(self) -> dict[int, Genome]:
        """Every genome the state refers to (population, species leaders and members, the best), by id."""
        pool: dict[int, Genome] = {g.id: g for g in self.genomes}
        for s in self.species:
            for g in [s.leader, *s.members]:
                pool.setdefault(g.id, g)
        if self.best is not None:
            pool.setdefault(self.best.id, self.best)
        return pool

    def state_dict(self, include_config: bool = True) -> dict[str, Any]:
        """The whole state as JSON values; ``include_config=False`` leaves the NEAT config out for a
        container that stores it already (a training checkpoint), to be passed to ``from_state``."""
        data: dict[str, Any] = {"format": POPULATION_FORMAT, "version": VERSION}
        if include_config:
            data["config"] = self.config.to_dict()
        data.update(n_inputs=self.n_inputs, n_outputs=self.n_outputs)
        data["genomes"] = [genome_to_dict(g, self.payload_codec) for g in self.genome_pool().values()]
        for key, (attribute, dump, _) in SAVED.items():
            data[key] = dump(getattr(self, attribute))
        return data

    def save(self, path: str | Path) -> None:
        """Write the whole state to a versioned JSON file (atomically)."""
        write_json(path, self.state_dict())

    @classmethod
    def from_state(
        cls,
        data: dict[str, Any],
        operators: Sequence[tuple[float, Operator]] | None = None,
        distance: Distance | None = None,
        payload_codec: PayloadCodec | None = None,
        config: NEATConfig | None = None,
    ) -> Population:
        """Rebuild from ``state_dict()``; operators, distance and codec are code, so pass the same ones.

        ``config`` is the NEAT config of a state saved without one; given with a state that has one, the
        two must agree.
        """
        if data.get("format") != POPULATION_FORMAT or data.get("version") != VERSION:
            raise PopulationFileError(f"not a {POPULATION_FORMAT} v{VERSION} state: {data.get('format')!r}")
        if "config" in data:
            try:
                saved = NEATConfig.from_dict(data["config"])
            except (TypeError, ValueError) as exc:
                raise PopulationFileError(f"population config is invalid: {exc}") from None
            if config is not None and config != saved:
                raise PopulationFileError(
                    "population state was saved with a different NEATConfig than the one given"
                )
            config = saved
        elif config is None:
            raise PopulationFileError("population state has no 'config' and none was given")
        try:
            # Built like a new population (so every attribute __init__ sets exists), then overwritten
            # with the saved state; the throwaway generator only draws the discarded initial genomes.
            population = cls(
                config,
                require(data, "n_inputs"),
                require(data, "n_outputs"),
                np.random.default_rng(0),
                operators,
                distance,
                payload_codec=payload_codec,
            )
            pool = {g.id: g for g in (genome_from_dict(d, payload_codec) for d in require(data, "genomes"))}
            for key, (attribute, _, load) in SAVED.items():
                setattr(population, attribute, load(require(data, key), pool, getattr(population, attribute)))
        except PopulationFileError:
            raise
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise PopulationFileError(f"malformed population state: {type(exc).__name__}: {exc}") from None
        if len(population.genomes) != config.population_size:
            raise PopulationFileError(
                f"population holds {len(population.genomes)} genomes, config says {config.population_size}"
            )
        return population

    @classmethod
    def load(
        cls,
        path: str | Path,
        operators: Sequence[tuple[float, Operator]] | None = None,
        distance: Distance | None = None,
        payload_codec: PayloadCodec | None = None,
    ) -> Population:
        data = read_versioned(path, POPULATION_FORMAT, VERSION, PopulationFileError)
        return cls.from_state(data, operators, distance, payload_codec)


def _generator(state: dict[str, Any]) -> np.random.Generator:
    if state.get("bit_generator") != "PCG64":
        raise PopulationFileError(f"rng state is {state.get('bit_generator')!r}, expected PCG64")
    rng = np.random.Generator(np.random.PCG64())
    rng.bit_generator.state = state
    return rng


def _genome_id(genome: Genome | None) -> int | None:
    return None if genome is None else genome.id


#: The state a Population saves, each entry once: JSON key -> (attribute, to JSON, from JSON). A loader
#: gets the saved value, the saved genomes by id and the attribute's value in a freshly built Population.
#: Every other attribute ``__init__`` sets is rebuilt from ``from_state``'s arguments (``REBUILT``); a test
#: checks that each attribute is in one of the two, so a new one cannot silently vanish after a load.
SAVED: dict[str, tuple[str, Callable[[Any], Any], Callable[[Any, dict[int, Genome], Any], Any]]] = {
    "generation": ("generation", int, lambda v, pool, _: int(v)),
    "evaluated": ("_evaluated", bool, lambda v, pool, _: bool(v)),
    "next_genome_id": ("_next_genome_id", int, lambda v, pool, _: int(v)),
    "rng": ("rng", lambda rng: rng.bit_generator.state, lambda v, pool, _: _generator(v)),
    "innovations": ("innovations", InnovationTable.to_dict, lambda v, pool, _: InnovationTable.from_dict(v)),
    "speciation": ("speciation", Speciation.to_dict, lambda v, pool, fresh: fresh.load_state(v, pool)),
    "population": ("genomes", lambda gs: [g.id for g in gs], lambda v, pool, _: [pool[int(i)] for i in v]),
    "best": ("best", _genome_id, lambda v, pool, _: None if v is None else pool[int(v)]),
}
#: Attributes made from the config and the code passed in (operators, distance, payload codec), and the
#: pending ``ask()`` (a saved population has none).
REBUILT = (
    "config",
    "n_inputs",
    "n_outputs",
    "operators",
    "reproduction",
    "distance",
    "payload_codec",
    "_asked",
)


def evolve(
    config: NEATConfig,
    evaluate: Callable[[list[Genome]], Sequence[float]],
    generations: int,
    n_inputs: int | None = None,
    n_outputs: int | None = None,
    seed: int | np.random.SeedSequence | None = None,
    population: Population | None = None,
    on_generation: Callable[[Population], bool | None] | None = None,
    **population_kwargs: Any,
) -> Population:
    """Run ``generations`` ask/evaluate/tell rounds; returns the population.

    Either pass ``population`` to go on with it, or ``n_inputs``, ``n_outputs`` and ``seed`` (and any
    other ``Population`` argument) to start one. ``on_generation(population)`` runs after each tell; a
    true return value stops early.
    """
    if generations < 0:
        raise ValueError(f"generations must be >= 0, got {generations}")
    if population is None:
        if n_inputs is None or n_outputs is None or seed is None:
            raise ValueError("evolve() needs either population= or n_inputs, n_outputs and seed")
        population = Population(config, n_inputs, n_outputs, seed, **population_kwargs)
    elif population.config != config:
        raise ValueError("config differs from the given population's config")
    elif population_kwargs:
        raise ValueError(
            f"Population arguments {sorted(population_kwargs)} given with an existing population"
        )
    for _ in range(generations):
        genomes = population.ask()
        population.tell(evaluate(genomes))
        if on_generation is not None and on_generation(population):
            break
    return population
