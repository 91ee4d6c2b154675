"""Compiled geometry over all robots of all worlds: the sensors.

A positioned sensor has a field with its apex on the robot's rim (table 4: bearing, orientation, range,
field of view): a cone (a sector of radius range) or the original's triangle (``sim.sensors.sensor_field``).
It sees other robots, resources and walls; an object is in the field when it overlaps it, and the sensor
reads the response curve (``sim.sensors.ir_response``, ``ultrasonic_response``) at the nearest object's
distance. That distance is exact by default: for a convex object and a convex field (field of view <= pi)
the nearest point of the object inside the field is the object's own nearest point to the apex when that
lies in the field, else the first hit along one of the field's two edge rays, else (triangle) its nearest
point on the far edge; no sampled rays. ``sim.sensors.resource_sensing``, ``robot_sensing`` and
``wall_sensing`` switch each kind of object to the original's rule instead (facts sheet section (c)).
Column 0 is the bottom sensor (``sim.sensors.bottom_offset``, ``bottom_response``).

With ``sim.sensors.stale_contacts`` what is in a field is decided at the poses before the last step and
measured at the current ones, as JBox2D's sensor contacts were. ``sim.sensors.jbox2d_rotation`` reads the
walls as the original does in float32 through JBox2D's sine table, a wall counting as in a triangle when
within the shapes' 2 cm of skins (measured: benchmarks/original/harness/UltrasonicWalls.java). Not
reproduced (small): the same skins and float32 sums for robots and resources. Under the original's rules
what is in a triangle is decided by intersection tests (``sense``), within issue 21's 1e-6 of the reference
(tests/sim/test_sensor_tolerance.py).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .config import FieldShape, Response, SimConfig
from .morphology import Sensor, SensorType
from .state import ANGLE, X, Y

_EPS = 1e-12
#: The original's IR curve (facts sheet (c)): min(GAIN x Gamma(SHAPE, SCALE) pdf at the distance in mm, 1).
GAMMA_SHAPE, GAMMA_SCALE_MM, GAMMA_GAIN = 2.5, 2.0, 6.64
_GAMMA_FACTOR = GAMMA_GAIN / (math.gamma(GAMMA_SHAPE) * GAMMA_SCALE_MM**GAMMA_SHAPE)
#: The original's test for a wall square to (or along) a sensor's axis, metres (its Utils.EPSILON).
_WALL_EPS = 1e-6
#: Metres added to a cheap test that stands in front of an exact one, so that it never rejects what the
#: exact test would accept: far above the rounding of coordinates below 1e3 m.
_SLACK = 1e-9
#: With sim.sensors.jbox2d_rotation, how near a wall must come to a (triangle) field to be in it, m: JBox2D's
#: sensor contact begins within the two shapes' skins, 0.01 m each (Settings.polygonRadius).
JBOX2D_SKIN = 0.02
_RESPONSE_CODE = {Response.linear: 0.0, Response.span: 1.0, Response.gamma: 2.0}


#: JBox2D's sine table in the original's fork (Settings: SINCOS_LUT_ENABLED true, SINCOS_LUT_LERP false,
#: SINCOS_LUT_PRECISION 1.1e-4f, SINCOS_LUT_LENGTH ceil(2 pi / 1.1e-4) = 57120; read from its bytecode and
#: measured, benchmarks/original/harness/LutProbe.java).
_LUT_STEP = np.float32(1.1e-4)
_LUT = np.sin((np.arange(57120, dtype=np.float32) * _LUT_STEP).astype(np.float64)).astype(np.float32)


_TWO_PI32, _HALF_PI32 = np.float32(6.2831855), np.float32(1.5707964)


@njit(cache=True, inline="always")
def _f(value):
    """A float32 value: applied after every single operation of the original's float arithmetic (an
    operation done in float64 and rounded once gives the float32 result exactly)."""
    return np.float32(value)


@njit(cache=True, inline="always")
def _lut_sin(x):
    """jbox2d_sincos's table lookup for one float32 angle, the entry computed on the fly."""
    if not -_TWO_PI32 < x < _TWO_PI32:  # (the remainder of a smaller angle is itself)
        x = _f(np.fmod(x, _TWO_PI32))
    if x < 0.0:
        x = _f(x + _TWO_PI32)
    i = int(math.floor(_f(_f(x / _LUT_STEP) + np.float32(0.5)))) % 57120
    return _f(math.sin(np.float64(_f(np.float32(i) * _LUT_STEP))))  # float64's sin, not numba's sinf


@njit(cache=True, inline="always")
def lut_rot(angle):
    """(cos, sin) of a float32 angle as JBox2D's Rot.set computes them (see jbox2d_sincos)."""
    return _lut_sin(_f(_HALF_PI32 - angle)), _lut_sin(angle)


def jbox2d_sincos(angle) -> tuple[np.ndarray, np.ndarray]:
    """(cos, sin) of ``angle`` (float32) as the original's JBox2D computes every rotation (Rot.set, so
    each body's transform): MathUtils.sin rounds the angle, taken modulo the float 2 pi and made
    non-negative, to the nearest table entry (no interpolation; the table's 57120 steps overrun 2 pi, so
    a negative angle lands about 2.5e-5 rad off its positive twin), and cos(x) is sin(pi/2 - x). The
    kernels' own lookup (``sim.sensors.jbox2d_rotation``) is lut_rot, tested against this."""

    def lut_sin(x):
        x = np.fmod(x, np.float32(6.2831855))
        x = np.where(x < 0, x + np.float32(6.2831855), x).astype(np.float32)
        index = np.floor(x / _LUT_STEP + np.float32(0.5)).astype(np.int64) % len(_LUT)
        return _LUT[index]

    a = np.asarray(angle, dtype=np.float32)
    return lut_sin(np.float32(1.5707964) - a), lut_sin(a)


#: A wall's rotation (its body's angle 0) through the table: (1, 0).
_WALL_ROT = tuple(np.float32(v) for v in jbox2d_sincos(0.0))


@njit(cache=True)
def gamma_curve(d):
    """The original's IR reading at distance ``d`` metres: 0 at contact, 1.0 at 3 mm, ~0 beyond 15 mm."""
    mm = d * 1000.0
    if mm <= 0.0:
        return 0.0
    return min(_GAMMA_FACTOR * mm ** (GAMMA_SHAPE - 1.0) * math.exp(-mm / GAMMA_SCALE_MM), 1.0)


@njit(cache=True, inline="always")
def _response(code, d, rng, blind):
    """A sensor's reading of nearest distance ``d`` (see config.Response for the codes)."""
    if code == 0.0:
        return 1.0 - max(d, blind) / rng
    if code == 1.0:
        return 1.0 if d <= blind else 1.0 - (d - blind) / (rng - blind)
    return gamma_curve(d)


