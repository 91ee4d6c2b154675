"""Crossover aligned by innovation numbers, structure from the fitter parent (Encog, section 4).

Matching genes come from either parent 50/50 (weight and enabled flag together); unmatched genes only from
the favoured parent, so the child has the favoured parent's innovation numbers. On equal fitness the
favoured parent is the one with fewer links (a coin flip when they have as many). Stanley's variants are
options: ``crossover_tie_both`` (equal fitness takes unmatched genes of both parents, 50/50 each) and
``crossover_disable_prob`` (a gene disabled in either parent is disabled with that probability).
"""

from __future__ import annotations

from collections.abc import Sequence

from .context import ReproductionContext
from .genome import Genome, LinkGene, NodeGene, NodeType


def favoured_parent(a: Genome, b: Genome, rng) -> tuple[Genome, Genome]:
    """(favoured, other): the fitter; on a tie the one with fewer links, else a coin flip."""
    if a.fitness == b.fitness:
        if len(a.links) == len(b.links):
            return (a, b) if rng.random() < 0.5 else (b, a)
        return (a, b) if len(a.links) < len(b.links) else (b, a)
    return (a, b) if a.fitness > b.fitness else (b, a)


class Crossover:
    n_parents = 2

    def __call__(self, parents: Sequence[Genome], ctx: ReproductionContext) -> Genome:
        mom, dad = parents[0], parents[1]
        rng, cfg = ctx.rng, ctx.config
        best, other = favoured_parent(mom, dad, rng)
        both = cfg.crossover_tie_both and mom.fitness == dad.fitness
        owner = {id(lk): g for g in (mom, dad) for lk in g.links}
        links: list[LinkGene] = []
        pairs: set[tuple[int, int]] = set()

        def take(gene: LinkGene, enabled: bool) -> None:
            # Different innovations for one (source, target) are possible when innovations are per
            # generation; the child keeps the first, so it never holds a duplicate link.
            if (gene.source, gene.target) not in pairs:
                pairs.add((gene.source, gene.target))
                links.append(LinkGene(gene.innovation, gene.source, gene.target, gene.weight, enabled))

        i = j = 0
        a, b = mom.links, dad.links
        while i < len(a) or j < len(b):
            if i < len(a) and j < len(b) and a[i].innovation == b[j].innovation:
                gene = a[i] if rng.random() < 0.5 else b[j]
                enabled = gene.enabled
                if cfg.crossover_disable_prob > 0 and not (a[i].enabled and b[j].enabled):
                    enabled = not rng.random() < cfg.crossover_disable_prob
                take(gene, enabled)
                i, j = i + 1, j + 1
                continue
            if j >= len(b) or (i < len(a) and a[i].innovation < b[j].innovation):
                gene, i = a[i], i + 1
            else:
                gene, j = b[j], j + 1
            if owner[id(gene)] is best or (both and rng.random() < 0.5):
                take(gene, gene.enabled)
        return Genome(
            id=ctx.new_genome_id(),
            nodes=child_nodes(best, other, links),
            links=links,
        )


_RANK = {NodeType.BIAS: 0, NodeType.INPUT: 1, NodeType.OUTPUT: 2, NodeType.HIDDEN: 3}


def child_nodes(best: Genome, other: Genome, links: Sequence[LinkGene]) -> list[NodeGene]:
    """The favoured parent's bias, inputs and outputs, plus every node the links use.

    A node both parents have comes from the favoured one (payload included). Order: the favoured
    parent's, then the other's extra nodes, grouped bias, inputs, outputs, hidden (stable).
    """
    used = {lk.source for lk in links} | {lk.target for lk in links}
    chosen: dict[int, NodeGene] = {}
    for nd in best.nodes:
        if nd.type != NodeType.HIDDEN or nd.id in used:
            chosen[nd.id] = nd
    for nd in other.nodes:
        if nd.id in used and nd.id not in chosen:
            chosen[nd.id] = nd
    nodes = [NodeGene(nd.id, nd.type, nd.innovation, nd.payload) for nd in chosen.values()]
    nodes.sort(key=lambda nd: _RANK[nd.type])
    return nodes
