"""A population of genomes compiled into one batched sparse network, activated with a few torch calls
(or, in the control loop on the CPU, one compiled kernel doing the same arithmetic: ``neatm.nn.compiled``).

Semantics are those of the reference ``neatm.neat.activation.activate`` (Encog: ``cycles`` synchronous
updates of every output and hidden node, steepened sigmoid, state reset per call unless stateful).

Layout: the output and hidden ("active") nodes of all genomes form one flat node axis (the outputs of
all genomes first, so that the result is one slice), and the state is (active nodes, agents). Links
become two sparse CSR matrices over that axis, so memory grows with the number of links:

- ``input_weights`` (active nodes x genomes * max_inputs): links from input nodes, column
  ``g * max_inputs + k`` being input column k of genome g. Inputs and the bias do not change during a
  call, so their contribution ``c`` is computed once per call instead of once per cycle.
- ``recurrent_weights`` (active nodes x active nodes): links between output and hidden nodes.

A cycle is then ``post = sigmoid(c + recurrent_weights @ post)``, one ``addmm`` and one in-place sigmoid;
the slope is folded into the weights. The first cycle of a stateless call starts from post = 0 and is
just ``sigmoid(c)``; its last cycle updates only the output rows, since nothing reads the hidden
nodes afterwards (a stateful call keeps them all).

Agent padding: every buffer's agent axis is the agent count rounded up to a multiple of
``AGENT_BLOCK`` (32), the columns past the count zero. Torch's sigmoid takes its scalar loop (the C
library's expf, up to 2 ulps from the vector loop's) for the last n % 32 elements of a tensor, and MKL's
sparse product another kernel (no FMA) for 4, 8, ..., 24 columns (neatm.nn.compiled); unpadded, an
agent's outputs would depend on its place in the batch and on the batch's width, and a replay of one
world, or a genome scored in another unit, would drift from the episode it was scored on. Padded, an
agent's outputs are a function of its own inputs and state alone, on the compiled path and on torch's.

Feed-forward fast path: a node whose sources all stopped changing stops changing one cycle later, so a
batch whose active-node links form no cycle reaches its final values after as many passes as its
longest chain of active nodes. When that is fewer than ``cycles``, only that many passes are run; the
skipped cycles would recompute the same numbers, so the result is identical to running them all.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
import torch

from neatm.neat.activation import STEEPENED_SLOPE
from neatm.neat.genome import Genome, NodeType

from . import compiled

#: Agent columns per block of every buffer (see the module docstring): torch's vector loop covers two
#: vectors (2 x 16 float32 lanes with AVX-512, 2 x 8 with AVX2), and 32 is a multiple of both.
AGENT_BLOCK = 32


class BatchedNetwork:
    """The compiled networks of a list of genomes; build it with :func:`compile_genomes`.

    ``activate(inputs)`` takes (genomes, agents, >= max_inputs) and returns (genomes, agents,
    n_outputs) in (0, 1). With ``stateful=True`` the output and hidden nodes keep their values from one
    call to the next (recurrent memory across control steps) until :meth:`reset`. ``activate_into`` is
    the control loop's form of the same call (numpy in, numpy out, nothing allocated).
    """

    def __init__(
        self,
        *,
        n_genomes: int,
        max_inputs: int,
        n_outputs: int,
        bias: torch.Tensor,
        input_weights: torch.Tensor,
        recurrent_weights: torch.Tensor,
        output_weights: torch.Tensor,
        n_links: int,
        cycles: int,
        passes: int,
        stateful: bool,
    ) -> None:
        self.n_genomes = n_genomes
        self.max_inputs = max_inputs
        self.n_outputs = n_outputs
        self.n_links = n_links
        self.cycles = cycles
        self.passes = passes
        self.stateful = stateful
        self._bias = bias  # (active nodes, 1): slope * sum of bias-link weights
        self._input_weights = input_weights
        self._recurrent_weights = recurrent_weights
        self._output_weights = output_weights  # the output rows of recurrent_weights
        self._state: torch.Tensor | None = None  # (active nodes, buffer width), stateful mode only
        self._buffers: _Buffers | None = None  # for the last agent count seen
        # The two CSR matrices as numpy arrays (views) for the compiled CPU path: (indptr, indices,
        # values) each; the output rows are the first rows of recurrent_weights.
        self._csr_arrays = (
            tuple(
                t.numpy()
                for m in (input_weights, recurrent_weights)
                for t in (m.crow_indices(), m.col_indices(), m.values())
            )
            if self.device.type == "cpu"
            else None
        )

    @property
    def device(self) -> torch.device:
        return self._bias.device

    @property
    def dtype(self) -> torch.dtype:
        return self._bias.dtype

    @property
    def n_nodes(self) -> int:
        """Output and hidden nodes over all genomes (the length of the state axis)."""
        return self._bias.shape[0]

    def reset(self) -> None:
        """Forget the carried state: the next call starts from zero, as a stateless call does."""
        self._state = None

    def activate(self, inputs: np.ndarray | torch.Tensor) -> torch.Tensor:
        """Outputs (genomes, agents, n_outputs) for inputs (genomes, agents, columns >= max_inputs).

        Column k of genome g's inputs feeds its k-th input node; columns past a genome's input count
        are never read (they may hold anything, NaN included). Returns a new tensor.
        """
        x = torch.as_tensor(inputs, dtype=self.dtype, device=self.device)
        buffers = self._prepare(tuple(x.shape))
        # (G, A, M) -> (G * M, A): one row per (genome, input column), matching input_weights' columns.
        agents = buffers.agents
        buffers.columns[:, :agents].copy_(x[:, :, : self.max_inputs].transpose(1, 2).reshape(-1, agents))
        out = self._forward(buffers)[:, :agents]
        return out.reshape(self.n_genomes, self.n_outputs, agents).transpose(1, 2).contiguous()

    def activate_into(self, inputs: np.ndarray, out: np.ndarray) -> None:
        """``activate`` for the control loop: inputs a numpy array (genomes, agents, >= max_inputs), the
        outputs written into ``out`` (genomes, agents, n_outputs), any float dtype.

        The same arithmetic as ``activate`` (bit for bit), with nothing allocated per call: between two
        control steps the physics evicts torch's code and data from the core's caches, so every torch
        call made in the loop costs several times what it costs in a tight loop. On the CPU in float32
        with torch on one thread (as in an evaluation unit) the whole call is one compiled kernel that
        reproduces torch's operations exactly (``neatm.nn.compiled``; checked on this machine for the
        buffers' width before it is used); otherwise two compiled copies around the torch calls, into
        buffers kept from call to call.
        """
        buffers = self._buffers
        if buffers is not None and buffers.unchecked and inputs.ndim == 3 and out.ndim == 3:
            # The kernel checks the shapes itself; one it refuses (another agent count, a bad call)
            # takes the long way below.
            new_state = compiled.forward(inputs, out, buffers.floats, buffers.ints, self._state_index())
            if new_state != compiled.REFUSED:
                self._keep_state(new_state)
                return
        buffers = self._prepare(inputs.shape)
        if out.shape != buffers.out_shape:
            raise ValueError(f"out must be shaped {buffers.out_shape}, got {out.shape}")
        if buffers.compiled and (buffers.unchecked or torch.get_num_threads() == 1):
            self._keep_state(compiled.forward(inputs, out, buffers.floats, buffers.ints, self._state_index()))
            return
        compiled.gather_columns(inputs, buffers.columns_host)
        if buffers.columns_host is not buffers.columns_numpy:
            buffers.columns.copy_(torch.from_numpy(buffers.columns_host))
        result = self._forward(buffers)
        if result.device.type != "cpu":
            result = result.cpu()
        compiled.scatter_outputs(result.numpy(), out)

    def _prepare(self, shape: tuple[int, ...]) -> _Buffers:
        """Check an input shape and return the buffers for its agent count (made on first use)."""
        if len(shape) != 3 or shape[0] != self.n_genomes or shape[2] < self.max_inputs:
            raise ValueError(
                f"inputs must be shaped (genomes={self.n_genomes}, agents, columns>={self.max_inputs}), "
                f"got {tuple(shape)}"
            )
        agents = shape[1]
        state = self._state
        if state is not None and self._buffers.agents != agents:
            raise ValueError(
                f"stateful network holds state for {self._buffers.agents} agents, got {agents}; "
                "call reset() first"
            )
        if self._buffers is None or self._buffers.agents != agents:
            self._buffers = _Buffers(self, agents)
        return self._buffers

    def _state_index(self) -> int:
        """Which of the two state buffers holds the carried state, -1 for none (the kernel's form)."""
        return -1 if self._state is None else int(self._state is self._buffers.post[1])

    def _keep_state(self, index: int) -> None:
        if self.stateful:
            self._state = self._buffers.post[index]

    def _forward(self, b: _Buffers) -> torch.Tensor:
        """The outputs (genomes * n_outputs, buffer width) for ``b.columns``: a view of a buffer, valid until
        the next call."""
        c = torch.addmm(b.bias, self._input_weights, b.columns, out=b.c)
        if self.stateful:
            # Ping-pong between the two state buffers; the carried state is one of them.
            post = self._state
            if post is None:
                post = torch.sigmoid(c, out=b.post[0])
            else:
                post = self._cycle(c, self._recurrent_weights, post, b.other(post))
            for _ in range(self.passes - 1):
                post = self._cycle(c, self._recurrent_weights, post, b.other(post))
            self._state = post
            return b.head(post)
        if self.passes == 1:
            return torch.sigmoid(b.c_head, out=b.out)
        post = torch.sigmoid(c, out=b.post[0])
        for _ in range(self.passes - 2):
            post = self._cycle(c, self._recurrent_weights, post, b.other(post))
        # Nothing reads the hidden nodes after the last pass: compute the outputs only.
        return self._cycle(b.c_head, self._output_weights, post, b.out)

    @staticmethod
    def _cycle(c: torch.Tensor, weights: torch.Tensor, post: torch.Tensor, out: torch.Tensor) -> torch.Tensor:
        """One synchronous update of the rows of ``weights``: sigmoid(c + weights @ post), into ``out``."""
        return torch.addmm(c, weights, post, out=out).sigmoid_()


class _Buffers:
    """A network's working tensors for one agent count, reused by every call with that count."""

    def __init__(self, net: BatchedNetwork, agents: int) -> None:
        n_nodes, n_out, n_columns = net.n_nodes, net.n_genomes * net.n_outputs, net.n_genomes * net.max_inputs
        like = {"dtype": net.dtype, "device": net.device}
        on_cpu = net.device.type == "cpu"
        self.agents = agents
        self.width = width = -(-agents // AGENT_BLOCK) * AGENT_BLOCK  # agents, then zero columns
        self.out_shape = (net.n_genomes, agents, net.n_outputs)
        # The compiled CPU path (see BatchedNetwork.activate_into) works in two arrays that hold these
        # buffers too, so that both paths share them (and the carried state).
        summation = compiled.summation(width) if on_cpu and net.dtype == torch.float32 else None
        self.compiled = summation is not None
        # Below torch's grain size its result does not depend on its thread count: no check per call.
        self.unchecked = self.compiled and n_nodes * width < compiled.TORCH_GRAIN_SIZE
        if self.compiled:
            self.floats, self.ints = compiled.pack(
                n_nodes, agents, width, n_columns, net._csr_arrays, net.passes, net.n_genomes, n_out,
                net.stateful, compiled.sigmoid_block(), summation == compiled.FUSED,
            )  # fmt: skip
            bias, self.c, both, self.columns = map(
                torch.from_numpy, compiled.unpack(self.floats, self.ints)[:4]
            )
            self.bias = bias.copy_(net._bias.expand(-1, width))
        else:
            self.bias = net._bias.expand(-1, width).contiguous()
            self.c = torch.empty(n_nodes, width, **like)
            both = torch.empty(2, n_nodes, width, **like)
            self.columns = torch.zeros(n_columns, width, **like)
        # What the gather kernel writes: the columns themselves on the CPU, a host copy otherwise.
        self.columns_numpy = self.columns.numpy() if on_cpu else None
        self.columns_host = self.columns_numpy if on_cpu else self.columns.cpu().numpy()
        self.c_head = self.c[:n_out]
        self.post = (both[0], both[1])
        self._heads = (self.post[0][:n_out], self.post[1][:n_out])
        self.out = torch.empty(n_out, width, **like)

    def other(self, post: torch.Tensor) -> torch.Tensor:
        return self.post[1] if post is self.post[0] else self.post[0]

    def head(self, post: torch.Tensor) -> torch.Tensor:
        return self._heads[0] if post is self.post[0] else self._heads[1]


def compile_genomes(
    genomes: Sequence[Genome],
    device: str | torch.device = "cpu",
    dtype: torch.dtype = torch.float32,
    cycles: int = 4,
    slope: float = STEEPENED_SLOPE,
    stateful: bool = False,
) -> BatchedNetwork:
    """Compile ``genomes`` (same output count; any inputs, hidden nodes, links) into one network.

    Disabled links are left out, and so are links into bias or input nodes (Encog ignores their
    effect). Row g of every input and output batch belongs to ``genomes[g]``.
    """
    if len(genomes) == 0:
        raise ValueError("compile_genomes needs at least one genome")
    if cycles < 1:
        raise ValueError(f"cycles must be >= 1, got {cycles}")
    if dtype not in (torch.float32, torch.float64):
        raise ValueError(f"dtype must be torch.float32 or torch.float64 (sparse addmm's types), got {dtype}")
    n_outputs = genomes[0].n_outputs
    if n_outputs < 1:
        raise ValueError(f"genome {genomes[0].id} has no output nodes")
    max_inputs = max(g.n_inputs for g in genomes)

    n_genomes = len(genomes)
    next_hidden = n_genomes * n_outputs  # hidden nodes follow the outputs of all genomes
    bias_target: list[int] = []
    bias_weight: list[float] = []
    input_source: list[int] = []
    input_target: list[int] = []
    input_weight: list[float] = []
    active_source: list[int] = []
    active_target: list[int] = []
    active_weight: list[float] = []
    for gi, genome in enumerate(genomes):
        if genome.n_outputs != n_outputs:
            raise ValueError(
                f"all genomes must have the same number of outputs: genome {genome.id} has "
                f"{genome.n_outputs}, genome {genomes[0].id} has {n_outputs}"
            )
        # Where each node id lives: ("bias"|"input"|"active", flat index).
        place: dict[int, tuple[str, int]] = {}
        n_bias = n_input = n_output = 0
        for node in genome.nodes:
            if node.id in place:
                raise ValueError(f"genome {genome.id} has two nodes with id {node.id}")
            if node.type == NodeType.BIAS:
                place[node.id] = ("bias", 0)
                n_bias += 1
            elif node.type == NodeType.INPUT:
                place[node.id] = ("input", gi * max_inputs + n_input)
                n_input += 1
            elif node.type == NodeType.OUTPUT:
                place[node.id] = ("active", gi * n_outputs + n_output)
                n_output += 1
            else:
                place[node.id] = ("active", next_hidden)
                next_hidden += 1
        if n_bias != 1:
            raise ValueError(f"genome {genome.id} must have exactly one bias node, has {n_bias}")
        for link in genome.links:
            if link.source not in place or link.target not in place:
                raise ValueError(
                    f"genome {genome.id}: link {link.innovation} ({link.source} -> {link.target}) "
                    "names a node the genome does not have"
                )
            if not link.enabled:
                continue
            target_kind, target = place[link.target]
            if target_kind != "active":
                continue
            source_kind, source = place[link.source]
            weight = slope * link.weight
            if source_kind == "bias":
                bias_target.append(target)
                bias_weight.append(weight)
            elif source_kind == "input":
                input_source.append(source)
                input_target.append(target)
                input_weight.append(weight)
            else:
                active_source.append(source)
                active_target.append(target)
                active_weight.append(weight)

    n_nodes = next_hidden
    n_out = n_genomes * n_outputs
    bias = np.zeros(n_nodes)
    np.add.at(bias, np.asarray(bias_target, dtype=np.int64), bias_weight)
    active_source_arr = np.asarray(active_source, dtype=np.int64)
    active_target_arr = np.asarray(active_target, dtype=np.int64)
    active_weight_arr = np.asarray(active_weight, dtype=np.float64)
    into_output = active_target_arr < n_out

    def csr(rows, cols, weights, n_rows: int, n_cols: int) -> torch.Tensor:
        # Sum in float64, round once: duplicate (source, target) links add up, as in the reference.
        matrix = torch.sparse_coo_tensor(
            torch.tensor(np.array([rows, cols], dtype=np.int64).reshape(2, -1)),
            torch.tensor(np.asarray(weights, dtype=np.float64)),
            (n_rows, n_cols),
            check_invariants=True,
        ).coalesce()
        with warnings.catch_warnings():
            # torch labels all of sparse CSR "beta"; the one operation used here, addmm, is long established.
            warnings.filterwarnings("ignore", "Sparse CSR tensor support is in beta state")
            return matrix.to(dtype).to_sparse_csr().to(device)

    return BatchedNetwork(
        n_genomes=n_genomes,
        max_inputs=max_inputs,
        n_outputs=n_outputs,
        bias=torch.tensor(bias, dtype=dtype, device=device).unsqueeze(1),
        input_weights=csr(input_target, input_source, input_weight, n_nodes, n_genomes * max_inputs),
        recurrent_weights=csr(active_target_arr, active_source_arr, active_weight_arr, n_nodes, n_nodes),
        output_weights=csr(
            active_target_arr[into_output],
            active_source_arr[into_output],
            active_weight_arr[into_output],
            n_out,
            n_nodes,
        ),
        n_links=len(bias_weight) + len(input_weight) + len(active_weight),
        cycles=cycles,
        passes=_passes_needed(active_source_arr, active_target_arr, n_nodes, cycles),
        stateful=stateful,
    )


def _passes_needed(source: np.ndarray, target: np.ndarray, n_nodes: int, cycles: int) -> int:
    """Cycles after which no active node can change any more, at most ``cycles``.

    Every node may change in cycle 1; a node may change in cycle k + 1 only if one of its active
    sources changed in cycle k. A batch with a recurrent loop keeps changing and gets all ``cycles``.
    """
    changing = np.ones(n_nodes, dtype=bool)
    for passes in range(1, cycles):
        following = np.zeros(n_nodes, dtype=bool)
        following[target[changing[source]]] = True
        if not following.any():
            return passes
        changing = following
    return cycles
