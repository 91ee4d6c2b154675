"""Variation operators: the reproduction context, weight mutation (table 8), add node, add link, remove link.

An operator has ``n_parents`` and is called ``op(parents, ctx) -> child``; it never changes a parent.
Exactly one operator makes each offspring (Encog, docs/encog-semantics.md section 3). A structural
mutation that finds nothing to do returns the unchanged clone, as Encog does.

The link selectors and weight mutators are public so that other operators (NEAT-M's add-sensor) can
apply table 8's weight mutation to any list of links.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .config import AddNodeWeights, NEATConfig, WeightMutationSpec, WeightMutator
from .context import Operator, ReproductionContext, weighted_choice
from .crossover import Crossover
from .genome import Genome, LinkGene, NodeGene, NodeType

# --- link selectors (Encog's SelectFixed / SelectProportion); they choose among all links ---


@dataclass(frozen=True)
class SelectFixed:
    """``min(n, len(links))`` distinct links, uniformly."""

    n: int

    def __call__(self, links: Sequence[LinkGene], rng: np.random.Generator) -> list[LinkGene]:
        k = min(self.n, len(links))
        return [links[i] for i in rng.choice(len(links), size=k, replace=False)] if k else []


@dataclass(frozen=True)
class SelectProportion:
    """Each link independently with probability ``p``; one uniform link if none was chosen."""

    p: float

    def __call__(self, links: Sequence[LinkGene], rng: np.random.Generator) -> list[LinkGene]:
        if not links:
            return []
        chosen = [lk for lk, u in zip(links, rng.random(len(links)), strict=True) if u < self.p]
        return chosen or [links[int(rng.integers(len(links)))]]


# --- weight mutators: change the chosen links in place, never their enabled flag ---


@dataclass(frozen=True)
class PerturbWeight:
    """w <- clamp(w + sigma * N(0, 1), -range, range); sigma is absolute, not scaled by the range."""

    sigma: float

    def __call__(self, links: Sequence[LinkGene], rng: np.random.Generator, weight_range: float) -> None:
        for lk, z in zip(links, rng.standard_normal(len(links)), strict=True):
            lk.weight = clamp_weight(lk.weight + self.sigma * float(z), weight_range)


@dataclass(frozen=True)
class ResetWeight:
    """w <- Uniform[-range, range)."""

    def __call__(self, links: Sequence[LinkGene], rng: np.random.Generator, weight_range: float) -> None:
        for lk in links:
            lk.weight = random_weight(rng, weight_range)


def clamp_weight(w: float, weight_range: float) -> float:
    return min(weight_range, max(-weight_range, w))


def random_weight(rng: np.random.Generator, weight_range: float) -> float:
    return float(rng.uniform(-weight_range, weight_range))


def selector_for(spec: WeightMutationSpec) -> SelectFixed | SelectProportion:
    return SelectFixed(spec.links) if spec.links > 0 else SelectProportion(spec.proportion)


def mutator_for(spec: WeightMutationSpec) -> PerturbWeight | ResetWeight:
    return PerturbWeight(spec.sigma) if spec.mutator == WeightMutator.perturb else ResetWeight()


class WeightMutation:
    """Table 8: one (selector, mutator) pair drawn by probability per application (Encog's compound)."""

    n_parents = 1

    def __init__(self, specs: Sequence[WeightMutationSpec]) -> None:
        specs = [s for s in specs if s.probability > 0]
        if not specs:
            raise ValueError("WeightMutation needs at least one sub-operator with probability > 0")
        self.choices = [(selector_for(s), mutator_for(s)) for s in specs]
        self.probabilities = [s.probability for s in specs]

    @classmethod
    def from_config(cls, config: NEATConfig) -> WeightMutation:
        return cls(config.weight_mutations)

    def mutate(self, links: Sequence[LinkGene], rng: np.random.Generator, weight_range: float) -> None:
        """Apply one drawn sub-operator to (a selection of) ``links`` in place."""
        selector, mutator = weighted_choice(self.choices, self.probabilities, rng)
        mutator(selector(links, rng), rng, weight_range)

    def __call__(self, parents: Sequence[Genome], ctx: ReproductionContext) -> Genome:
        child = parents[0].copy(ctx.new_genome_id())
        self.mutate(child.links, ctx.rng, ctx.config.weight_range)
        return child


# --- structural mutations ---


def add_link_gene(genome: Genome, source: int, target: int, weight: float, innovation: int) -> None:
    """Encog's "create link": re-enable an existing source -> target gene, else insert a new one."""
    for lk in genome.links:
        if lk.source == source and lk.target == target:
            lk.enabled, lk.weight = True, weight
            return
    genome.links.append(LinkGene(innovation, source, target, weight, True))


def sort_links(genome: Genome) -> None:
    genome.links.sort(key=lambda lk: lk.innovation)


class AddNode:
    """Split an enabled link not from the bias; older links first in small genomes (Encog, section 3.3)."""

    n_parents = 1

    def __call__(self, parents: Sequence[Genome], ctx: ReproductionContext) -> Genome:
        child = parents[0].copy(ctx.new_genome_id())
        n = len(child.links)
        if n == 0:
            return child
        upper = n - 1
        if n < child.n_inputs + child.n_outputs + 10:
            upper = max(0, n - 1 - math.isqrt(n))
        bias = child.bias_node.id
        node_ids = {nd.id for nd in child.nodes}
        for _ in range(ctx.config.max_tries):
            old = child.links[int(ctx.rng.integers(upper + 1))]
            if not old.enabled or old.source == bias:
                continue
            node_id, node_innovation, in_innovation, out_innovation = ctx.innovations.split(
                old.source, old.target
            )
            if node_id in node_ids:  # this lineage split the same link before; a second copy would dangle
                continue
            old.enabled = False
            child.nodes.append(NodeGene(node_id, NodeType.HIDDEN, node_innovation))
            if ctx.config.add_node_weights == AddNodeWeights.encog:
                w_in, w_out = old.weight, ctx.config.weight_range
            else:
                w_in, w_out = 1.0, old.weight
            add_link_gene(child, old.source, node_id, w_in, in_innovation)
            add_link_gene(child, node_id, old.target, w_out, out_innovation)
            sort_links(child)
            break
        return child


def creates_cycle(genome: Genome, source: int, target: int) -> bool:
    """Whether source -> target closes a cycle over the enabled links (self-loops included)."""
    if source == target:
        return True
    succ: dict[int, list[int]] = {}
    for lk in genome.links:
        if lk.enabled:
            succ.setdefault(lk.source, []).append(lk.target)
    stack, seen = [target], {target}
    while stack:
        node = stack.pop()
        for nxt in succ.get(node, ()):
            if nxt == source:
                return True
            if nxt not in seen:
                seen.add(nxt)
                stack.append(nxt)
    return False


class AddLink:
    """A new link from any node into an output or hidden node, never a duplicate (Encog, section 3.4)."""

    n_parents = 1

    def __call__(self, parents: Sequence[Genome], ctx: ReproductionContext) -> Genome:
        child = parents[0].copy(ctx.new_genome_id())
        cfg = ctx.config
        one_cycle = cfg.activation_cycles == 1
        allowed = (NodeType.HIDDEN,) if one_cycle else (NodeType.OUTPUT, NodeType.HIDDEN)
        targets = [nd for nd in child.nodes if nd.type in allowed]
        if not targets:
            return child
        enabled = {(lk.source, lk.target) for lk in child.links if lk.enabled}
        for _ in range(cfg.max_tries):
            source = child.nodes[int(ctx.rng.integers(len(child.nodes)))]
            target = targets[int(ctx.rng.integers(len(targets)))]
            if (source.id, target.id) in enabled or (one_cycle and source.type == NodeType.OUTPUT):
                continue
            if not cfg.allow_recurrent and creates_cycle(child, source.id, target.id):
                continue
            weight = random_weight(ctx.rng, cfg.weight_range)
            add_link_gene(child, source.id, target.id, weight, ctx.innovations.link(source.id, target.id))
            sort_links(child)
            break
        return child


class RemoveLink:
    """Delete one link (not below ``min_links_remove``), then hidden endpoints left without links.

    ``prunable`` says which orphaned endpoints go; NEAT-M's original also drops sensors (a subclass).
    """

    n_parents = 1

    def prunable(self, node: NodeGene) -> bool:
        return node.type == NodeType.HIDDEN

    def __call__(self, parents: Sequence[Genome], ctx: ReproductionContext) -> Genome:
        child = parents[0].copy(ctx.new_genome_id())
        if len(child.links) < ctx.config.min_links_remove or not child.links:
            return child
        gone = child.links.pop(int(ctx.rng.integers(len(child.links))))
        used = {lk.source for lk in child.links} | {lk.target for lk in child.links}
        orphans = {gone.source, gone.target} - used
        child.nodes = [nd for nd in child.nodes if not (nd.id in orphans and self.prunable(nd))]
        return child


def neat_operators(
    config: NEATConfig,
    crossover: float,
    weights: float,
    add_node: float,
    add_link: float,
    remove_link: float,
    *more: tuple[float, Callable[[], Operator]],
    weight_mutation: Callable[[], Operator] | None = None,
    remove_link_operator: Callable[[], Operator] = RemoveLink,
) -> list[tuple[float, Operator]]:
    """Table 7's operators with these probabilities, then ``more`` as (probability, factory); operators at
    probability 0 are left out (and never built: a weight mutation needs a sub-operator above 0).
    ``weight_mutation`` and ``remove_link_operator`` build those two instead of table 8's and Encog's
    (NEAT-M's original variants)."""
    makers: list[tuple[float, Callable[[], Operator]]] = [
        (crossover, Crossover),
        (weights, weight_mutation or functools.partial(WeightMutation.from_config, config)),
        (add_node, AddNode),
        (add_link, AddLink),
        (remove_link, remove_link_operator),
        *more,
    ]
    return [(p, make()) for p, make in makers if p > 0]


def default_operators(config: NEATConfig) -> list[tuple[float, Operator]]:
    """Table 7's operators with the config's probabilities (those at 0 are left out)."""
    return neat_operators(
        config,
        config.p_crossover,
        config.p_weights,
        config.p_add_node,
        config.p_add_link,
        config.p_remove_link,
    )