@njit(cache=True, inline="always")
def _in_cone(vx, vy, dx, dy, cos_half):
    """Whether vector v from the apex lies in the cone of axis d and half-angle acos(cos_half)."""
    return vx * dx + vy * dy >= cos_half * math.sqrt(vx * vx + vy * vy) - 1e-12


@njit(cache=True, inline="always")
def _far_hit(lo, hi, far, wide):
    """Distance from the apex to the nearest point of the lateral interval [lo, hi] of the triangle's far
    edge (at axial distance ``far``, lateral extent +-``wide``), inf if they do not meet."""
    lo, hi = max(lo, -wide), min(hi, wide)
    if lo > hi:
        return np.inf
    t = 0.0 if lo <= 0.0 <= hi else min(abs(lo), abs(hi))
    return math.sqrt(far * far + t * t)


@njit(cache=True, inline="always")
def _ray_circle(ax, ay, ex, ey, cx, cy, rad, length):
    """Distance along the ray (a, e) to the circle (c, rad) within ``length``, inf if missed; a is outside."""
    vx, vy = cx - ax, cy - ay
    tp = vx * ex + vy * ey
    if tp <= 0.0:
        return np.inf
    disc = rad * rad - (vx * vx + vy * vy - tp * tp)
    if disc < 0.0:
        return np.inf
    t = tp - math.sqrt(disc)
    return t if t <= length else np.inf


@njit(cache=True, inline="always")
def _circle(ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y, rng, far, wide, cx, cy, rad, best):
    """Nearest point of a circle inside the field (a cone when ``far`` is inf, else the triangle)."""
    vx, vy = cx - ax, cy - ay
    dist = math.sqrt(vx * vx + vy * vy)
    if dist - rad >= best:
        return best
    if dist <= rad:
        return 0.0
    if _in_cone(vx, vy, dx, dy, cos_half) and (dist - rad) * (vx * dx + vy * dy) <= far * dist:
        return dist - rad
    best = min(
        best, _ray_circle(ax, ay, e1x, e1y, cx, cy, rad, rng), _ray_circle(ax, ay, e2x, e2y, cx, cy, rad, rng)
    )
    if far < np.inf:
        off = vx * dx + vy * dy - far
        if abs(off) <= rad:
            lateral, q = -vx * dy + vy * dx, math.sqrt(rad * rad - off * off)
            best = min(best, _far_hit(lateral - q, lateral + q, far, wide))
    return best


@njit(cache=True, inline="always")
def _line_box(px, py, ex, ey, half):
    """Parameter interval (lo, hi) of the line p + t e inside the box [-half, half]^2 (empty: lo > hi)."""
    lo, hi = -np.inf, np.inf
    for p, e in ((px, ex), (py, ey)):
        if abs(e) < _EPS:
            if abs(p) > half:
                return np.inf, -np.inf
            continue
        t1, t2 = (-half - p) / e, (half - p) / e
        lo = max(lo, min(t1, t2))
        hi = min(hi, max(t1, t2))
    return lo, hi


@njit(cache=True, inline="always")
def _ray_box(px, py, ex, ey, half, length):
    """Distance along the ray (p, e) to the box [-half, half]^2 within ``length`` (0 from inside), or inf."""
    lo, hi = _line_box(px, py, ex, ey, half)
    lo = max(lo, 0.0)
    return lo if lo <= hi and lo <= length else np.inf


@njit(cache=True, inline="always")
def _square(ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y, rng, far, wide, cx, cy, c, s, half, best):
    """Nearest point of a square (centre c, angle with cosine c and sine s, half side) in the field."""
    # The apex in the square's frame, where the square is the box [-half, half]^2.
    rx, ry = ax - cx, ay - cy
    px, py = c * rx + s * ry, -s * rx + c * ry
    qx, qy = min(max(px, -half), half) - px, min(max(py, -half), half) - py
    dist = math.sqrt(qx * qx + qy * qy)
    if dist == 0.0:
        return 0.0  # the apex is inside
    if dist >= best:
        return best
    wx, wy = c * qx - s * qy, s * qx + c * qy
    if _in_cone(wx, wy, dx, dy, cos_half) and wx * dx + wy * dy <= far:
        return dist
    t1 = _ray_box(px, py, c * e1x + s * e1y, -s * e1x + c * e1y, half, rng)
    t2 = _ray_box(px, py, c * e2x + s * e2y, -s * e2x + c * e2y, half, rng)
    best = min(best, t1, t2)
    if far < np.inf:
        # The far edge's centre and direction (the field's left) in the square's frame.
        fx, fy = px + far * (c * dx + s * dy), py + far * (-s * dx + c * dy)
        lo, hi = _line_box(fx, fy, c * -dy + s * dx, -s * -dy + c * dx, half)
        best = min(best, _far_hit(lo, hi, far, wide))
    return best


@njit(cache=True, inline="always")
def _rays_square(ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y, rng, cx, cy, c, s, half):
    """The original's reading of a square: the axis ray (length rng), else the left then the right edge
    ray (length rng / cos_half), the distance being the hit fraction x rng; 0 from inside; else inf."""
    rx, ry = ax - cx, ay - cy
    px, py = c * rx + s * ry, -s * rx + c * ry
    t = _ray_box(px, py, c * dx + s * dy, -s * dx + c * dy, half, rng)
    if t < np.inf:
        return t
    reach = rng / cos_half
    for ex, ey in ((e1x, e1y), (e2x, e2y)):
        t = _ray_box(px, py, c * ex + s * ey, -s * ex + c * ey, half, reach)
        if t < np.inf:
            return t * cos_half
    return np.inf


@njit(cache=True, inline="always")
def _circle_original(ax, ay, dx, dy, tan_half, cx, cy, rad):
    """The original's reading of a circle: |centre| - rad between the edge lines (tested vertically at
    the centre's axial distance), else the far crossing of the edge line it straddles; inf if outside."""
    vx, vy = cx - ax, cy - ay
    u, w = vx * dx + vy * dy, -vx * dy + vy * dx  # the centre in the sensor's frame (axis, left)
    edge = tan_half * u
    if edge < w - rad or -edge > w + rad:
        return np.inf
    if -edge <= w <= edge:
        return math.sqrt(u * u + w * w) - rad
    slope = -tan_half if w < -edge else tan_half  # the crossed edge line: lateral = slope x axial
    b, k = u + slope * w, 1.0 + slope * slope
    x = (b + math.sqrt(max(b * b - k * (u * u + w * w - rad * rad), 0.0))) / k
    return abs(x) * math.sqrt(k)


