"""The shared range check behind every config's __post_init__."""

import math

import pytest

from neatm.checks import check_number


@pytest.mark.parametrize(
    "value, kwargs, message",
    [
        (-1, {"low": 0}, "x must be >= 0, got -1"),
        (0.0, {"low": 0, "low_open": True}, r"x must be > 0, got 0.0"),
        (1.5, {"low": 0, "high": 1}, r"x must be in \[0, 1\], got 1.5"),
        (1.0, {"low": 0, "high": 1, "high_open": True}, r"x must be in \[0, 1\), got 1.0"),
        (2.0, {"low": 1, "integer": True}, "x must be an integer >= 1, got 2.0"),
        (True, {"low": 0}, "x must be a number >= 0, got True"),
        (math.nan, {"low": 0}, "x must be a number >= 0, got nan"),
        ("3", {}, "x must be a number, got '3'"),
        (math.inf, {}, "x must be a number, got inf"),
    ],
)
def test_bad_values_are_refused_with_the_field_and_bounds(value, kwargs, message):
    with pytest.raises(ValueError, match=message):
        check_number("x", value, **kwargs)


@pytest.mark.parametrize(
    "value, kwargs",
    [
        (0, {"low": 0}),
        (1, {"low": 0, "high": 1}),
        (0.5, {"low": 0, "high": 1, "low_open": True}),
        (7, {"integer": True}),
    ],
)
def test_good_values_pass(value, kwargs):
    check_number("x", value, **kwargs)
