"""The CPU forward pass of a batched network as one compiled call, bit for bit what torch computes.

Why: between two control steps the physics and the sensing evict torch's code and data from the core's
caches, so each of the torch calls of one activation (sparse products, sigmoids) costs several times
its tight-loop cost. One numba call does the same arithmetic in the same order, so nothing changes.

What torch 2.13 does on the CPU in float32 on one thread (an MKL build), found by testing it element by
element (``tests/nn/test_compiled.py`` keeps checking it):

- ``torch.addmm(C, csr, B)`` goes to MKL's ``mkl_sparse_s_mm``. Each element is ``C + s``, where ``s``
  accumulates the row's products from zero in storage order. On Intel's AVX-512 CPUs it does so by fused
  multiply-adds for every width of B tried (1-700) but 4, 8, ..., 24, where MKL switches to another
  kernel (no FMA, the products summed pairwise); on AMD EPYC MKL takes a kernel without FMA, a rounded
  product then a rounded sum, at every width. The kernel does either (``fused``): :func:`summation`
  finds which one a width takes on this machine, and torch does the work for widths that take neither.
- ``sigmoid`` is ``1 / (1 + exp(-x))`` run by TensorIterator over the flattened tensor: blocks of two
  vectors (2 x 16 lanes with AVX512) take SLEEF's ``expf_u10`` (Cody-Waite reduction by ln 2, a degree-5
  polynomial by FMAs, scaling by two powers of two), the last ``n % 32`` elements the scalar loop with
  the C library's ``expf``. The two exps differ by up to 2 ulps on about 0.2 % of inputs, so the kernel
  keeps the same split, by each element's position in the tensor torch would have used.

:func:`summation` checks both operations on this machine for a given width before the compiled path is used.
"""

from __future__ import annotations

import functools
import math
import warnings

import numpy as np
import torch
from numba import njit, types
from numba.extending import intrinsic


@intrinsic
def _fma(typingctx, a, b, c):
    """a * b + c rounded once (LLVM's fma, an instruction on any x86 with FMA)."""
    if not (a == b == c and isinstance(a, types.Float)):
        return None

    def codegen(context, builder, signature, args):
        return builder.fma(*args)

    return a(a, b, c), codegen


@intrinsic
def _float_from_bits(typingctx, bits):
    """The float32 whose bit pattern is the int32 ``bits``."""
    if bits != types.int32:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], context.get_value_type(types.float32))

    return types.float32(bits), codegen


_F = np.float32
# SLEEF's expf_u10 constants: 1 / ln 2, and ln 2 split in two parts (high part exact in few bits).
_INV_LN2 = _F(1.442695040888963407359924681001892137426645954152985934135449406931)
_LN2_HI = _F(0.693145751953125)
_LN2_LO = _F(1.428606765330187045e-06)
_EXP_POLY = tuple(
    _F(c)
    for c in (
        0.000198527617612853646278381,
        0.00139304355252534151077271,
        0.00833336077630519866943359,
        0.0416664853692054748535156,
        0.166666671633720397949219,
        0.5,
    )
)


@njit(inline="always")
def _pow2(q):
    """2 ** q as float32 for -126 <= q <= 127."""
    return _float_from_bits(np.int32((q + 127) << 23))


@njit(inline="always")
def _exp_vectorised(d):
    """exp(d) as torch's vectorised loop computes it (SLEEF expf_u10, FMA variant)."""
    qf = np.rint(d * _INV_LN2)
    # |d| > 104 is overridden below; this only keeps the integer conversion defined.
    qf = qf if (qf > _F(-200.0) and qf < _F(200.0)) else _F(0.0)
    q = np.int32(qf)
    s = _fma(np.float32(q), -_LN2_HI, d)
    s = _fma(np.float32(q), -_LN2_LO, s)
    c0, c1, c2, c3, c4, c5 = _EXP_POLY
    u = _fma(c0, s, c1)
    u = _fma(u, s, c2)
    u = _fma(u, s, c3)
    u = _fma(u, s, c4)
    u = _fma(u, s, c5)
    u = _F(1.0) + _fma(s * s, u, s)
    half = np.int32(q >> 1)
    u = (u * _pow2(half)) * _pow2(np.int32(q - half))
    u = _F(0.0) if d < _F(-104.0) else u
    return _F(np.inf) if _F(100.0) < d else u


