"""The sensor kernel's cheap tests that stand in front of its exact ones (neatm/sim/sensors.py) never
decide otherwise than the exact test would: a skipped wall or object is one the exact test rejects."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from neatm.sim import sensors

ARENA = 20.0
RADIUS = 0.15

#: A field: its wall (0-3), the apex's distance from the wall's line (negative: beyond it) and position
#: along it, the axis, half the field of view, the range, and whether it is the original's triangle.
FIELDS = (
    st.integers(0, 3),
    st.floats(-0.3, 4.5),
    st.floats(-0.5, ARENA + 0.5),
    st.floats(-math.pi, math.pi),
    st.floats(0.01, 1.55),
    st.sampled_from([0.2, 4.0]) | st.floats(0.01, 5.0),
    st.booleans(),
)


def field(k, gap, along, axis, half, reach):
    """The apex at ``gap`` inside wall k and ``along`` it, and the field's unit vectors (axis, edges)."""
    nx, ny, offset = sensors._WALL_NORMALS[k, :3]
    foot = (
        (ARENA, along) if nx > 0 else (0.0, along) if nx < 0 else (along, ARENA) if ny > 0 else (along, 0.0)
    )
    ax, ay = foot[0] - gap * nx, foot[1] - gap * ny
    assert offset in (0.0, 1.0)
    units = [(math.cos(axis + a), math.sin(axis + a)) for a in (0.0, half, -half)]
    return ax, ay, units


@settings(max_examples=600, deadline=None)
@given(*FIELDS, st.none() | st.floats(1.0 - 1e-9, 1.0 + 1e-9) | st.floats(0.999, 1.001))
def test_beyond_reach_only_skips_walls_out_of_the_field(k, gap, along, axis, half, reach, triangle, scale):
    """_beyond_reach never skips a wall that _wall_in_field or _wall finds in the field (cones and
    triangles), also when the wall's line is near the field's farthest point towards it (at ``scale`` x
    that distance)."""
    ax, ay, ((dx, dy), (e1x, e1y), (e2x, e2y)) = field(k, gap, along, axis, half, reach)
    nx, ny = sensors._WALL_NORMALS[k, :2]
    extent = (
        1.0 if nx * dx + ny * dy >= math.cos(half) else max(nx * e1x + ny * e1y, nx * e2x + ny * e2y, 0.0)
    )
    if scale is not None and extent > 0.0:
        ax, ay, _ = field(k, reach * extent * scale, along, axis, half, reach)
    cos_half = math.cos(half)
    far, wide = (reach * cos_half, reach * math.tan(half) * cos_half) if triangle else (math.inf, 0.0)
    seen = sensors._wall_in_field(ax, ay, dx, dy, e1y, -e1x, -e2y, e2x, reach, far, k, ARENA)
    skipped = sensors._beyond_reach(ax, ay, dx, dy, e1x, e1y, e2x, e2y, cos_half, reach, k, ARENA)
    assert not (seen and skipped)
    # Nor one whose half-plane beyond the line _wall finds in the field, within the range (the largest
    # bound: with any smaller one _wall reads nothing below it either).
    limit = reach * (1.0 + 1e-12)
    beyond = sensors._wall(ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y, reach, far, wide, k, ARENA, limit)
    assert not (beyond < limit and skipped)


@njit
def hypot_within(x, y, reach):
    """The test _within stands for, with the kernel's hypot (libm's, which differs from Python's)."""
    return math.hypot(x, y) <= reach


@settings(max_examples=600, deadline=None)
@given(
    st.floats(-5.0, 5.0), st.floats(-5.0, 5.0), st.floats(0.0, 5.0), st.floats(-1e-6, 1e-6),
    st.floats(-math.pi, math.pi),
)  # fmt: skip
def test_within_is_the_hypot_test(x, y, reach, nudge, angle):
    """_within(x, y, r) is hypot(x, y) <= r, for points anywhere and within rounding of the circle."""
    assert sensors._within(x, y, reach) == hypot_within(x, y, reach)
    px, py = (reach + nudge) * math.cos(angle), (reach + nudge) * math.sin(angle)
    assert sensors._within(px, py, reach) == hypot_within(px, py, reach)


@settings(max_examples=400, deadline=None)
@given(*FIELDS, st.floats(-math.pi, math.pi), st.floats(0.0, 1.0))
def test_centre_gap_skips_only_walls_the_apex_tests_skip(
    k, gap, along, axis, half, reach, triangle, heading, bound
):
    """The kernel skips wall k for a robot whose centre is beyond the field's reach (or its bound) plus
    the radius: then the apex's test in the stale branch skips it too, and _wall reads nothing below the
    bound."""
    cx, cy, ((dx, dy), (e1x, e1y), (e2x, e2y)) = field(k, gap, along, axis, half, reach)
    nx, ny, offset = sensors._WALL_NORMALS[k, :3]
    centre_gap = offset * ARENA - (nx * cx + ny * cy)
    rim = heading  # the sensor's bearing on the rim
    ax, ay = cx + RADIUS * math.cos(rim), cy + RADIUS * math.sin(rim)
    if abs(centre_gap) - RADIUS > reach * (1.0 + 1e-9) + sensors._SLACK:
        assert abs(offset * ARENA - nx * ax - ny * ay) > reach * (1.0 + 1e-9)
    bound *= reach * (1.0 + 1e-12)
    if centre_gap - RADIUS - sensors._SLACK >= bound:
        cos_half = math.cos(half)
        far, wide = (reach * cos_half, reach * math.tan(half) * cos_half) if triangle else (math.inf, 0.0)
        d = sensors._wall(ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y, reach, far, wide, k, ARENA, bound)
        assert d >= bound
