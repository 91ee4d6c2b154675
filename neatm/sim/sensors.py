"""Compiled geometry over all robots of all worlds: exact cone sensors and the pickup field.

A sensor is a cone with its apex on the robot's rim (table 4: bearing, orientation, range, field of view).
It reads the nearest point of any object (other robots, resources, walls) inside the cone. For a convex
object and a convex cone (field of view <= pi) that point is either the object's own nearest point to
the apex, when it lies in the cone, or the first hit along one of the cone's two edge rays; so the reading
is exact, with no sampled rays. The reading is ``1 - d / range`` (1 touching, 0 at or beyond range or
nothing seen); a sensor with a blind distance reports anything nearer as if at that distance (the
ultrasonic sensor detects objects below 20 cm but cannot tell their distance, section 4.1.4).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .config import SimConfig
from .morphology import Sensor, SensorType

_EPS = 1e-12


@njit(cache=True, inline="always")
def _in_cone(vx, vy, dx, dy, cos_half):
    """Whether vector v from the apex lies in the cone of axis d and half-angle acos(cos_half)."""
    return vx * dx + vy * dy >= cos_half * math.sqrt(vx * vx + vy * vy) - 1e-12


@njit(cache=True, inline="always")
def _ray_circle(ax, ay, ex, ey, cx, cy, rad):
    """Distance along the ray (a, e) to the circle (c, rad), inf if missed; a lies outside the circle."""
    vx, vy = cx - ax, cy - ay
    tp = vx * ex + vy * ey
    if tp <= 0.0:
        return np.inf
    disc = rad * rad - (vx * vx + vy * vy - tp * tp)
    if disc < 0.0:
        return np.inf
    return tp - math.sqrt(disc)


@njit(cache=True, inline="always")
def _circle(ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y, cx, cy, rad, best):
    vx, vy = cx - ax, cy - ay
    dist = math.sqrt(vx * vx + vy * vy)
    if dist - rad >= best:
        return best
    if dist <= rad:
        return 0.0
    if _in_cone(vx, vy, dx, dy, cos_half):
        return dist - rad
    return min(best, _ray_circle(ax, ay, e1x, e1y, cx, cy, rad), _ray_circle(ax, ay, e2x, e2y, cx, cy, rad))


@njit(cache=True, inline="always")
def _ray_box(px, py, ex, ey, half):
    """Distance along the ray (p, e) to the box [-half, half]^2 (slab test, local frame), inf if missed."""
    t_in, t_out = 0.0, np.inf
    for p, e in ((px, ex), (py, ey)):
        if abs(e) < _EPS:
            if abs(p) > half:
                return np.inf
            continue
        t1, t2 = (-half - p) / e, (half - p) / e
        t_in = max(t_in, min(t1, t2))
        t_out = min(t_out, max(t1, t2))
    return t_in if t_in <= t_out else np.inf


@njit(cache=True, inline="always")
def _square(ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y, cx, cy, c, s, half, best):
    """Nearest point of a square (centre c, angle with cosine c and sine s, half side) in the cone."""
    # The apex in the square's frame, where the square is the box [-half, half]^2.
    rx, ry = ax - cx, ay - cy
    px, py = c * rx + s * ry, -s * rx + c * ry
    qx, qy = min(max(px, -half), half) - px, min(max(py, -half), half) - py
    dist = math.sqrt(qx * qx + qy * qy)
    if dist == 0.0:
        return 0.0  # the apex is inside
    if dist >= best:
        return best
    if _in_cone(c * qx - s * qy, s * qx + c * qy, dx, dy, cos_half):
        return dist
    t1 = _ray_box(px, py, c * e1x + s * e1y, -s * e1x + c * e1y, half)
    t2 = _ray_box(px, py, c * e2x + s * e2y, -s * e2x + c * e2y, half)
    return min(best, t1, t2)


@njit(cache=True, inline="always")
def _walls(ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y, size, best):
    """The arena's outside as four half-planes {p : n . p >= c}."""
    for k in range(4):
        if k == 0:
            nx, ny, c = -1.0, 0.0, 0.0
        elif k == 1:
            nx, ny, c = 1.0, 0.0, size
        elif k == 2:
            nx, ny, c = 0.0, -1.0, 0.0
        else:
            nx, ny, c = 0.0, 1.0, size
        gap = c - (nx * ax + ny * ay)
        if gap <= 0.0:
            return 0.0
        if gap >= best:
            continue
        if nx * dx + ny * dy >= cos_half:
            best = gap
            continue
        for ex, ey in ((e1x, e1y), (e2x, e2y)):
            along = nx * ex + ny * ey
            if along > _EPS:
                best = min(best, gap / along)
    return best


