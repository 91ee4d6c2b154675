"""One generation from the last: the best genome, per-species elites, then one operator per child.

Encog's iteration (docs/encog-semantics.md section 6). The global best is always carried; elites come
from species with at least ``elite_min_species_size`` members; parents are drawn uniformly from the top
``survival_rate`` of their species (at least one); an operator needing more parents than the species has
is not drawn. Encog attempts one child more than fits and drops the last; we simply stop at the size.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from .context import Operator, ReproductionContext, weighted_choice
from .genome import Genome
from .speciation import Species

#: Draws of an operator and parents before giving up on a species (only reachable with odd operator sets).
MAX_CHILD_ATTEMPTS = 1000


def truncation_select(species: Species, survival_rate: float, rng) -> Genome:
    top = max(1, int(len(species.members) * survival_rate))
    return species.members[int(rng.integers(top))]


class Reproduction:
    def __init__(self, operators: Sequence[tuple[float, Operator]]) -> None:
        ops = [(float(p), op) for p, op in operators]
        if not ops:
            raise ValueError("operators must not be empty")
        for p, op in ops:
            if not (p >= 0 and math.isfinite(p)):
                raise ValueError(f"operator probability must be finite and >= 0, got {p} for {op!r}")
            if not isinstance(getattr(op, "n_parents", None), int) or op.n_parents < 1 or not callable(op):
                raise ValueError(f"{op!r} is not an operator: it needs an int n_parents >= 1 and __call__")
        if sum(p for p, _ in ops) <= 0:
            raise ValueError("operator probabilities must not all be 0")
        self.operators = ops
        self.mutations = [(p, op) for p, op in ops if op.n_parents == 1 and p > 0]

    def next_generation(
        self, species: Sequence[Species], best: Genome, ctx: ReproductionContext
    ) -> list[Genome]:
        cfg = ctx.config
        size = cfg.population_size
        new = [best]
        tasks: list[Species] = []
        for s in species:
            n = s.offspring_count
            if len(s.members) >= cfg.elite_min_species_size:
                k = min(n, int(len(s.members) * cfg.elite_rate))
                if cfg.elite_max:
                    k = min(k, cfg.elite_max)
                for g in s.members[:k]:
                    if g is not best:  # the carried best does not use up its species' quota
                        n -= 1
                        if len(new) < size:
                            new.append(g)
            tasks += [s] * n
        for s in tasks:
            if len(new) >= size:
                break
            new.append(self.child(s, species, ctx))
        return new

    def child(self, s: Species, species: Sequence[Species], ctx: ReproductionContext) -> Genome:
        rng, cfg = ctx.rng, ctx.config
        allowed = [(p, op) for p, op in self.operators if op.n_parents <= len(s.members) and p > 0]
        for _ in range(MAX_CHILD_ATTEMPTS if allowed else 0):
            op = _draw(allowed, rng)
            parents = [truncation_select(s, cfg.survival_rate, rng)]
            while len(parents) < op.n_parents:
                mate = self._mate(s, species, parents, ctx)
                if mate is None:
                    break
                parents.append(mate)
            if len(parents) < op.n_parents:
                continue  # Encog draws a new operator when no distinct mate was found
            child = op(parents, ctx)
            if (
                op.n_parents > 1
                and cfg.crossover_mutation_prob > 0
                and rng.random() < cfg.crossover_mutation_prob
                and self.mutations
            ):
                child = _draw(self.mutations, rng)([child], ctx)
            # What makes any operator's output a newborn, set here only: its generation, no score yet.
            child.birth_generation = ctx.generation
            child.fitness = child.adjusted_fitness = math.nan
            child.species_id = None
            return child
        raise RuntimeError(
            f"species {s.id} ({len(s.members)} members) could not produce a child: no operator with "
            "probability > 0 fits it"
        )

    def _mate(self, s: Species, species: Sequence[Species], parents: list[Genome], ctx: ReproductionContext):
        rng, cfg = ctx.rng, ctx.config
        if cfg.interspecies_mate_rate > 0 and len(species) > 1 and rng.random() < cfg.interspecies_mate_rate:
            others = [o for o in species if o is not s]
            return truncation_select(others[int(rng.integers(len(others)))], cfg.survival_rate, rng)
        for _ in range(1 + cfg.crossover_redraws):
            mate = truncation_select(s, cfg.survival_rate, rng)
            if all(mate is not p for p in parents):
                return mate
        return None


def _draw(choices: Sequence[tuple[float, Operator]], rng) -> Operator:
    return weighted_choice([op for _, op in choices], [p for p, _ in choices], rng)