@njit(inline="always")
def _squash_into(x, dst, n, block):
    """dst[i] = sigmoid(x[i]) for the first n elements of a flat tensor of n, as torch computes it: the
    elements in whole blocks by its vector loop, the rest by its scalar loop."""
    blocked = n - n % block
    for i in range(blocked):
        dst[i] = _F(1.0) / (_F(1.0) + _exp_vectorised(-x[i]))
    for i in range(blocked, n):
        dst[i] = _F(1.0) / (_F(1.0) + _F(math.exp(-x[i])))


# The loops below run over all agents of a link, or over all elements of a tensor, never per row and
# agent: the physics between two control steps flushes the branch predictors, and each short loop
# then costs a mispredicted exit.


@njit(inline="always")
def _multiply_add(w, x, acc, fused):
    """acc + w * x as MKL's sparse kernel adds one product: rounded once (FMA) or twice."""
    return _fma(w, x, acc) if fused else acc + w * x


@njit(cache=True, error_model="numpy")
def affine(base, indptr, indices, values, source, dst, rows, squash, block, acc, fused):
    """Rows ``:rows`` of ``base + csr @ source`` into ``dst`` (torch.addmm, its products added by FMA
    if ``fused``), then sigmoid if ``squash`` (torch's sigmoid over a (rows, agents) tensor). ``acc``:
    scratch of at least ``rows`` rows. All arrays C-contiguous."""
    agents = base.shape[1]
    n = rows * agents
    sums = acc.reshape(-1)
    for i in range(n):
        sums[i] = _F(0.0)
    for r in range(rows):
        for p in range(indptr[r], indptr[r + 1]):
            w, k = values[p], indices[p]
            for a in range(agents):
                acc[r, a] = _multiply_add(w, source[k, a], acc[r, a], fused)
    flat_base, flat_dst = base.reshape(-1), dst.reshape(-1)
    for i in range(n):
        sums[i] = flat_base[i] + sums[i]
    if squash:
        _squash_into(sums, flat_dst, n, block)
    else:
        for i in range(n):
            flat_dst[i] = sums[i]


@njit(cache=True, error_model="numpy")
def squash(x, dst, rows, block):
    """Rows ``:rows`` of sigmoid(x) into ``dst``, as torch's sigmoid over a (rows, agents) tensor (both
    C-contiguous)."""
    _squash_into(x.reshape(-1), dst.reshape(-1), rows * x.shape[1], block)


@njit(cache=True)
def gather_columns(inputs, columns):
    """(G, A, >= M) -> (G * M, A): row g * M + k holds input column k of genome g's agents."""
    width = columns.shape[0] // inputs.shape[0]
    for g in range(inputs.shape[0]):
        for k in range(width):
            for a in range(inputs.shape[1]):
                columns[g * width + k, a] = inputs[g, a, k]


@njit(cache=True)
def scatter_outputs(outputs, out):
    """(>= G * O, A) -> (G, A, O)."""
    n_out = out.shape[2]
    for g in range(out.shape[0]):
        for o in range(n_out):
            for a in range(out.shape[1]):
                out[g, a, o] = outputs[g * n_out + o, a]


# The header of a network's integer array (see pack): sizes and settings, then the two CSR index arrays.
_NODES, _WIDTH, _COLUMNS, _IN_LINKS, _REC_LINKS, _PASSES, _GENOMES, _N_OUT, _STATEFUL = range(9)
_BLOCK, _AGENTS, _FUSED = 9, 10, 11
_HEADER = 12