def sensor_model(sensor: Sensor, sim: SimConfig) -> tuple[float, float, float, float, float]:
    """(bearing, orientation, range, field of view, blind distance) of a sensor under a SimConfig."""
    if sensor.type is SensorType.IR:
        return sensor.bearing, sensor.orientation, sim.ir_range, sim.ir_fov, 0.0
    return sensor.bearing, sensor.orientation, sim.ultrasonic_range, sim.ultrasonic_fov, sim.ultrasonic_blind


#: Columns of a cone table row: rim direction, axis, the two edge rays (unit vectors in the robot's frame),
#: cos(half field of view), range, blind distance.
CONE_COLUMNS = 11


def cone_table(sensors) -> np.ndarray:
    """(S, CONE_COLUMNS) rows for sensors given as (bearing, orientation, range, fov, blind) tuples.

    Precomputed so that the kernel turns each cone into the world frame with one rotation per robot
    instead of trigonometry per cone.
    """
    table = np.zeros((len(sensors), CONE_COLUMNS))
    for i, (bearing, orientation, reach, fov, blind) in enumerate(sensors):
        axis, half = bearing + orientation, fov / 2
        table[i] = (
            math.cos(bearing), math.sin(bearing), math.cos(axis), math.sin(axis),
            math.cos(axis + half), math.sin(axis + half), math.cos(axis - half), math.sin(axis - half),
            math.cos(half), reach, blind,
        )  # fmt: skip
    return table


@njit(cache=True)
def sense(
    robots,  # (W, R, >=3) x, y, heading
    squares,  # (W, M, >=3) resource x, y, angle
    half_sides,  # (M,)
    cones,  # (W, S, CONE_COLUMNS) each world's morphology, see cone_table
    n_sensors,  # (W,)
    radius,
    arena,
    target_depth,
    active,  # (W,) bool
    out,  # (W, R, >= 1 + S) float32
):
    """Fill ``out`` with every active world's observations: column 0 the bottom sensor, then the cones."""
    n_worlds, n_robots = robots.shape[0], robots.shape[1]
    n_res = squares.shape[1]
    # This robot's neighbours (other robots, then resources as index n_robots + m), sorted by a lower
    # bound on their distance from any point of its rim: a cone stops at the first one beyond its best.
    near = np.empty(n_robots + n_res, dtype=np.int64)
    near_bound = np.empty(n_robots + n_res)
    cos_res, sin_res = np.empty(n_res), np.empty(n_res)
    bounds = half_sides * math.sqrt(2.0)
    for w in range(n_worlds):
        if not active[w]:
            continue
        for m in range(n_res):
            cos_res[m], sin_res[m] = math.cos(squares[w, m, 2]), math.sin(squares[w, m, 2])
        reach = 0.0
        for s in range(n_sensors[w]):
            reach = max(reach, cones[w, s, 9])
        for r in range(n_robots):
            x, y, h = robots[w, r, 0], robots[w, r, 1], robots[w, r, 2]
            ch, sh = math.cos(h), math.sin(h)
            out[w, r, 0] = 1.0 if y <= target_depth else 0.0
            n_near = 0
            for k in range(n_robots + n_res):
                if k < n_robots:
                    if k == r:
                        continue
                    vx, vy, size = robots[w, k, 0] - x, robots[w, k, 1] - y, radius
                else:
                    vx, vy, size = (
                        squares[w, k - n_robots, 0] - x,
                        squares[w, k - n_robots, 1] - y,
                        bounds[k - n_robots],
                    )
                if vx * vx + vy * vy >= (reach + radius + size) ** 2:
                    continue
                lower = math.sqrt(vx * vx + vy * vy) - size - radius
                i = n_near
                while i > 0 and near_bound[i - 1] > lower:  # insertion sort: a handful of neighbours
                    near[i], near_bound[i] = near[i - 1], near_bound[i - 1]
                    i -= 1
                near[i], near_bound[i] = k, lower
                n_near += 1
            for s in range(n_sensors[w]):
                bx, by = cones[w, s, 0], cones[w, s, 1]
                ax, ay = x + radius * (ch * bx - sh * by), y + radius * (sh * bx + ch * by)
                lx, ly = cones[w, s, 2], cones[w, s, 3]
                dx, dy = ch * lx - sh * ly, sh * lx + ch * ly
                lx, ly = cones[w, s, 4], cones[w, s, 5]
                e1x, e1y = ch * lx - sh * ly, sh * lx + ch * ly
                lx, ly = cones[w, s, 6], cones[w, s, 7]
                e2x, e2y = ch * lx - sh * ly, sh * lx + ch * ly
                cos_half, rng, blind = cones[w, s, 8], cones[w, s, 9], cones[w, s, 10]
                # Inward normals of the two edge lines: an object wholly outside either is not seen.
                n1x, n1y, n2x, n2y = e1y, -e1x, -e2y, e2x
                best = _walls(ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y, arena, rng)
                for i in range(n_near):
                    if near_bound[i] >= best:
                        break
                    k = near[i]
                    if k < n_robots:
                        cx, cy, size = robots[w, k, 0], robots[w, k, 1], radius
                    else:
                        m = k - n_robots
                        cx, cy, size = squares[w, m, 0], squares[w, m, 1], bounds[m]
                    vx, vy = cx - ax, cy - ay
                    if (
                        vx * dx + vy * dy - size >= best
                        or vx * n1x + vy * n1y < -size
                        or vx * n2x + vy * n2y < -size
                    ):
                        continue
                    if k < n_robots:
                        best = _circle(ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y, cx, cy, radius, best)
                    else:
                        best = _square(
                            ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y,
                            cx, cy, cos_res[m], sin_res[m], half_sides[m], best,
                        )  # fmt: skip
                if best < rng:
                    out[w, r, 1 + s] = 1.0 - max(best, blind) / rng
                else:
                    out[w, r, 1 + s] = 0.0
            for s in range(1 + n_sensors[w], out.shape[2]):
                out[w, r, s] = 0.0