@njit(cache=True, inline="always")
def wall_original(ax, ay, dx, dy, tan_half, k, size):
    """The original's line arithmetic for wall k (see sim.sensors.wall_sensing), in the sensor's frame (x
    along the axis, y to the left); the apex is (ax, ay) in the world."""
    p1x, p1y = _WALL_NORMALS[k, 3] * size, _WALL_NORMALS[k, 4] * size
    p2x, p2y = _WALL_NORMALS[k, 5] * size, _WALL_NORMALS[k, 6] * size
    x1, y1 = (p1x - ax) * dx + (p1y - ay) * dy, -(p1x - ax) * dy + (p1y - ay) * dx
    x2, y2 = (p2x - ax) * dx + (p2y - ay) * dy, -(p2x - ax) * dy + (p2y - ay) * dx
    ddx, ddy = x2 - x1, y2 - y1
    g = tan_half
    if abs(ddy) < _WALL_EPS:  # along the axis: the point level with the left edge, or the near end
        near_x, near_y = (x1, y1) if x1 <= x2 else (x2, y2)
        return math.hypot(max(near_y / g, near_x), near_y)
    if y2 < y1:
        x1, y1, x2, y2 = x2, y2, x1, y1
    if abs(ddx) < _WALL_EPS:  # square to the axis: the nearest point between the edge lines
        lo, hi = max(-g * x1, y1), min(g * x1, y2)
        if lo > 0.0:
            return math.hypot(x1, lo)
        if hi < 0.0:
            return math.hypot(x1, hi)
        return x1
    m = ddy / ddx
    c = y1 - m * x1
    # The wall's points at lateral -g and +g (these are not on the edge lines), or its ends.
    if y1 <= -g:
        x1, y1 = (-g - c) / m, -g
    if y2 >= g:
        x2, y2 = (g - c) / m, g
    # A "perpendicular foot" from the sensor's world position, set in the sensor's frame.
    denominator = ay + ax / m - c
    numerator = m + 1.0 / m
    foot = numerator / denominator if denominator != 0.0 else math.copysign(np.inf, numerator)
    if foot > x2:
        return math.hypot(x2, y2)
    if foot < x1:
        return math.hypot(x1, y1)
    return math.hypot(foot, m * foot + c)


@njit(cache=True, inline="always")
def _hypot32(x, y):
    """(float) Math.hypot of two floats: in float64 (numba's float32 hypot is hypotf)."""
    return _f(math.hypot(np.float64(x), np.float64(y)))


@njit(cache=True, inline="always")
def wall_jbox2d(x, y, qc, qs, cos_b, sin_b, rel_c, rel_s, g, radius, k, size):
    """wall_original's line arithmetic as the original runs it (sim.sensors.jbox2d_rotation): in float32
    throughout, from the robot's pose held in float32 and every rotation through JBox2D's table (the
    body's, the sensor's on the body, the wall's), the sensor's transform composed with the body's and the
    wall's ends brought into the sensor's frame as JBox2D's Transform does, the walls being edges about
    their sides' midpoints. ``qc``, ``qs``: the body's rotation (lut_rot of its float32 heading);
    ``cos_b``, ``sin_b``: the bearing's (float64 of the float32 bearing);
    ``rel_c``, ``rel_s``: the table's rotation of bearing + orientation; ``g``: tan(fov / 2) in float32."""
    x, y, r = _f(x), _f(y), _f(radius)
    px, py = _f(cos_b * r), _f(sin_b * r)  # the apex on the body
    sc, ss = _f(_f(qc * rel_c) - _f(qs * rel_s)), _f(_f(qs * rel_c) + _f(qc * rel_s))
    ax, ay = _f(_f(_f(qc * px) - _f(qs * py)) + x), _f(_f(_f(qs * px) + _f(qc * py)) + y)
    wc, ws = _WALL_ROT
    half = _f(0.5 * size)
    wx = _f(0.5 * size * (_WALL_NORMALS[k, 3] + _WALL_NORMALS[k, 5]))  # the side's midpoint
    wy = _f(0.5 * size * (_WALL_NORMALS[k, 4] + _WALL_NORMALS[k, 6]))
    # the wall's transform in the sensor's frame
    oc, os_ = _f(_f(sc * wc) + _f(ss * ws)), _f(_f(sc * ws) - _f(ss * wc))
    ux, uy = _f(wx - ax), _f(wy - ay)
    ox, oy = _f(_f(sc * ux) + _f(ss * uy)), _f(_f(-ss * ux) + _f(sc * uy))
    # the edge's ends about its midpoint: along x for the south / north walls, y for west / east
    if k < 2:
        ex, ey = np.float32(0.0), half
    else:
        ex, ey = half, np.float32(0.0)
    x1, y1 = _f(_f(_f(oc * -ex) - _f(os_ * -ey)) + ox), _f(_f(_f(os_ * -ex) + _f(oc * -ey)) + oy)
    x2, y2 = _f(_f(_f(oc * ex) - _f(os_ * ey)) + ox), _f(_f(_f(os_ * ex) + _f(oc * ey)) + oy)
    ddy, ddx = _f(y2 - y1), _f(x2 - x1)
    if abs(ddy) < _WALL_EPS:  # along the axis
        if x2 < x1:
            x1, y1 = x2, y2
        return _hypot32(max(_f(y1 / g), x1), y1)
    if y2 < y1:
        x1, y1, x2, y2 = x2, y2, x1, y1
    if abs(ddx) < _WALL_EPS:  # square to it
        lo, hi = max(_f(x1 * -g), y1), min(_f(x2 * g), y2)
        if lo > 0.0:
            return _hypot32(x1, lo)
        if hi < 0.0:
            return _hypot32(x2, hi)
        return x1
    m = _f(ddy / ddx)
    c = _f(y1 - _f(m * x1))
    # the wall's points at lateral -g and +g (its ends where nearer), then the "perpendicular foot" from
    # the sensor's world position (as wall_original)
    lx = _f(_f(-g - c) / m)
    ly = _f(_f(m * lx) + c)
    rx = _f(_f(g - c) / m)
    ry = _f(_f(m * rx) + c)
    if y1 > ly:
        lx, ly = x1, y1
    if y2 < ry:
        rx, ry = x2, y2
    perpendicular = _f(np.float32(-1.0) / m)
    c_ = _f(ay + _f(_f(np.float32(1.0) / m) * ax))
    numerator, denominator = _f(m - perpendicular), _f(c_ - c)
    foot = _f(numerator / denominator) if denominator != 0.0 else math.copysign(np.inf, numerator)
    if foot > rx:
        return _hypot32(rx, ry)
    if foot < lx:
        return _hypot32(lx, ly)
    return _hypot32(foot, _f(_f(m * foot) + c))


@njit(cache=True, inline="always")
def _corner_clear(px, py, t1x, t1y, t2x, t2y, rad):
    """False when a circle of radius ``rad`` centred p (relative to a corner of the triangle) lies in the
    corner's region (behind both of its sides' directions t1, t2 from it) and misses the corner."""
    return not (px * t1x + py * t1y <= 0.0 and px * t2x + py * t2y <= 0.0 and px * px + py * py > rad * rad)


