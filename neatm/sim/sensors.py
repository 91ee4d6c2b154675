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
def _ray_polygon(ax, ay, ex, ey, verts):
    """Distance along the ray (a, e) to the first edge of a polygon, inf if missed."""
    best = np.inf
    n = verts.shape[0]
    for i in range(n):
        p0x, p0y = verts[i, 0], verts[i, 1]
        sx, sy = verts[(i + 1) % n, 0] - p0x, verts[(i + 1) % n, 1] - p0y
        denom = ex * sy - ey * sx
        if abs(denom) < _EPS:
            continue
        qx, qy = p0x - ax, p0y - ay
        t = (qx * sy - qy * sx) / denom
        u = (qx * ey - qy * ex) / denom
        if t >= 0.0 and -1e-12 <= u <= 1.0 + 1e-12 and t < best:
            best = t
    return best


@njit(cache=True, inline="always")
def _polygon(ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y, verts, cx, cy, bound, best):
    """Nearest point of a convex counter-clockwise polygon in the cone; ``bound`` its circumradius."""
    if math.hypot(cx - ax, cy - ay) - bound >= best:
        return best
    n = verts.shape[0]
    inside = True
    near = np.inf
    nx = ny = 0.0
    for i in range(n):
        p0x, p0y = verts[i, 0], verts[i, 1]
        sx, sy = verts[(i + 1) % n, 0] - p0x, verts[(i + 1) % n, 1] - p0y
        qx, qy = ax - p0x, ay - p0y
        if sx * qy - sy * qx < 0.0:
            inside = False
        u = min(max((qx * sx + qy * sy) / (sx * sx + sy * sy), 0.0), 1.0)
        px, py = p0x + u * sx - ax, p0y + u * sy - ay
        d = math.sqrt(px * px + py * py)
        if d < near:
            near, nx, ny = d, px, py
    if inside:
        return 0.0
    if near >= best:
        return best
    if _in_cone(nx, ny, dx, dy, cos_half):
        return near
    return min(best, _ray_polygon(ax, ay, e1x, e1y, verts), _ray_polygon(ax, ay, e2x, e2y, verts))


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


@njit(cache=True)
def square_vertices(resources, half_sides, out):
    """Counter-clockwise corners (W, M, 4, 2) of square resources with poses (W, M, >=3)."""
    for w in range(resources.shape[0]):
        for m in range(resources.shape[1]):
            x, y, a = resources[w, m, 0], resources[w, m, 1], resources[w, m, 2]
            c, s = math.cos(a), math.sin(a)
            h = half_sides[m]
            for k in range(4):
                lx = h if (k == 1 or k == 2) else -h
                ly = h if k >= 2 else -h
                out[w, m, k, 0] = x + c * lx - s * ly
                out[w, m, k, 1] = y + s * lx + c * ly


@njit(cache=True)
def sense(
    robots,  # (W, R, >=3) x, y, heading
    verts,  # (W, M, 4, 2) resource corners
    centers,  # (W, M, >=2) resource centres
    bounds,  # (M,) resource circumradii
    bearing,  # (W, S) per world's morphology
    orientation,
    ranges,
    half_fov,
    blind,
    n_sensors,  # (W,)
    radius,
    arena,
    target_depth,
    active,  # (W,) bool
    out,  # (W, R, >= 1 + S) float32
):
    """Fill ``out`` with every active world's observations: column 0 the bottom sensor, then the cones."""
    n_worlds, n_robots = robots.shape[0], robots.shape[1]
    n_res = verts.shape[1]
    near_robots = np.empty(n_robots, dtype=np.int64)
    near_res = np.empty(n_res, dtype=np.int64)
    for w in range(n_worlds):
        if not active[w]:
            continue
        reach = radius
        for s in range(n_sensors[w]):
            reach = max(reach, radius + ranges[w, s])
        for r in range(n_robots):
            x, y, h = robots[w, r, 0], robots[w, r, 1], robots[w, r, 2]
            out[w, r, 0] = 1.0 if y <= target_depth else 0.0
            # Objects within reach of any of this robot's sensors: the cones only look at these.
            n_near_robots = 0
            for q in range(n_robots):
                vx, vy = robots[w, q, 0] - x, robots[w, q, 1] - y
                if q != r and vx * vx + vy * vy < (reach + radius) ** 2:
                    near_robots[n_near_robots] = q
                    n_near_robots += 1
            n_near_res = 0
            for m in range(n_res):
                vx, vy = centers[w, m, 0] - x, centers[w, m, 1] - y
                if vx * vx + vy * vy < (reach + bounds[m]) ** 2:
                    near_res[n_near_res] = m
                    n_near_res += 1
            for s in range(n_sensors[w]):
                a = h + bearing[w, s]
                ax, ay = x + radius * math.cos(a), y + radius * math.sin(a)
                phi = a + orientation[w, s]
                half = half_fov[w, s]
                dx, dy = math.cos(phi), math.sin(phi)
                e1x, e1y = math.cos(phi + half), math.sin(phi + half)
                e2x, e2y = math.cos(phi - half), math.sin(phi - half)
                # Inward normals of the two edge lines: an object wholly outside either is not seen.
                n1x, n1y, n2x, n2y = e1y, -e1x, -e2y, e2x
                cos_half = math.cos(half)
                rng = ranges[w, s]
                best = _walls(ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y, arena, rng)
                for i in range(n_near_robots):
                    if best == 0.0:
                        break
                    q = near_robots[i]
                    vx, vy = robots[w, q, 0] - ax, robots[w, q, 1] - ay
                    if (
                        vx * dx + vy * dy - radius >= best
                        or vx * n1x + vy * n1y < -radius
                        or vx * n2x + vy * n2y < -radius
                    ):
                        continue
                    best = _circle(
                        ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y,
                        robots[w, q, 0], robots[w, q, 1], radius, best,
                    )  # fmt: skip
                for i in range(n_near_res):
                    if best == 0.0:
                        break
                    m = near_res[i]
                    bound = bounds[m]
                    vx, vy = centers[w, m, 0] - ax, centers[w, m, 1] - ay
                    if (
                        vx * dx + vy * dy - bound >= best
                        or vx * n1x + vy * n1y < -bound
                        or vx * n2x + vy * n2y < -bound
                    ):
                        continue
                    best = _polygon(
                        ax, ay, dx, dy, cos_half, e1x, e1y, e2x, e2y,
                        verts[w, m], centers[w, m, 0], centers[w, m, 1], bound, best,
                    )  # fmt: skip
                if best < rng:
                    out[w, r, 1 + s] = 1.0 - max(best, blind[w, s]) / rng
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
    for w in range(robots.shape[0]):
        for r in range(robots.shape[1]):
            out[w, r] = -1
            if not active[w] or attached[w, r] >= 0:
                continue
            h = robots[w, r, 2]
            ux, uy = math.cos(h), math.sin(h)
            fx = robots[w, r, 0] + (radius + depth / 2) * ux
            fy = robots[w, r, 1] + (radius + depth / 2) * uy
            nearest = np.inf
            for m in range(centers.shape[1]):
                if not available[w, m]:
                    continue
                hs = half_sides[m]
                dx, dy = centers[w, m, 0] - fx, centers[w, m, 1] - fy
                if math.hypot(dx, dy) > hs * 1.4143 + math.hypot(depth, width) / 2:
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
                    d = math.hypot(centers[w, m, 0] - robots[w, r, 0], centers[w, m, 1] - robots[w, r, 1])
                    if d < nearest:
                        nearest = d
                        out[w, r] = m
