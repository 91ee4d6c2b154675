"""Genomes compiled into one batched sparse torch network, activated once per control step."""

from .batched import BatchedNetwork, compile_genomes

__all__ = ["BatchedNetwork", "compile_genomes"]