@njit(cache=True, inline="always")
def _circle_meets_triangle(ax, ay, dx, dy, e1x, e1y, e2x, e2y, rng, far, cx, cy, rad):
    """Whether the circle (c, rad) meets the triangle with apex a, axis d, edge rays e1 (left) and e2 and
    far corners a + rng e1, a + rng e2, given that its centre is within rad of each side's line: then it
    misses only from a corner's region."""
    vx, vy = cx - ax, cy - ay
    if vx * dx + vy * dy - rad > far:
        return False
    bx, by, ccx, ccy = rng * e1x, rng * e1y, rng * e2x, rng * e2y  # the far corners, from the apex
    return (
        _corner_clear(vx, vy, e1x, e1y, e2x, e2y, rad)
        and _corner_clear(vx - bx, vy - by, -e1x, -e1y, ccx - bx, ccy - by, rad)
        and _corner_clear(vx - ccx, vy - ccy, -e2x, -e2y, bx - ccx, by - ccy, rad)
    )


@njit(cache=True, inline="always")
def _square_meets_triangle(ax, ay, dx, dy, e1x, e1y, e2x, e2y, rng, far, cx, cy, c, s, half):
    """Whether the square (centre c, angle's cosine c and sine s, half side) meets the triangle of
    _circle_meets_triangle: no axis of the five (the triangle's sides' normals, the square's sides)
    separates them."""
    vx, vy = cx - ax, cy - ay
    # the triangle's sides: the left and right edge lines through the apex (inward normals), the far edge
    for nx, ny, offset in ((e1y, -e1x, 0.0), (-e2y, e2x, 0.0), (-dx, -dy, -far)):
        if nx * vx + ny * vy + half * (abs(nx * c + ny * s) + abs(ny * c - nx * s)) < offset:
            return False
    # the square's own axes: the triangle's corners (apex, far corners) projected, relative to the centre
    for ux, uy in ((c, s), (-s, c)):
        p0 = -(vx * ux + vy * uy)
        p1 = p0 + rng * (e1x * ux + e1y * uy)
        p2 = p0 + rng * (e2x * ux + e2y * uy)
        if min(p0, p1, p2) > half or max(p0, p1, p2) < -half:
            return False
    return True


@njit(cache=True, inline="always")
def _point_segment(px, py, ax, ay, bx, by):
    """Distance from point p to segment ab."""
    ex, ey = bx - ax, by - ay
    t = min(max(((px - ax) * ex + (py - ay) * ey) / max(ex * ex + ey * ey, _EPS), 0.0), 1.0)
    return math.hypot(px - ax - t * ex, py - ay - t * ey)


@njit(cache=True, inline="always")
def _triangle_gap(ax, ay, e1x, e1y, e2x, e2y, rng, k, size):
    """Distance between wall k's segment and the triangle with apex a and far corners a + rng e1, a + rng
    e2, given that they do not meet: the least of each corner's distance to the segment and each of the
    segment's ends' distances to the triangle's sides."""
    p1x, p1y = _WALL_NORMALS[k, 3] * size, _WALL_NORMALS[k, 4] * size
    p2x, p2y = _WALL_NORMALS[k, 5] * size, _WALL_NORMALS[k, 6] * size
    bx, by, cx, cy = ax + rng * e1x, ay + rng * e1y, ax + rng * e2x, ay + rng * e2y
    nx, ny, c = _WALL_NORMALS[k, 0], _WALL_NORMALS[k, 1], _WALL_NORMALS[k, 2] * size
    line = min(abs(c - nx * ax - ny * ay), abs(c - nx * bx - ny * by), abs(c - nx * cx - ny * cy))
    if line >= JBOX2D_SKIN:  # no corner near the wall's line (the triangle wholly on one side)
        return line
    gap = min(
        _point_segment(ax, ay, p1x, p1y, p2x, p2y), _point_segment(bx, by, p1x, p1y, p2x, p2y),
        _point_segment(cx, cy, p1x, p1y, p2x, p2y),
    )  # fmt: skip
    for px, py in ((p1x, p1y), (p2x, p2y)):
        gap = min(
            gap, _point_segment(px, py, ax, ay, bx, by), _point_segment(px, py, bx, by, cx, cy),
            _point_segment(px, py, cx, cy, ax, ay),
        )  # fmt: skip
    return gap


@njit(cache=True, inline="always")
def span32(d, rng, blind):
    """The span response as the original's UltrasonicSensor computes it: in float32, then 1.0 minus it
    in double."""
    d, blind = _f(d), _f(blind)
    if d <= blind:
        return 1.0
    return 1.0 - np.float64(_f(_f(d - blind) / _f(_f(rng) - blind)))


@njit(cache=True, inline="always")
def _wall(ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y, rng, far, wide, k, size, best):
    """Nearest point in the field of the arena's outside beyond wall k, a half-plane {p : n . p >= c}."""
    nx, ny, c = _WALL_NORMALS[k, 0], _WALL_NORMALS[k, 1], _WALL_NORMALS[k, 2] * size
    gap = c - (nx * ax + ny * ay)
    if gap <= 0.0:
        return 0.0
    if gap >= best:
        return best
    facing = nx * dx + ny * dy
    if facing >= cos_half and gap * facing <= far:
        return gap
    for ex, ey in ((e1x, e1y), (e2x, e2y)):
        along = nx * ex + ny * ey
        if along > _EPS and gap / along <= rng:
            best = min(best, gap / along)
    if far < np.inf:
        # Lateral positions t of the far edge's points f + t left beyond the wall: t (n . left) >= gap'.
        across, beyond = -nx * dy + ny * dx, gap - far * facing
        if abs(across) < _EPS:
            if beyond <= 0.0:
                best = min(best, far)
        elif across > 0.0:
            best = min(best, _far_hit(beyond / across, np.inf, far, wide))
        else:
            best = min(best, _far_hit(-np.inf, beyond / across, far, wide))
    return best


@njit(cache=True, inline="always")
def _within(x, y, rng):
    """``math.hypot(x, y) <= rng``, decided by the square unless within _SLACK of the range (libm's hypot
    is slow)."""
    square = x * x + y * y
    if rng > _SLACK and square < (rng - _SLACK) ** 2:
        return True
    if square > (rng + _SLACK) ** 2:
        return False
    return math.hypot(x, y) <= rng