def pack(
    n_nodes: int, agents: int, width: int, n_columns: int, csr: tuple[np.ndarray, ...], passes: int,
    n_genomes: int, n_out: int, stateful: bool, block: int, fused: bool,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Everything the kernel reads or writes but the inputs, outputs and state index, in two arrays
    (floats: the buffers and link weights; ints: sizes, settings and link indices), so that a call
    passes four arrays: between two control steps each argument's type check costs a few cache misses.
    ``agents``: the callers' agent count; ``width``: the buffers' (``agents`` and zero columns, see
    neatm.nn.batched). ``csr``: (indptr, indices, values) of the input links, then of the links between
    active nodes. ``fused``: the width's ``summation`` is FUSED."""
    in_ptr, in_idx, in_val, rec_ptr, rec_idx, rec_val = csr
    header = [
        n_nodes,
        width,
        n_columns,
        in_idx.size,
        rec_idx.size,
        passes,
        n_genomes,
        n_out,
        stateful,
        block,
        agents,
        fused,
    ]
    ints = np.concatenate([np.array(header), in_ptr, in_idx, rec_ptr, rec_idx]).astype(np.int64)
    scratch = np.zeros((5 * n_nodes + n_columns) * width, dtype=np.float32)
    return np.concatenate([scratch, in_val, rec_val]).astype(np.float32), ints


@njit(cache=True)
def unpack(floats, ints):
    """Views of ``pack``'s arrays: bias, c (active nodes, width), post (2, active nodes, width),
    columns (genomes * max inputs, width), a scratch like c, the two CSR matrices."""
    n_nodes, width, n_columns, n_in, n_rec = (
        ints[_NODES],
        ints[_WIDTH],
        ints[_COLUMNS],
        ints[_IN_LINKS],
        ints[_REC_LINKS],
    )
    size = n_nodes * width
    bias = floats[:size].reshape(n_nodes, width)
    c = floats[size : 2 * size].reshape(n_nodes, width)
    post = floats[2 * size : 4 * size].reshape(2, n_nodes, width)
    at = 4 * size
    columns = floats[at : at + n_columns * width].reshape(n_columns, width)
    at += n_columns * width
    acc = floats[at : at + size].reshape(n_nodes, width)
    in_val = floats[at + size : at + size + n_in]
    rec_val = floats[at + size + n_in : at + size + n_in + n_rec]
    at = _HEADER
    in_ptr = ints[at : at + n_nodes + 1]
    in_idx = ints[at + n_nodes + 1 : at + n_nodes + 1 + n_in]
    at += n_nodes + 1 + n_in
    rec_ptr = ints[at : at + n_nodes + 1]
    rec_idx = ints[at + n_nodes + 1 : at + n_nodes + 1 + n_rec]
    return bias, c, post, columns, acc, (in_ptr, in_idx, in_val), (rec_ptr, rec_idx, rec_val)


REFUSED = -2


@njit(cache=True, error_model="numpy")
def forward(inputs, out, floats, ints, state):
    """BatchedNetwork._forward (see there) for the inputs (G, A, >= M), outputs into ``out`` (G, A, O),
    on the buffers and links of ``pack``'s arrays (A of their width's columns: the rest stay zero).

    ``state`` is the index of the state buffer (post[0] or post[1]) holding the carried state, -1 for
    none. Returns the index of the buffer holding the new state (stateful), else -1, or REFUSED (having
    done nothing) for inputs or outputs whose shapes do not fit the buffers.
    """
    bias, c, post, columns, acc, (in_ptr, in_idx, in_val), (rec_ptr, rec_idx, rec_val) = unpack(floats, ints)
    passes, n_out, stateful, block = ints[_PASSES], ints[_N_OUT], ints[_STATEFUL] != 0, ints[_BLOCK]
    fused = ints[_FUSED] != 0
    n_nodes, agents, n_genomes = c.shape[0], ints[_AGENTS], ints[_GENOMES]
    if not (
        out.shape[0] == n_genomes and out.shape[1] == agents and n_genomes * out.shape[2] == n_out
        and inputs.shape[0] == n_genomes and inputs.shape[1] == agents
        and inputs.shape[2] * n_genomes >= columns.shape[0]
    ):  # fmt: skip
        return REFUSED
    gather_columns(inputs, columns)
    affine(bias, in_ptr, in_idx, in_val, columns, c, n_nodes, False, block, acc, fused)
    if not stateful and passes == 1:
        squash(c, post[0], n_out, block)
        scatter_outputs(post[0], out)
        return -1
    if state < 0:
        squash(c, post[0], n_nodes, block)
        cur, cycles = 0, passes - 1
    else:
        cur, cycles = state, passes
    if not stateful:
        cycles -= 1  # the last pass below computes the outputs only
    for _ in range(cycles):
        affine(c, rec_ptr, rec_idx, rec_val, post[cur], post[1 - cur], n_nodes, True, block, acc, fused)
        cur = 1 - cur
    if stateful:
        scatter_outputs(post[cur], out)
        return cur
    affine(c, rec_ptr, rec_idx, rec_val, post[cur], post[1 - cur], n_out, True, block, acc, fused)
    scatter_outputs(post[1 - cur], out)
    return -1


#: TensorIterator runs a pointwise kernel such as sigmoid in one piece below this many elements, on
#: one thread (at::internal::GRAIN_SIZE); above, it splits the tensor between torch's threads.
TORCH_GRAIN_SIZE = 32768


def sigmoid_block() -> int | None:
    """Elements per block of torch's vectorised float32 loop on this CPU (two vectors), or None where
    torch's kernel does not use the FMA variant of SLEEF checked here."""
    return {"AVX512": 32, "AVX2": 16}.get(torch.backends.cpu.get_cpu_capability())


#: ``summation``'s answers: MKL's sparse kernel adds each product by FMA, or rounds it first.
FUSED, PLAIN = "fused", "plain"


@functools.cache
def summation(agents: int) -> str | None:
    """How torch's float32 sparse addmm adds its products on this machine, on one thread, for dense
    operands ``agents`` wide: FUSED or PLAIN where the compiled kernels give its result and its sigmoid's
    bit for bit, else None (checked once per width and process on random operands and the sigmoid's
    edge values)."""
    block = sigmoid_block()
    if block is None:
        return None
    rng = np.random.default_rng(agents)
    rows, cols = 48, 40
    dense = (rng.random((rows, cols)) < 0.3) * rng.normal(0, 4, (rows, cols))
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "Sparse CSR tensor support is in beta state")
        csr = torch.from_numpy(dense.astype(np.float32)).to_sparse_csr()
    source = rng.normal(0, 2, (cols, agents)).astype(np.float32)
    base = rng.normal(0, 2, (rows, agents)).astype(np.float32)
    edges = np.array([0.0, -0.0, 88.7, -88.7, 100.0, -100.0, 104.0, -104.0, 1e-40, np.inf, -np.inf])
    x = rng.normal(0, 30, rows * agents).astype(np.float32)
    x[: edges.size] = edges
    x = x.reshape(rows, agents)
    acc = np.empty((rows, agents), dtype=np.float32)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        expected = torch.addmm(torch.from_numpy(base), csr, torch.from_numpy(source)).numpy()
        got = np.empty_like(base)
        found = None
        for mode in (FUSED, PLAIN):
            affine(base, csr.crow_indices().numpy(), csr.col_indices().numpy(), csr.values().numpy(),
                   source, got, rows, False, block, acc, mode == FUSED)  # fmt: skip
            if np.array_equal(got.view(np.int32), expected.view(np.int32)):
                found = mode
                break
        for n_rows in (1, 3, rows):
            expected = torch.sigmoid(torch.from_numpy(x[:n_rows])).numpy()
            squash(x, got, n_rows, block)
            if not np.array_equal(got[:n_rows].view(np.int32), expected.view(np.int32)):
                found = None
    finally:
        torch.set_num_threads(threads)
    return found


def matches_torch(agents: int) -> bool:
    """Whether the compiled kernels give torch's result for operands ``agents`` wide (``summation``)."""
    return summation(agents) is not None
