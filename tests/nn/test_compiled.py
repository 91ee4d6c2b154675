"""The compiled CPU forward pass against torch, bit for bit: its two operations and whole activations."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import torch
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from neatm.nn import compile_genomes, compiled

from .test_batched import batch_inputs, population

pytestmark = pytest.mark.skipif(compiled.sigmoid_block() is None, reason="no FMA vector kernel in torch")
#: The compiled path reproduces MKL's two sparse kernels: the FMA one MKL picks on Intel's AVX-512 CPUs,
#: and the one without FMA it picks on AMD EPYC (both CPUs this suite runs on). On a CPU where MKL takes
#: a third, the kernel refuses every width and torch runs every call
#: (``test_compiled_activate_into_is_activate_bit_for_bit`` checks that fallback).
needs_compiled_path = pytest.mark.skipif(
    not compiled.matches_torch(100),
    reason="MKL's sparse kernel on this CPU is neither of the ones the compiled path reproduces",
)


@pytest.fixture(autouse=True)
def one_thread():
    """The compiled path reproduces torch on one thread (as in an evaluation unit)."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def bits(x) -> np.ndarray:
    return np.asarray(x, dtype=np.float32).view(np.int32)


def random_csr(rng: np.random.Generator, rows: int, cols: int, density: float, scale: float) -> torch.Tensor:
    dense = (rng.random((rows, cols)) < density) * rng.normal(0, scale, (rows, cols))
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "Sparse CSR tensor support is in beta state")
        return torch.from_numpy(dense.astype(np.float32)).to_sparse_csr()


@needs_compiled_path
@settings(max_examples=200, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    rows=st.integers(1, 300),
    cols=st.integers(1, 300),
    agents=st.integers(1, 260),
    density=st.floats(0.0, 0.4),
    scale=st.sampled_from([1.0, 30.0, 1e4]),
)
def test_affine_is_torch_sparse_addmm(seed, rows, cols, agents, density, scale):
    assume(compiled.matches_torch(agents))  # MKL sums a few widths in another order: torch does those
    rng = np.random.default_rng(seed)
    csr = random_csr(rng, rows, cols, density, scale)
    source = rng.normal(0, scale, (cols, agents)).astype(np.float32)
    base = rng.normal(0, scale, (rows, agents)).astype(np.float32)
    expected = torch.addmm(torch.from_numpy(base), csr, torch.from_numpy(source)).numpy()
    got = np.empty_like(base)
    args = (csr.crow_indices().numpy(), csr.col_indices().numpy(), csr.values().numpy(), source, got)
    fused = compiled.summation(agents) == compiled.FUSED
    compiled.affine(base, *args, rows, False, compiled.sigmoid_block(), np.empty_like(base), fused)
    assert np.array_equal(bits(got), bits(expected))


@needs_compiled_path
def test_widths_where_mkl_sums_otherwise_are_found():
    """The widths found here (torch 2.13's MKL, AVX512 on Intel) take another kernel in MKL; all others
    match (on AMD EPYC, every width)."""
    found = [a for a in range(1, 65) if not compiled.matches_torch(a)]
    assert set(found) <= {4, 8, 12, 16, 20, 24}
    assert compiled.matches_torch(100)  # the evaluator's unit: 5 runs x 20 robots


@settings(max_examples=200, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    rows=st.integers(1, 60),
    agents=st.integers(1, 130),
    scale=st.sampled_from([1.0, 10.0, 100.0, 1e30]),
)
def test_squash_is_torch_sigmoid(seed, rows, agents, scale):
    """Every position of the tensor, the vector blocks and the scalar tail, including the saturated ends."""
    x = (np.random.default_rng(seed).normal(0, scale, (rows, agents))).astype(np.float32)
    got = np.empty_like(x)
    compiled.squash(x, got, rows, compiled.sigmoid_block())
    assert np.array_equal(bits(got), bits(torch.sigmoid(torch.from_numpy(x))))