@njit(cache=True, inline="always")
def _wall_in_field(ax, ay, dx, dy, n1x, n1y, n2x, n2y, rng, far, k, size):
    """Whether wall k, the segment along the arena's side (not the half-plane beyond it), meets the field:
    the segment clipped to the edge lines' inner sides (and the triangle's far edge) comes within range."""
    p1x, p1y = _WALL_NORMALS[k, 3] * size - ax, _WALL_NORMALS[k, 4] * size - ay
    ex, ey = _WALL_NORMALS[k, 5] * size - ax - p1x, _WALL_NORMALS[k, 6] * size - ay - p1y
    lo, hi = 0.0, 1.0  # the segment's points p1 + t e, relative to the apex
    for i in range(3):
        if i == 0:
            nx, ny, offset = n1x, n1y, 0.0
        elif i == 1:
            nx, ny, offset = n2x, n2y, 0.0
        elif far < np.inf:
            nx, ny, offset = -dx, -dy, -far
        else:
            break
        start, rate = nx * p1x + ny * p1y - offset, nx * ex + ny * ey  # inside: start + t rate >= 0
        if abs(rate) < _EPS:
            if start < 0.0:
                return False
        elif rate > 0.0:
            lo = max(lo, -start / rate)
        else:
            hi = min(hi, -start / rate)
    if lo > hi:
        return False
    t = min(max(-(p1x * ex + p1y * ey) / (ex * ex + ey * ey), lo), hi)
    return _within(p1x + t * ex, p1y + t * ey, rng)


@njit(cache=True, inline="always")
def _beyond_reach(ax, ay, dx, dy, e1x, e1y, e2x, e2y, cos_half, rng, k, size, margin=_SLACK):
    """Whether wall k's line lies beyond the field's farthest point towards it (so that the wall is not in
    the field), by more than _SLACK: the sector of the field's range and angle holds the field (a cone or
    the triangle in it) and reaches rng x (1 if the wall's normal is within the angle, else the larger of
    the normal's components along the edge rays) from the apex; ``margin``: by more than that."""
    nx, ny = _WALL_NORMALS[k, 0], _WALL_NORMALS[k, 1]
    gap = _WALL_NORMALS[k, 2] * size - (nx * ax + ny * ay)
    if nx * dx + ny * dy >= cos_half:
        return gap > rng + margin
    return gap > max(rng * max(nx * e1x + ny * e1y, nx * e2x + ny * e2y), 0.0) + margin


#: The four walls: outward normal (x, y), offset / arena size, and the wall's two ends / arena size.
_WALL_NORMALS = np.array(
    [
        [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0],
        [0.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0],
        [0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0],
    ]
)


def sensor_model(sensor: Sensor, sim: SimConfig) -> tuple[float, float, float, float, float, Response]:
    """(bearing, orientation, range, field of view, blind distance, response) of a sensor in a SimConfig."""
    s = sim.sensors
    if sensor.type is SensorType.IR:
        return (sensor.bearing, sensor.orientation, s.ir_range, s.ir_fov, 0.0, s.ir_response)
    return (
        sensor.bearing, sensor.orientation, s.ultrasonic_range, s.ultrasonic_fov, s.ultrasonic_blind,
        s.ultrasonic_response,
    )  # fmt: skip


def field_outline(bearing, orientation, reach, fov, sim: SimConfig) -> list[tuple[float, float]] | None:
    """The triangle's corners (apex, left, right) in the robot's frame, or None for a cone: for drawing."""
    if sim.sensors.sensor_field is not FieldShape.triangle:
        return None
    r, axis, half = sim.arena.robot_radius, bearing + orientation, fov / 2
    ax, ay = r * math.cos(bearing), r * math.sin(bearing)
    return [(ax, ay)] + [
        (ax + reach * math.cos(axis + a), ay + reach * math.sin(axis + a)) for a in (half, -half)
    ]


#: Columns of a cone table row: first the DIRECTIONS, the rim direction, axis and the two edge rays as
#: (x, y) unit vectors in the robot's frame (``_field`` reads them in this order), then the field's numbers;
#: last, for sim.sensors.jbox2d_rotation, the original's own: cos and sin of the float32 bearing, JBox2D's
#: table rotation of bearing + orientation (float32) and tan(half field of view) in float32 (its gradient).
DIRECTIONS = 8
#: The DIRECTIONS columns, and in the same order the rows of a field in the world (_field): its apex (in
#: the table, the rim direction it lies on), axis, and the two edge rays.
APEX_X, APEX_Y, AXIS_X, AXIS_Y, EDGE1_X, EDGE1_Y, EDGE2_X, EDGE2_Y = range(DIRECTIONS)
COS_HALF, RANGE, BLIND, RESPONSE, TAN_HALF = range(DIRECTIONS, DIRECTIONS + 5)
COS_B, SIN_B, REL_C, REL_S, GRADIENT = range(TAN_HALF + 1, TAN_HALF + 6)
CONE_COLUMNS = GRADIENT + 1


def cone_table(sensors) -> np.ndarray:
    """(S, CONE_COLUMNS) rows for sensors given as sensor_model tuples.

    Precomputed so that the kernel turns each field into the world frame with one rotation per robot
    instead of trigonometry per field.
    """
    table = np.zeros((len(sensors), CONE_COLUMNS))
    for i, (bearing, orientation, reach, fov, blind, response) in enumerate(sensors):
        axis, half = bearing + orientation, fov / 2
        table[i, :DIRECTIONS] = (
            math.cos(bearing), math.sin(bearing), math.cos(axis), math.sin(axis),
            math.cos(axis + half), math.sin(axis + half), math.cos(axis - half), math.sin(axis - half),
        )  # fmt: skip
        table[i, COS_HALF], table[i, RANGE], table[i, TAN_HALF] = math.cos(half), reach, math.tan(half)
        table[i, BLIND], table[i, RESPONSE] = blind, _RESPONSE_CODE[response]
        table[i, COS_B:] = jbox2d_columns(bearing, orientation, fov)
    return table


def jbox2d_columns(bearing, orientation, fov) -> tuple[float, ...]:
    """The original's sensor on its body in float32 (AgentSensor.createTransform): the bearing's cosine
    and sine, the table's rotation of bearing + orientation, and its fovGradient."""
    b, o, f = np.float32(bearing), np.float32(orientation), np.float32(fov)
    c, s = jbox2d_sincos(np.float32(b + o))
    gradient = np.float32(math.tan(float(np.float32(f / np.float32(2.0)))))
    return math.cos(float(b)), math.sin(float(b)), float(c), float(s), float(gradient)


@njit(cache=True, inline="always")
def _field(x, y, ch, sh, row, radius):
    """A field's apex, axis and edge directions in the world, for a robot at (x, y) whose heading has
    cosine ch and sine sh; ``row`` holds the DIRECTIONS columns of the sensor's cone_table row (a tuple)."""
    return (
        x + radius * (ch * row[APEX_X] - sh * row[APEX_Y]),
        y + radius * (sh * row[APEX_X] + ch * row[APEX_Y]),
        ch * row[AXIS_X] - sh * row[AXIS_Y], sh * row[AXIS_X] + ch * row[AXIS_Y],
        ch * row[EDGE1_X] - sh * row[EDGE1_Y], sh * row[EDGE1_X] + ch * row[EDGE1_Y],
        ch * row[EDGE2_X] - sh * row[EDGE2_Y], sh * row[EDGE2_X] + ch * row[EDGE2_Y],
    )  # fmt: skip


