"""Genomes to and from JSON, and the versioned, atomically written population file.

Node payloads go through a payload codec (``encode(payload) -> dict``, ``decode(dict) -> payload``) that
the caller provides; the core never looks inside them. NaN scores are written as null.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Protocol

from neatm.jsonio import read_versioned, write_json

from .genome import Genome, LinkGene, NodeGene, NodeType

GENOME_FORMAT = "neatm.genome"
POPULATION_FORMAT = "neatm.population"
VERSION = 1


class PopulationFileError(ValueError):
    """A genome or population file (or dict) is truncated, foreign or malformed."""


class PayloadCodec(Protocol):
    def encode(self, payload: Any) -> dict[str, Any]: ...

    def decode(self, data: dict[str, Any]) -> Any: ...


def _score(x: float) -> float | None:
    return None if math.isnan(x) else x


def genome_to_dict(genome: Genome, payload_codec: PayloadCodec | None = None) -> dict[str, Any]:
    def payload(nd: NodeGene) -> Any:
        if nd.payload is None:
            return None
        if payload_codec is None:
            raise ValueError(
                f"genome {genome.id} node {nd.id} has a payload: saving it needs a payload_codec"
            )
        return payload_codec.encode(nd.payload)

    return {
        "id": genome.id,
        "nodes": [[nd.id, int(nd.type), nd.innovation, payload(nd)] for nd in genome.nodes],
        "links": [[lk.innovation, lk.source, lk.target, lk.weight, lk.enabled] for lk in genome.links],
        "fitness": _score(genome.fitness),
        "adjusted_fitness": _score(genome.adjusted_fitness),
        "birth_generation": genome.birth_generation,
        "species_id": genome.species_id,
        "extra": genome.extra,
    }


def genome_from_dict(data: dict[str, Any], payload_codec: PayloadCodec | None = None) -> Genome:
    try:
        nodes = []
        for nid, ntype, innovation, payload in data["nodes"]:
            if payload is not None:
                if payload_codec is None:
                    raise PopulationFileError(f"node {nid} has a payload: loading it needs a payload_codec")
                payload = payload_codec.decode(payload)
            nodes.append(NodeGene(int(nid), NodeType(ntype), int(innovation), payload))
        links = [LinkGene(int(i), int(s), int(t), float(w), bool(e)) for i, s, t, w, e in data["links"]]
        fitness, adjusted = data["fitness"], data["adjusted_fitness"]
        species_id = data["species_id"]
        genome = Genome(
            id=int(data["id"]),
            nodes=nodes,
            links=links,
            fitness=math.nan if fitness is None else float(fitness),
            adjusted_fitness=math.nan if adjusted is None else float(adjusted),
            birth_generation=int(data["birth_generation"]),
            species_id=None if species_id is None else int(species_id),
            extra=dict(data["extra"]),
        )
    except PopulationFileError:
        raise
    except (KeyError, TypeError, ValueError) as exc:
        raise PopulationFileError(f"malformed genome: {type(exc).__name__}: {exc}") from None
    check_genome(genome)
    return genome


def check_genome(genome: Genome) -> None:
    """The invariants every genome keeps: one bias first, known link ends, sorted unique innovations."""
    ids = [nd.id for nd in genome.nodes]
    if len(set(ids)) != len(ids):
        raise PopulationFileError(f"genome {genome.id} has duplicate node ids")
    if not genome.nodes or genome.nodes[0].type != NodeType.BIAS or ids.count(genome.bias_node.id) != 1:
        raise PopulationFileError(f"genome {genome.id} must start with its single bias node")
    known = set(ids)
    innovations = [lk.innovation for lk in genome.links]
    if innovations != sorted(set(innovations)):
        raise PopulationFileError(f"genome {genome.id} links must have sorted, distinct innovations")
    for lk in genome.links:
        if lk.source not in known or lk.target not in known:
            raise PopulationFileError(f"genome {genome.id} link {lk.innovation} joins unknown nodes")


def save_genome(genome: Genome, path: str | Path, payload_codec: PayloadCodec | None = None) -> None:
    write_json(
        path, {"format": GENOME_FORMAT, "version": VERSION, "genome": genome_to_dict(genome, payload_codec)}
    )


def load_genome(path: str | Path, payload_codec: PayloadCodec | None = None) -> Genome:
    data = read_versioned(path, GENOME_FORMAT, VERSION, PopulationFileError)
    return genome_from_dict(require(data, "genome"), payload_codec)


def require(data: dict[str, Any], key: str) -> Any:
    if key not in data:
        raise PopulationFileError(f"population state lacks {key!r}")
    return data[key]
