"""Offspring allocation on its own: proportional counts, Java rounding, drops, levelling, the total."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from neatm.neat.allocation import allocate_offspring, java_round


def test_counts_follow_the_shares_with_java_rounding():
    assert java_round(2.5) == 3 and java_round(3.5) == 4 and java_round(-0.5) == 0
    # 25 / 75 of 10 = 2.5 -> 3 and 7.5 -> 8: one too many, taken from the weaker leader's species.
    counts = allocate_offspring([1.0, 3.0], [1.0, 3.0], best=1, droppable=[False, False], population_size=10)
    assert counts == [2, 8]


def test_a_stagnant_species_is_dropped_and_its_share_goes_to_the_best():
    counts = allocate_offspring([5.0, 5.0], [9.0, 4.0], best=0, droppable=[False, True], population_size=20)
    assert counts == [20, 0]


def test_the_best_species_gets_one_even_with_a_tiny_share():
    counts = allocate_offspring([1e-6, 1.0], [2.0, 1.0], best=0, droppable=[False, False], population_size=10)
    assert counts[0] == 1 and sum(counts) == 10


def test_all_zero_shares_split_evenly_and_keep_every_species():
    assert allocate_offspring([0.0] * 3, [0.0] * 3, None, [True, False, True], 30) == [10, 10, 10]


def test_when_nothing_keeps_a_count_the_largest_share_takes_all():
    assert allocate_offspring([1.0, 2.0], [5.0, 1.0], None, [True, True], 8) == [0, 8]


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="per species"):
        allocate_offspring([1.0], [1.0, 2.0], None, [False], 10)
    with pytest.raises(ValueError, match="population_size"):
        allocate_offspring([1.0], [1.0], 0, [False], 0)


@st.composite
def species_inputs(draw):
    n = draw(st.integers(1, 12))
    # Shares from 0 to large, some exactly 0, as mean fitnesses (optionally penalised) are.
    share = st.one_of(st.just(0.0), st.floats(0.0, 1e6, allow_nan=False), st.floats(1e-9, 1e-3))
    shares = draw(st.lists(share, min_size=n, max_size=n))
    leaders = draw(st.lists(st.floats(0.0, 1e6, allow_nan=False), min_size=n, max_size=n))
    best = draw(st.one_of(st.none(), st.integers(0, n - 1)))
    droppable = draw(st.lists(st.booleans(), min_size=n, max_size=n))
    if best is not None:
        droppable[best] = False  # the best species is never stagnant (Speciation._stagnant)
    return shares, leaders, best, droppable, draw(st.integers(1, 500))


@settings(max_examples=500, deadline=None)
@given(species_inputs())
def test_counts_always_sum_to_the_population_size(inputs):
    shares, leaders, best, droppable, size = inputs
    counts = allocate_offspring(shares, leaders, best, droppable, size)
    assert sum(counts) == size
    assert all(c >= 0 for c in counts) and len(counts) == len(shares)
    if sum(shares) >= 1e-13:
        living = [i for i, c in enumerate(counts) if c > 0]
        # A stagnant species only lives on as the last one left.
        assert all(not droppable[i] for i in living) or len(living) == 1