@njit(cache=True, inline="always")
def _exact(f, shape, k, robots, squares, cos_res, sin_res, half_sides, radius, bound):
    """Exact distance in field ``f`` (shape: cos(half field of view), range, far, wide) of object k (robot k,
    else resource k - R), or ``bound`` if not below."""
    ax, ay, dx, dy, e1x, e1y, e2x, e2y = f
    cos_half, rng, far, wide = shape
    n_robots = robots.shape[0]
    if k < n_robots:
        cx, cy = robots[k, X], robots[k, Y]
        return _circle(ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y, rng, far, wide, cx, cy, radius, bound)
    m = k - n_robots
    return _square(
        ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y, rng, far, wide,
        squares[m, X], squares[m, Y], cos_res[m], sin_res[m], half_sides[m], bound,
    )  # fmt: skip


@njit(cache=True, inline="always")
def _column(fields, s):
    """Field s of sense's columns as _field's tuple."""
    return (
        fields[APEX_X, s], fields[APEX_Y, s], fields[AXIS_X, s], fields[AXIS_Y, s],
        fields[EDGE1_X, s], fields[EDGE1_Y, s], fields[EDGE2_X, s], fields[EDGE2_Y, s],
    )  # fmt: skip


@njit(cache=True, inline="always")
def _field_shape(cones, w, s, triangle):
    """Field s of world w: cos and tan of half its field of view, its range, and (triangle) the far
    edge's axial distance and half width, inf and 0 for a cone."""
    cos_half, rng, tan_half = cones[w, s, COS_HALF], cones[w, s, RANGE], cones[w, s, TAN_HALF]
    if triangle:
        return cos_half, rng, tan_half, rng * cos_half, rng * tan_half * cos_half
    return cos_half, rng, tan_half, np.inf, 0.0


@njit(cache=True, inline="always")
def _wall_reading(
    w, s, k, cones, now_f, old_f, triangle, original_walls, stale, size, bound, jbox2d, pose, radius
):
    """Wall k's reading in field s of world w (sense's columns), or inf: with the original's rule or stale
    contacts when the wall is in the field at the contact poses, measured now (``jbox2d``: the original's
    rule from the robot's current ``pose`` in float32, see wall_jbox2d); else below ``bound``."""
    cos_half, rng, tan_half, far, wide = _field_shape(cones, w, s, triangle)
    ax, ay, dx, dy = old_f[APEX_X, s], old_f[APEX_Y, s], old_f[AXIS_X, s], old_f[AXIS_Y, s]
    e1x, e1y, e2x, e2y = old_f[EDGE1_X, s], old_f[EDGE1_Y, s], old_f[EDGE2_X, s], old_f[EDGE2_Y, s]
    if not (original_walls or stale):
        if _beyond_reach(ax, ay, dx, dy, e1x, e1y, e2x, e2y, cos_half, rng, k, size):
            return np.inf  # no point of the field is beyond the wall
        d = _wall(ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y, rng, far, wide, k, size, bound)
        return d if d < bound else np.inf
    # Which walls are in the field is decided for the walls themselves, the arena's sides, as the
    # original's fixtures are; then each is measured now. A wall whose line is beyond the range from the
    # apex is not (the field lies within the range).
    nx, ny, offset = _WALL_NORMALS[k, 0], _WALL_NORMALS[k, 1], _WALL_NORMALS[k, 2]
    if original_walls and jbox2d and triangle:
        # JBox2D's contact: the triangle and the wall (each with its 1 cm skin) within 2 cm
        if abs(offset * size - nx * ax - ny * ay) > rng * (1.0 + 1e-9) + JBOX2D_SKIN:
            return np.inf
        if _beyond_reach(ax, ay, dx, dy, e1x, e1y, e2x, e2y, cos_half, rng, k, size, JBOX2D_SKIN):
            return np.inf
        if not _wall_in_field(ax, ay, dx, dy, e1y, -e1x, -e2y, e2x, rng, far, k, size):
            if _triangle_gap(ax, ay, e1x, e1y, e2x, e2y, rng, k, size) >= JBOX2D_SKIN:
                return np.inf
        return wall_jbox2d(
            pose[0], pose[1], pose[2], pose[3], cones[w, s, COS_B], cones[w, s, SIN_B], cones[w, s, REL_C],
            cones[w, s, REL_S], cones[w, s, GRADIENT], radius, k, size,
        )  # fmt: skip
    if abs(offset * size - nx * ax - ny * ay) > rng * (1.0 + 1e-9):
        return np.inf
    if _beyond_reach(ax, ay, dx, dy, e1x, e1y, e2x, e2y, cos_half, rng, k, size):
        return np.inf
    if not _wall_in_field(ax, ay, dx, dy, e1y, -e1x, -e2y, e2x, rng, far, k, size):
        return np.inf
    nax, nay, ndx, ndy = now_f[APEX_X, s], now_f[APEX_Y, s], now_f[AXIS_X, s], now_f[AXIS_Y, s]
    if original_walls:
        return wall_original(nax, nay, ndx, ndy, tan_half, k, size)
    limit = rng * (1.0 + 1e-12)
    ne1x, ne1y, ne2x, ne2y = now_f[EDGE1_X, s], now_f[EDGE1_Y, s], now_f[EDGE2_X, s], now_f[EDGE2_Y, s]
    d = _wall(nax, nay, ndx, ndy, cos_half, ne1x, ne1y, ne2x, ne2y, rng, far, wide, k, size, limit)
    return d if d < limit else np.inf


@njit(cache=True, inline="always")
def _area_gaps(x, y, ch, sh, offset, arena, depth):
    """How far the bottom sensor's point, ``offset`` ahead of (x, y), is outside the target area (x, y)."""
    px, py = x + offset * ch, y + offset * sh
    return max(-px, px - arena, 0.0), max(-py, py - depth, 0.0)


class SenseSettings(NamedTuple):
    """What ``sense`` reads of a batch's configs, fixed for the batch's life: the arena, the fields' shape,
    each kind of object's rule and the bottom sensor."""

    radius: float  # the robots' radius
    arena: float  # the arena's side
    target_depth: float
    triangle: bool  # fields are the original's triangles, else cones
    ray_resources: bool  # resources read by the original's three rays, else exactly
    original_robots: bool  # robots read by the original's circle rule, else exactly
    original_walls: bool  # walls read by the original's line rule, else exactly
    stale: bool  # what is in a field is decided at the contact poses, else at the current ones
    bottom_offset: float
    bottom_gamma: bool  # the bottom sensor reads the Gamma curve, else a step
    bottom_radius: float
    bottom_height: float
    jbox2d: bool  # walls read by the original's rule in float32 with JBox2D's rotations (original_walls only)