@njit(cache=True)
def pickups(
    robots,  # (W, R, >=3)
    centers,  # (W, M, >=3) resource poses
    half_sides,  # (M,)
    attached,  # (W, R) resource index or -1
    available,  # (W, M) bool: may be picked up
    active,  # (W,) bool
    radius,
    depth,
    width,
    alignment,
    out,  # (W, R) int: resource to attach, or -1
):
    """For each free robot, the nearest available resource in its pickup field that it is aligned with.

    The field is a ``depth`` x ``width`` rectangle just in front of the rim (section 4.1.5); overlap is
    tested exactly (separating axes). Aligned: the heading is within ``alignment`` of a face's normal.
    """
    quarter = math.pi / 2
    field_bound = math.sqrt(depth * depth + width * width) / 2
    for w in range(robots.shape[0]):
        for r in range(robots.shape[1]):
            out[w, r] = -1
            if not active[w] or attached[w, r] >= 0:
                continue
            x, y, h = robots[w, r, 0], robots[w, r, 1], robots[w, r, 2]
            ux, uy = math.cos(h), math.sin(h)
            fx = x + (radius + depth / 2) * ux
            fy = y + (radius + depth / 2) * uy
            nearest = np.inf
            for m in range(centers.shape[1]):
                hs = half_sides[m]
                dx, dy = centers[w, m, 0] - fx, centers[w, m, 1] - fy
                if not available[w, m] or dx * dx + dy * dy > (hs * 1.4143 + field_bound) ** 2:
                    continue
                theta = centers[w, m, 2]
                skew = (h - theta + quarter / 2) % quarter - quarter / 2
                if abs(skew) > alignment:
                    continue
                c, s = math.cos(theta), math.sin(theta)
                overlap = True
                for axx, axy in ((ux, uy), (-uy, ux), (c, s), (-s, c)):
                    rect = depth / 2 * abs(axx * ux + axy * uy) + width / 2 * abs(-axx * uy + axy * ux)
                    square = hs * (abs(axx * c + axy * s) + abs(-axx * s + axy * c))
                    if abs(dx * axx + dy * axy) > rect + square:
                        overlap = False
                        break
                if overlap:
                    d = (centers[w, m, 0] - x) ** 2 + (centers[w, m, 1] - y) ** 2
                    if d < nearest:
                        nearest = d
                        out[w, r] = m
