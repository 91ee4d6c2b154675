"""Speciation: equation 3, threshold adjustment, first-fit assignment to leaders, species shares.

Encog's OriginalNEATSpeciation (docs/encog-semantics.md section 5) without three of its quirks:
the best species is the one that really holds the best genome, a species whose leader died is dropped
(or, with ``keep_leaderless_species``, kept with the dead leader as its representative, as Stanley's
species keep a member of the previous generation), and members are sorted in every branch.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from .allocation import allocate_offspring
from .config import DistanceN, NEATConfig
from .genome import Genome

Distance = Callable[[Genome, Genome], float]


def neat_distance(a: Genome, b: Genome, config: NEATConfig) -> float:
    """Equation 3: c1 E / N + c2 D / N + c3 W, over all link genes (disabled ones too).

    W is the mean absolute weight difference of matching genes. N (``distance_n``) is 1 (Encog, NEAT
    1.2's code), the larger genome's link count (the report's text), or that from 20 links on (Stanley's
    paper); at least 1.
    No matching gene: incompatible (``inf``) with ``no_match_incompatible`` (Encog), else W = 0.
    """
    la, lb = a.links, b.links
    i = j = matched = disjoint = 0
    w = 0.0
    while i < len(la) and j < len(lb):
        ia, ib = la[i].innovation, lb[j].innovation
        if ia == ib:
            w += abs(la[i].weight - lb[j].weight)
            matched += 1
            i, j = i + 1, j + 1
        elif ia < ib:
            disjoint, i = disjoint + 1, i + 1
        else:
            disjoint, j = disjoint + 1, j + 1
    excess = (len(la) - i) + (len(lb) - j)
    if matched == 0 and config.no_match_incompatible:
        return math.inf
    mode, larger = config.distance_n, max(len(la), len(lb), 1)
    normalise = mode == DistanceN.larger or (mode == DistanceN.larger_from_20 and larger >= 20)
    n = float(larger) if normalise else 1.0
    mean_w = w / matched if matched else 0.0
    return config.c1 * excess / n + config.c2 * disjoint / n + config.c3 * mean_w


@dataclass(eq=False)
class Species:
    """A species: its leader (representative and best member), members sorted best first."""

    id: int
    leader: Genome
    members: list[Genome] = field(default_factory=list)
    age: int = 0
    gens_no_improvement: int = 0
    offspring_count: int = 0
    share: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "leader": self.leader.id,
            "members": [g.id for g in self.members],
            "age": self.age,
            "gens_no_improvement": self.gens_no_improvement,
            "offspring_count": self.offspring_count,
            "share": self.share,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any], genomes: dict[int, Genome]) -> Species:
        return cls(
            id=int(data["id"]),
            leader=genomes[int(data["leader"])],
            members=[genomes[int(i)] for i in data["members"]],
            age=int(data["age"]),
            gens_no_improvement=int(data["gens_no_improvement"]),
            offspring_count=int(data["offspring_count"]),
            share=float(data["share"]),
        )


def _rank_key(g: Genome) -> tuple[float, int]:
    # best first; ties to the younger genome (Encog's SortGenomesForSpecies)
    return (-g.fitness, -g.birth_generation)


class Speciation:
    """The species list and the compatibility threshold, carried from generation to generation."""

    def __init__(self, config: NEATConfig, distance: Distance) -> None:
        self.config = config
        self.distance = distance
        self.species: list[Species] = []
        self.threshold = config.compat_threshold
        self.next_species_id = 0

    def speciate(self, genomes: Sequence[Genome], best: Genome) -> None:
        """Assign ``genomes`` (all evaluated) to species and give each species its offspring count.

        Afterwards the counts sum to ``config.population_size`` and every member's ``species_id`` is set.
        """
        cfg = self.config
        alive = {g.id for g in genomes}
        best_species = best.species_id
        # A. reset: each species keeps only its leader; dead-leader and stagnant species go
        kept = []
        # every old leader is settled here: a kept species keeps it, a dropped one takes it along
        leaders = {s.leader.id for s in self.species}
        for s in self.species:
            leader_alive = s.leader.id in alive
            s.members = [s.leader] if leader_alive else []
            s.age += 1
            s.gens_no_improvement += 1
            s.offspring_count, s.share = 0, 0.0
            if not leader_alive and not cfg.keep_leaderless_species:
                continue
            if self._drops(s, best_species):
                continue
            kept.append(s)
        if not kept:
            # Encog refuses to drop the last species; keep the freshest survivor's line if any
            kept = [s for s in self.species if s.leader.id in alive][-1:]
        self.species = kept
        # B. threshold toward [min_species, max_species]
        if cfg.adjust_threshold:
            if len(self.species) > cfg.max_species:
                self.threshold += cfg.threshold_step
            elif len(self.species) < cfg.min_species:
                self.threshold -= cfg.threshold_step
        # C. first fit against the leaders; a better newcomer becomes the leader
        for g in genomes:
            if g.id in leaders:
                g.species_id = None  # set again below if its species was kept
                continue
            for s in self.species:
                if self.distance(g, s.leader) <= self.threshold:
                    s.members.append(g)
                    if g.fitness > s.leader.fitness:
                        s.leader, s.gens_no_improvement = g, 0
                    break
            else:
                self.species.append(Species(self.next_species_id, g, [g]))
                self.next_species_id += 1
        # a species whose leader died (kept only with keep_leaderless_species) lives on in its best newcomer
        self.species = [s for s in self.species if s.members]
        for s in self.species:
            if s.leader.id not in alive:
                s.leader = min(s.members, key=_rank_key)
            for g in s.members:
                g.species_id = s.id
        best_species = best.species_id
        self._divide(best_species)

    def _divide(self, best_species: int | None) -> None:
        """D-F: shares (mean fitness, stagnation penalty), then the offspring counts (``allocation.py``)."""
        cfg = self.config
        for s in self.species:
            s.share = sum(g.fitness for g in s.members) / len(s.members)
            if cfg.stagnation_penalty > 0 and self._stagnant(s, best_species):
                s.share *= cfg.stagnation_penalty  # Encog leaves the share whole and drops the species
            s.members.sort(key=_rank_key)
        counts = allocate_offspring(
            [s.share for s in self.species],
            [s.leader.fitness for s in self.species],
            next((i for i, s in enumerate(self.species) if s.id == best_species), None),
            [self._drops(s, best_species) for s in self.species],
            cfg.population_size,
        )
        for s, count in zip(self.species, counts, strict=True):
            s.offspring_count = count
        living = [s for s in self.species if s.offspring_count > 0]
        self.species = sorted(living, key=lambda s: -s.leader.fitness)

    def _stagnant(self, s: Species, best_species: int | None) -> bool:
        return s.gens_no_improvement > self.config.stagnation_generations and s.id != best_species

    def _drops(self, s: Species, best_species: int | None) -> bool:
        """Encog drops a stagnant species; with ``stagnation_penalty`` it lives on with a cut share."""
        return self.config.stagnation_penalty == 0 and self._stagnant(s, best_species)

    def to_dict(self) -> dict[str, Any]:
        return {
            "threshold": self.threshold,
            "next_species_id": self.next_species_id,
            "species": [s.to_dict() for s in self.species],
        }

    def load_state(self, data: dict[str, Any], genomes: dict[int, Genome]) -> Speciation:
        self.threshold = float(data["threshold"])
        self.next_species_id = int(data["next_species_id"])
        self.species = [Species.from_dict(s, genomes) for s in data["species"]]
        return self