class SenseArrays(NamedTuple):
    """The arrays ``sense`` reads and writes, each a batch's own, written in place."""

    robots: np.ndarray  # (W, R, >=3) x, y, heading
    squares: np.ndarray  # (W, M, >=3) resource x, y, angle
    contact_robots: np.ndarray  # (W, R, >=3) the poses that decide what is in a field: the robots' or earlier
    contact_squares: np.ndarray  # (W, M, >=3)
    half_sides: np.ndarray  # (M,)
    cones: np.ndarray  # (W, S, CONE_COLUMNS) each world's morphology, see cone_table
    n_sensors: np.ndarray  # (W,)
    done: np.ndarray  # (W,) bool: finished worlds are not read
    out: np.ndarray  # (W, R, >= 1 + S) float32


@njit(cache=True)
def sense(settings, arrays):
    """Fill ``arrays.out`` with every unfinished world's observations: column 0 the bottom sensor, then the
    fields. ``settings`` is a SenseSettings, ``arrays`` a SenseArrays.

    An object counts when it is in a field at the contact poses (its exact distance there below the
    range); its distance is then measured at the current poses, exactly or by the original's rule. When
    both are the same and every object is read exactly, the nearest distance so far bounds the search.
    """
    c, a = settings, arrays
    radius, arena, target_depth, triangle, stale = c.radius, c.arena, c.target_depth, c.triangle, c.stale
    ray_resources, original_robots, original_walls = c.ray_resources, c.original_robots, c.original_walls
    bottom_offset, bottom_gamma = c.bottom_offset, c.bottom_gamma
    robots, squares, half_sides, cones, n_sensors = a.robots, a.squares, a.half_sides, a.cones, a.n_sensors
    contact_robots, contact_squares, done, out = a.contact_robots, a.contact_squares, a.done, a.out
    n_worlds, n_robots = robots.shape[0], robots.shape[1]
    n_res, n_objects = squares.shape[1], robots.shape[1] + squares.shape[1]
    prune = not (ray_resources or original_robots or original_walls or stale)
    jbox2d = c.jbox2d and original_walls  # the switch is the wall rule's (and so the ultrasonic curve's)
    skin = JBOX2D_SKIN if jbox2d and triangle else 0.0
    # Whether an object that is measured afterwards (by the original's rule, or now) enters a triangle by
    # the intersection test alone
    meets_only = triangle and not prune
    # This robot's neighbours at the contact poses (other robots, then resources as index n_robots + m),
    # sorted by a lower bound on their distance from any point of its rim: a field stops at the first one
    # beyond its bound. Their centres and sizes are copied next to it.
    near = np.empty(n_objects, dtype=np.int64)
    near_bound, near_x, near_y = np.empty(n_objects), np.empty(n_objects), np.empty(n_objects)
    near_size = np.empty(n_objects)
    # Every object's centre and size at the contact poses and the squared distance within which a field
    # may reach it, copied once per world into contiguous arrays for the robots' neighbour scans.
    all_x, all_y, all_size, all_reach = (
        np.empty(n_objects),
        np.empty(n_objects),
        np.empty(n_objects),
        np.empty(n_objects),
    )
    cos_res, sin_res = np.empty(n_res), np.empty(n_res)
    cos_old, sin_old = (np.empty(n_res), np.empty(n_res)) if stale else (cos_res, sin_res)
    bounds = half_sides * math.sqrt(2.0)
    # This robot's fields (see _field), one column per sensor: at the current poses, at the contact poses
    # and the inward normals of the latter's edge lines (an object wholly outside either is not seen). An
    # object is in a field when its exact distance there is below the field's bound: the range, or, when
    # pruning, the nearest distance so far (the reading is the minimum). Each neighbour is tested against
    # every field at once (hit), in the order each field's own scan would take.
    n_columns = cones.shape[1]
    now_f = np.empty((8, n_columns))
    old_f = np.empty((8, n_columns)) if stale else now_f
    normals = np.empty((4, n_columns))
    bound, nearest, limit = np.empty(n_columns), np.empty(n_columns), np.empty(n_columns)
    # The axial distance beyond which a triangle holds nothing (its far edge, _SLACK covering rounding), and
    # the least of it and the bound: an object whose every point is farther along the axis is not seen.
    axial, ahead = np.full(n_columns, np.inf), np.empty(n_columns)
    hit = np.empty(n_columns, dtype=np.bool_)
    for w in range(n_worlds):
        if done[w]:
            continue
        now_r, now_s, old_r, old_s = robots[w], squares[w], contact_robots[w], contact_squares[w]
        n_fields = n_sensors[w]
        for m in range(n_res):
            cos_res[m], sin_res[m] = math.cos(now_s[m, ANGLE]), math.sin(now_s[m, ANGLE])
            if stale:
                cos_old[m], sin_old[m] = math.cos(old_s[m, ANGLE]), math.sin(old_s[m, ANGLE])
        reach = 0.0
        for s in range(n_fields):
            reach = max(reach, cones[w, s, RANGE])
        for k in range(n_objects):
            if k < n_robots:
                all_x[k], all_y[k], all_size[k] = old_r[k, X], old_r[k, Y], radius
            else:
                m = k - n_robots
                all_x[k], all_y[k], all_size[k] = old_s[m, X], old_s[m, Y], bounds[m]
            all_reach[k] = (reach + radius + all_size[k]) ** 2
        for r in range(n_robots):
            x, y, h = now_r[r, X], now_r[r, Y], now_r[r, ANGLE]
            ch, sh = math.cos(h), math.sin(h)
            if stale:
                ox, oy = old_r[r, X], old_r[r, Y]
                och, osh = math.cos(old_r[r, ANGLE]), math.sin(old_r[r, ANGLE])
            else:  # the same poses
                ox, oy, och, osh = x, y, ch, sh
            if not bottom_gamma:
                out[w, r, 0] = 1.0 if y + bottom_offset * sh <= target_depth else 0.0
            else:
                # The area is in the bottom sensor's field when within its radius at the contact pose; the
                # reading is taken at the current one.
                gx, gy = _area_gaps(ox, oy, och, osh, bottom_offset, arena, target_depth)
                touching = gx * gx + gy * gy <= c.bottom_radius * c.bottom_radius
                gx, gy = _area_gaps(x, y, ch, sh, bottom_offset, arena, target_depth)
                out[w, r, 0] = gamma_curve((gx if gx > 0.0 else gy) + c.bottom_height) if touching else 0.0
            n_near = 0
            for k in range(n_objects):
                cx, cy, size = all_x[k], all_y[k], all_size[k]
                vx, vy = cx - ox, cy - oy
                if vx * vx + vy * vy >= all_reach[k] or k == r:
                    continue
                lower = math.sqrt(vx * vx + vy * vy) - size - radius
                i = n_near
                # insertion sort (a handful of neighbours), for the pruning alone: without it every
                # neighbour is read and the minimum does not depend on the order
                while prune and i > 0 and near_bound[i - 1] > lower:
                    near[i], near_bound[i] = near[i - 1], near_bound[i - 1]
                    near_x[i], near_y[i], near_size[i] = near_x[i - 1], near_y[i - 1], near_size[i - 1]
                    i -= 1
                near[i], near_bound[i], near_x[i], near_y[i], near_size[i] = k, lower, cx, cy, size
                n_near += 1
            for s in range(n_fields):
                row = (
                    cones[w, s, APEX_X], cones[w, s, APEX_Y], cones[w, s, AXIS_X], cones[w, s, AXIS_Y],
                    cones[w, s, EDGE1_X], cones[w, s, EDGE1_Y], cones[w, s, EDGE2_X], cones[w, s, EDGE2_Y],
                )  # fmt: skip
                f = _field(x, y, ch, sh, row, radius)
                for j in range(8):
                    now_f[j, s] = f[j]
                if stale:
                    f = _field(ox, oy, och, osh, row, radius)
                    for j in range(8):
                        old_f[j, s] = f[j]
                normals[0, s], normals[1, s] = old_f[EDGE1_Y, s], -old_f[EDGE1_X, s]
                normals[2, s], normals[3, s] = -old_f[EDGE2_Y, s], old_f[EDGE2_X, s]
                limit[s] = cones[w, s, RANGE] * (1.0 + 1e-12)
                if triangle:
                    axial[s] = cones[w, s, RANGE] * cones[w, s, COS_HALF] + _SLACK
                bound[s], nearest[s] = limit[s], np.inf
                ahead[s] = min(limit[s], axial[s])
            turned, qc, qs = False, np.float32(1.0), np.float32(0.0)
            for k in range(4):
                # The apex is within the radius of the centre: a wall this far beyond a field's reach or
                # bound is skipped by the field's tests (_SLACK covers rounding), here for every field.
                gap = _WALL_NORMALS[k, 2] * arena - (_WALL_NORMALS[k, 0] * ox + _WALL_NORMALS[k, 1] * oy)
                gap = (abs(gap) if original_walls or stale else gap) - radius - skin
                if gap > reach * (1.0 + 1e-9) + _SLACK:
                    continue
                if jbox2d and not turned:  # JBox2D's rotation of the body, once a wall is within reach
                    qc, qs = lut_rot(_f(h))
                    turned = True
                for s in range(n_fields):
                    if original_walls or stale:
                        if gap > cones[w, s, RANGE] * (1.0 + 1e-9) + _SLACK:
                            continue
                    elif gap - _SLACK >= bound[s]:
                        continue
                    d = _wall_reading(
                        w, s, k, cones, now_f, old_f, triangle, original_walls, stale, arena, bound[s],
                        jbox2d, (x, y, qc, qs), radius,
                    )  # fmt: skip
                    if d < nearest[s]:
                        nearest[s] = d
                        if prune:
                            bound[s], ahead[s] = d, min(d, axial[s])
            for i in range(n_near):
                lower, cx, cy, size = near_bound[i], near_x[i], near_y[i], near_size[i]
                found = False
                for s in range(n_fields):  # every field's first tests at once, without branches
                    vx, vy, b = cx - old_f[APEX_X, s], cy - old_f[APEX_Y, s], bound[s]
                    hit[s] = not (
                        (lower >= b)
                        | (vx * old_f[AXIS_X, s] + vy * old_f[AXIS_Y, s] - size >= ahead[s])
                        | (vx * normals[0, s] + vy * normals[1, s] < -size)
                        | (vx * normals[2, s] + vy * normals[3, s] < -size)
                    )
                    found |= hit[s]
                if not found:
                    continue
                k = near[i]
                for s in range(n_fields):
                    if not hit[s]:
                        continue
                    cos_half, rng, tan_half, far, wide = _field_shape(cones, w, s, triangle)
                    shape = (cos_half, rng, far, wide)
                    if meets_only and (stale or (original_robots if k < n_robots else ray_resources)):
                        # Only whether it is in the field counts (it is measured below): it is when it
                        # meets the triangle, all of which is within the range. Exact geometry like
                        # _exact's, by other arithmetic: the two may decide otherwise by rounding alone,
                        # for an object within ~1e-12 m of the field's boundary (issue 21 allows 1e-6).
                        oax, oay, odx, ody, oe1x, oe1y, oe2x, oe2y = _column(old_f, s)
                        if k < n_robots:
                            if not _circle_meets_triangle(
                                oax, oay, odx, ody, oe1x, oe1y, oe2x, oe2y, rng, far, cx, cy, radius
                            ):
                                continue
                        elif not _square_meets_triangle(
                            oax, oay, odx, ody, oe1x, oe1y, oe2x, oe2y, rng, far, cx, cy,
                            cos_old[k - n_robots], sin_old[k - n_robots], half_sides[k - n_robots],
                        ):  # fmt: skip
                            continue
                    else:
                        d = _exact(
                            _column(old_f, s), shape, k, old_r, old_s, cos_old, sin_old, half_sides, radius,
                            bound[s],
                        )  # fmt: skip
                        if d >= bound[s]:
                            continue
                    nax, nay, ndx, ndy, ne1x, ne1y, ne2x, ne2y = _column(now_f, s)
                    if k < n_robots and original_robots:
                        d = _circle_original(nax, nay, ndx, ndy, tan_half, now_r[k, X], now_r[k, Y], radius)
                    elif k >= n_robots and ray_resources:
                        m = k - n_robots
                        d = _rays_square(
                            nax, nay, ndx, ndy, cos_half, ne1x, ne1y, ne2x, ne2y,
                            rng, now_s[m, X], now_s[m, Y], cos_res[m], sin_res[m], half_sides[m],
                        )  # fmt: skip
                    elif stale:
                        d = _exact(
                            _column(now_f, s), shape, k, now_r, now_s, cos_res, sin_res, half_sides, radius,
                            limit[s],
                        )  # fmt: skip
                        if d >= limit[s]:
                            continue  # it has left the field
                    nearest[s] = min(nearest[s], d)
                    if prune:
                        bound[s], ahead[s] = d, min(d, axial[s])
            for s in range(n_fields):
                rng, blind, code = cones[w, s, RANGE], cones[w, s, BLIND], cones[w, s, RESPONSE]
                if nearest[s] == np.inf:
                    out[w, r, 1 + s] = 0.0
                elif jbox2d and code == 1.0:
                    out[w, r, 1 + s] = span32(nearest[s], rng, blind)
                else:
                    out[w, r, 1 + s] = _response(code, nearest[s], rng, blind)
            for s in range(1 + n_fields, out.shape[2]):
                out[w, r, s] = 0.0