def test_squash_is_torch_sigmoid_over_all_magnitudes():
    """A sweep of float32 bit patterns (every 9973rd, all exponents, denormals and infinities), both in
    vector blocks and in the scalar tail, whose exps differ by up to 2 ulps."""
    x = np.arange(-(2**31), 2**31, 9973, dtype=np.int64).astype(np.int32).view(np.float32)
    x = np.concatenate([x[~np.isnan(x)], [np.inf, -np.inf, 0.0, -0.0]]).astype(np.float32)
    block = compiled.sigmoid_block()
    rows = x[: x.size - x.size % block].reshape(-1, block)
    got = np.empty_like(rows)
    compiled.squash(rows, got, rows.shape[0], block)
    assert np.array_equal(bits(got), bits(torch.sigmoid(torch.from_numpy(rows))))
    tails = x[: x.size - x.size % (block - 1)].reshape(-1, 1, block - 1)  # shorter than a block: scalar
    for row in tails[::7]:
        got = np.empty_like(row)
        compiled.squash(row, got, 1, block)
        assert np.array_equal(bits(got), bits(torch.sigmoid(torch.from_numpy(row))))


@settings(max_examples=100, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    input_counts=st.lists(st.integers(0, 12), min_size=1, max_size=8),
    n_outputs=st.integers(1, 3),
    steps=st.integers(0, 60),
    agents=st.sampled_from([1, 2, 3, 5, 7, 20, 31, 33, 100, 101]),
    cycles=st.integers(1, 6),
    stateful=st.booleans(),
    scale=st.sampled_from([1.0, 100.0]),
)
def test_compiled_activate_into_is_activate_bit_for_bit(
    seed, input_counts, n_outputs, steps, agents, cycles, stateful, scale
):
    genomes = population(seed, input_counts, n_outputs, steps)
    for genome in genomes:
        for link in genome.links:
            link.weight *= scale
    loop = compile_genomes(genomes, cycles=cycles, stateful=stateful)
    plain = compile_genomes(genomes, cycles=cycles, stateful=stateful)
    rng = np.random.default_rng(seed)
    out = np.empty((len(genomes), agents, n_outputs), dtype=np.float32)
    for _ in range(3):
        x = batch_inputs(rng, genomes, agents) * np.float32(scale)
        loop.activate_into(x.astype(np.float64), out)  # the worlds' observations are float64
        assert np.array_equal(bits(out), bits(plain.activate(x)))
    assert loop._buffers.compiled == compiled.matches_torch(loop._buffers.width)


def test_activate_and_the_compiled_path_share_the_carried_state():
    genomes = population(21, [4, 6, 3], 2, 50)
    rng = np.random.default_rng(0)
    mixed = compile_genomes(genomes, stateful=True)
    plain = compile_genomes(genomes, stateful=True)
    out = np.empty((3, 7, 2), dtype=np.float32)
    for step in range(6):
        x = batch_inputs(rng, genomes, 7)
        expected = plain.activate(x)
        if step % 2:
            mixed.activate_into(x, out)
        else:
            out = mixed.activate(x).numpy()
        assert np.array_equal(bits(out), bits(expected))


@needs_compiled_path
def test_torch_threads_matter_only_for_tensors_torch_splits():
    """Above torch's grain size a sigmoid is split between threads; the compiled path then waits for one
    thread, and activate_into still gives activate's result."""
    genomes = population(5, [3] * 40, 2, 30)
    agents = 1 + compiled.TORCH_GRAIN_SIZE // compile_genomes(genomes).n_nodes
    x = batch_inputs(np.random.default_rng(1), genomes, agents)
    torch.set_num_threads(2)
    net = compile_genomes(genomes)
    out = np.empty((len(genomes), agents, 2), dtype=np.float32)
    net.activate_into(x, out)
    assert net._buffers.compiled and not net._buffers.unchecked
    assert np.array_equal(bits(out), bits(compile_genomes(genomes).activate(x)))


@needs_compiled_path
def test_calls_the_kernel_refuses_are_checked_and_explained():
    """After a first call the kernel checks the shapes itself (numba does not check bounds)."""
    genomes = population(8, [3, 5], 2, 20)
    net = compile_genomes(genomes)
    x = batch_inputs(np.random.default_rng(2), genomes, 7)
    net.activate_into(x, np.empty((2, 7, 2), dtype=np.float32))
    assert net._buffers.unchecked
    with pytest.raises(ValueError, match="out must be shaped"):
        net.activate_into(x, np.empty((4, 7, 1), dtype=np.float32))  # as many outputs, other shape
    with pytest.raises(ValueError, match="inputs must be shaped"):
        net.activate_into(x[:, :, :4], np.empty((2, 7, 2), dtype=np.float32))
    with pytest.raises(ValueError, match="inputs must be shaped"):
        net.activate_into(x.reshape(1, 14, -1), np.empty((1, 14, 2), dtype=np.float32))
