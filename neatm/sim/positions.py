"""Box2D's position solver after a pymunk step (``sim.physics.box2d_positions``).

Box2D (and so JBox2D, the original's engine) finds its contacts where the bodies are as a step starts,
solves the velocities, moves the bodies with them, and then corrects whatever overlap is left where they
arrived: a few Gauss-Seidel passes (``Settings``: 3 position iterations, baumgarte 0.2, linearSlop
0.005, maxLinearCorrection 0.2) that move positions only, never velocities. Chipmunk instead pushes out a
share of the overlap it found *before* its solve, as a bias velocity added to the next move.

pymunk moves a body at the start of its next step, with the velocity its last solve left (with
``kick_keeps_positions``) plus its bias velocity. So after a pymunk step the place Box2D would have moved a
body to is ``p + (v + v_bias) dt``; the contacts Box2D would correct are those touching where the body
is now (where Box2D's step began, since pymunk's positions lag its velocities by a step). ``correct``
computes Box2D's manifolds for those contacts (circles for robots, boxes with a skin for resources, the
four walls as edges with the same skin, as the original's ``EdgeShape``), runs Box2D's position
iterations on the predicted places and returns the correction; the caller adds it to the bodies'
positions now, so that pymunk's next move lands where Box2D's corrected step would have.

Everything here is plain arrays (no Chipmunk), so the kernel is tested on its own (tests/sim).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

#: JBox2D's Settings as the original ran them (read from the fork: benchmarks/original/README.md).
BAUMGARTE = 0.2
LINEAR_SLOP = 0.005
MAX_LINEAR_CORRECTION = 0.2
POSITION_ITERATIONS = 3
#: Box2D's manifold types.
CIRCLES, FACE_A, FACE_B = 0, 1, 2
#: Integer columns of a contact: type, body a (-1: a wall), body b, points.
C_TYPE, C_A, C_B, C_POINTS = 0, 1, 2, 3
#: Float columns: local normal (x, y), local point (x, y), the points' local coordinates (2 x 2), radii.
C_NX, C_NY, C_PX, C_PY, C_Q0X, C_Q0Y, C_Q1X, C_Q1Y, C_RA, C_RB = range(10)
_EPSILON = 1.1920929e-07  # Box2D's FLT_EPSILON
#: A box's vertices and outward face normals (Box2D's setAsBox order), in units of its half side.
_VX = np.array([-1.0, 1.0, 1.0, -1.0])
_VY = np.array([-1.0, -1.0, 1.0, 1.0])
_NXS = np.array([0.0, 1.0, 0.0, -1.0])
_NYS = np.array([-1.0, 0.0, 1.0, 0.0])


def work_arrays(n_bodies: int) -> tuple[np.ndarray, np.ndarray]:
    """Contact storage for ``correct``: every body pair and each body against 4 walls."""
    most = n_bodies * (n_bodies - 1) // 2 + 4 * n_bodies
    return np.zeros((most, 4), dtype=np.int64), np.zeros((most, 10))


@njit(cache=True, inline="always")
def _to_local(c, s, x, y):
    return c * x + s * y, -s * x + c * y


@njit(cache=True, inline="always")
def _to_world(c, s, x, y):
    return c * x - s * y, s * x + c * y


@njit(cache=True)
def _polygon_circle(pose, a, b, half, skin, radius, ci, cf, k):
    """b2CollidePolygonAndCircle: box ``a`` against circle ``b``; the contact written at row k if any."""
    c, s = math.cos(pose[a, 2]), math.sin(pose[a, 2])
    cx, cy = _to_local(c, s, pose[b, 0] - pose[a, 0], pose[b, 1] - pose[a, 1])
    total = skin + radius
    best, sep = 0, -1e300
    for i in range(4):
        si = _NXS[i] * (cx - half * _VX[i]) + _NYS[i] * (cy - half * _VY[i])
        if si > total:
            return False
        if si > sep:
            best, sep = i, si
    j = (best + 1) % 4
    v1x, v1y, v2x, v2y = half * _VX[best], half * _VY[best], half * _VX[j], half * _VY[j]
    nx, ny, px, py = _NXS[best], _NYS[best], 0.5 * (v1x + v2x), 0.5 * (v1y + v2y)
    if sep >= _EPSILON:
        u1 = (cx - v1x) * (v2x - v1x) + (cy - v1y) * (v2y - v1y)
        u2 = (cx - v2x) * (v1x - v2x) + (cy - v2y) * (v1y - v2y)
        if u1 <= 0.0 or u2 <= 0.0:
            vx, vy = (v1x, v1y) if u1 <= 0.0 else (v2x, v2y)
            d2 = (cx - vx) ** 2 + (cy - vy) ** 2
            if d2 > total * total:
                return False
            d = math.sqrt(d2)
            nx, ny, px, py = (cx - vx) / d, (cy - vy) / d, vx, vy
        elif (cx - px) * nx + (cy - py) * ny > total:
            return False
    ci[k, C_TYPE], ci[k, C_A], ci[k, C_B], ci[k, C_POINTS] = FACE_A, a, b, 1
    cf[k, C_NX], cf[k, C_NY], cf[k, C_PX], cf[k, C_PY] = nx, ny, px, py
    cf[k, C_Q0X] = cf[k, C_Q0Y] = 0.0  # the circle's centre
    cf[k, C_RA], cf[k, C_RB] = skin, radius
    return True


@njit(cache=True)
def _max_separation(pose, one, two, h1, h2):
    """b2FindMaxSeparation: the face of box ``one`` along whose normal box ``two`` lies furthest out."""
    c1, s1 = math.cos(pose[one, 2]), math.sin(pose[one, 2])
    c2, s2 = math.cos(pose[two, 2]), math.sin(pose[two, 2])
    best, most = 0, -1e300
    for i in range(4):
        nx, ny = _to_world(c1, s1, _NXS[i], _NYS[i])
        vx, vy = _to_world(c1, s1, h1 * _VX[i], h1 * _VY[i])
        vx, vy = vx + pose[one, 0], vy + pose[one, 1]
        least = 1e300
        for j in range(4):
            wx, wy = _to_world(c2, s2, h2 * _VX[j], h2 * _VY[j])
            d = nx * (wx + pose[two, 0] - vx) + ny * (wy + pose[two, 1] - vy)
            least = min(least, d)
        if least > most:
            best, most = i, least
    return best, most


@njit(cache=True)
def _clip(ax, ay, bx, by, nx, ny, offset):
    """b2ClipSegmentToLine: the part of segment a-b with n . v - offset <= 0 (count, then the points)."""
    da, db = nx * ax + ny * ay - offset, nx * bx + ny * by - offset
    out = np.empty(4)
    count = 0
    if da <= 0.0:
        out[0], out[1] = ax, ay
        count = 1
    if db <= 0.0:
        out[2 * count], out[2 * count + 1] = bx, by
        count += 1
    if da * db < 0.0 and count < 2:
        t = da / (da - db)
        out[2 * count], out[2 * count + 1] = ax + t * (bx - ax), ay + t * (by - ay)
        count += 1
    return count, out


@njit(cache=True)
def _polygons(pose, a, b, ha, hb, skin, ci, cf, k):
    """b2CollidePolygons for two boxes (each with the skin); the contact written at row k if any."""
    total = 2 * skin
    edge_a, sep_a = _max_separation(pose, a, b, ha, hb)
    if sep_a > total:
        return False
    edge_b, sep_b = _max_separation(pose, b, a, hb, ha)
    if sep_b > total:
        return False
    if sep_b > sep_a + 0.1 * LINEAR_SLOP:
        one, two, h1, h2, edge, kind = b, a, hb, ha, edge_b, FACE_B
    else:
        one, two, h1, h2, edge, kind = a, b, ha, hb, edge_a, FACE_A
    c1, s1 = math.cos(pose[one, 2]), math.sin(pose[one, 2])
    c2, s2 = math.cos(pose[two, 2]), math.sin(pose[two, 2])
    # the incident face: box two's face most anti-parallel to the reference normal
    nx, ny = _to_world(c1, s1, _NXS[edge], _NYS[edge])
    incident, least = 0, 1e300
    for i in range(4):
        mx, my = _to_world(c2, s2, _NXS[i], _NYS[i])
        d = nx * mx + ny * my
        if d < least:
            incident, least = i, d
    j = (incident + 1) % 4
    i1x, i1y = _to_world(c2, s2, h2 * _VX[incident], h2 * _VY[incident])
    i2x, i2y = _to_world(c2, s2, h2 * _VX[j], h2 * _VY[j])
    i1x, i1y, i2x, i2y = i1x + pose[two, 0], i1y + pose[two, 1], i2x + pose[two, 0], i2y + pose[two, 1]
    e = (edge + 1) % 4
    l1x, l1y, l2x, l2y = h1 * _VX[edge], h1 * _VY[edge], h1 * _VX[e], h1 * _VY[e]
    tl = math.hypot(l2x - l1x, l2y - l1y)
    ltx, lty = (l2x - l1x) / tl, (l2y - l1y) / tl
    tx, ty = _to_world(c1, s1, ltx, lty)
    wnx, wny = ty, -tx
    v11x, v11y = _to_world(c1, s1, l1x, l1y)
    v12x, v12y = _to_world(c1, s1, l2x, l2y)
    ox, oy = pose[one, 0], pose[one, 1]
    v11x, v11y, v12x, v12y = v11x + ox, v11y + oy, v12x + ox, v12y + oy
    front = wnx * v11x + wny * v11y
    side1 = -(tx * v11x + ty * v11y) + total
    side2 = tx * v12x + ty * v12y + total
    n1, p1 = _clip(i1x, i1y, i2x, i2y, -tx, -ty, side1)
    if n1 < 2:
        return False
    n2, p2 = _clip(p1[0], p1[1], p1[2], p1[3], tx, ty, side2)
    if n2 < 2:
        return False
    points = 0
    for q in range(2):
        x, y = p2[2 * q], p2[2 * q + 1]
        if wnx * x + wny * y - front <= total:
            lx, ly = _to_local(c2, s2, x - pose[two, 0], y - pose[two, 1])
            cf[k, C_Q0X + 2 * points], cf[k, C_Q0Y + 2 * points] = lx, ly
            points += 1
    if points == 0:
        return False
    ci[k, C_TYPE], ci[k, C_A], ci[k, C_B], ci[k, C_POINTS] = kind, a, b, points
    cf[k, C_NX], cf[k, C_NY] = lty, -ltx  # cross(localTangent, 1)
    cf[k, C_PX], cf[k, C_PY] = 0.5 * (l1x + l2x), 0.5 * (l1y + l2y)
    cf[k, C_RA] = cf[k, C_RB] = skin
    return True


@njit(cache=True)
def _wall(pose, b, wall, arena, half, skin, radius, box, ci, cf, k):
    """b2CollideEdgeAndCircle / the edge-polygon collider for the arena's walls (full sides, so always
    their face; the edge is the reference): wall 0-3 is x = 0, x = arena, y = 0, y = arena."""
    nx, ny = 0.0, 0.0
    if wall == 0:
        nx = 1.0
    elif wall == 1:
        nx = -1.0
    elif wall == 2:
        ny = 1.0
    else:
        ny = -1.0
    px, py = (arena if wall == 1 else 0.0), (arena if wall == 3 else 0.0)
    total = skin + (skin if box else radius)
    points = 0
    if box:
        c, s = math.cos(pose[b, 2]), math.sin(pose[b, 2])
        incident, least = 0, 1e300
        for i in range(4):
            mx, my = _to_world(c, s, _NXS[i], _NYS[i])
            if nx * mx + ny * my < least:
                incident, least = i, nx * mx + ny * my
        for i in (incident, (incident + 1) % 4):
            vx, vy = _to_world(c, s, half * _VX[i], half * _VY[i])
            if nx * (vx + pose[b, 0] - px) + ny * (vy + pose[b, 1] - py) <= total:
                cf[k, C_Q0X + 2 * points], cf[k, C_Q0Y + 2 * points] = half * _VX[i], half * _VY[i]
                points += 1
    elif nx * (pose[b, 0] - px) + ny * (pose[b, 1] - py) <= total:
        cf[k, C_Q0X] = cf[k, C_Q0Y] = 0.0
        points = 1
    if points == 0:
        return False
    ci[k, C_TYPE], ci[k, C_A], ci[k, C_B], ci[k, C_POINTS] = FACE_A, -1, b, points
    cf[k, C_NX], cf[k, C_NY], cf[k, C_PX], cf[k, C_PY] = nx, ny, px, py
    cf[k, C_RA], cf[k, C_RB] = skin, (skin if box else radius)
    return True


@njit(cache=True)
def contacts(pose, n_robots, radius, halves, skin, arena, ci, cf):
    """Box2D's touching contacts of robots (circles of ``radius``, rows 0..n_robots-1) and resources
    (boxes of half side ``halves``, the rows after, with ``skin``) and the walls, at ``pose`` (N, 3):
    how many rows of ``ci`` / ``cf`` were written."""
    n = pose.shape[0]
    k = 0
    for i in range(n):
        box_i = i >= n_robots
        half_i = halves[i - n_robots] if box_i else 0.0
        reach_i = half_i * 1.4142135623730951 + skin if box_i else radius
        for wall in range(4):
            if _wall(pose, i, wall, arena, half_i, skin, radius, box_i, ci, cf, k):
                k += 1
        for j in range(i + 1, n):
            box_j = j >= n_robots
            reach_j = halves[j - n_robots] * 1.4142135623730951 + skin if box_j else radius
            dx, dy = pose[j, 0] - pose[i, 0], pose[j, 1] - pose[i, 1]
            if dx * dx + dy * dy > (reach_i + reach_j) ** 2:
                continue
            if not box_i and not box_j:  # b2CollideCircles
                if dx * dx + dy * dy > (2 * radius) ** 2:
                    continue
                ci[k, C_TYPE], ci[k, C_A], ci[k, C_B], ci[k, C_POINTS] = CIRCLES, i, j, 1
                cf[k, C_NX] = cf[k, C_NY] = cf[k, C_PX] = cf[k, C_PY] = cf[k, C_Q0X] = cf[k, C_Q0Y] = 0.0
                cf[k, C_RA] = cf[k, C_RB] = radius
                k += 1
            elif box_i and box_j:
                if _polygons(pose, i, j, halves[i - n_robots], halves[j - n_robots], skin, ci, cf, k):
                    k += 1
            elif box_i:  # Box2D's contact takes the polygon as A
                if _polygon_circle(pose, i, j, halves[i - n_robots], skin, radius, ci, cf, k):
                    k += 1
            elif _polygon_circle(pose, j, i, halves[j - n_robots], skin, radius, ci, cf, k):
                k += 1
    return k


@njit(cache=True)
def solve(pose, inv_mass, inv_inertia, ci, cf, count, iterations):
    """b2ContactSolver.solvePositionConstraints, ``iterations`` times at most (Box2D's island loop stops
    once every contact is within 3 linearSlop); ``pose`` (N, 3) is corrected in place."""
    for _ in range(iterations):
        least = 0.0
        for k in range(count):
            kind, a, b = ci[k, C_TYPE], ci[k, C_A], ci[k, C_B]
            ma = inv_mass[a] if a >= 0 else 0.0
            ia = inv_inertia[a] if a >= 0 else 0.0
            mb, ib = inv_mass[b], inv_inertia[b]
            for q in range(ci[k, C_POINTS]):
                if a >= 0:
                    xa, ya, ca, sa = pose[a, 0], pose[a, 1], math.cos(pose[a, 2]), math.sin(pose[a, 2])
                else:
                    xa, ya, ca, sa = 0.0, 0.0, 1.0, 0.0
                xb, yb, cb, sb = pose[b, 0], pose[b, 1], math.cos(pose[b, 2]), math.sin(pose[b, 2])
                lx, ly = cf[k, C_Q0X + 2 * q], cf[k, C_Q0Y + 2 * q]
                if kind == CIRCLES:
                    ax, ay = xa, ya
                    bx, by = _to_world(cb, sb, lx, ly)
                    bx, by = bx + xb, by + yb
                    nx, ny = bx - ax, by - ay
                    d = math.hypot(nx, ny)
                    if d >= _EPSILON:
                        nx, ny = nx / d, ny / d
                    px, py = 0.5 * (ax + bx), 0.5 * (ay + by)
                    separation = (bx - ax) * nx + (by - ay) * ny - cf[k, C_RA] - cf[k, C_RB]
                elif kind == FACE_A:
                    nx, ny = _to_world(ca, sa, cf[k, C_NX], cf[k, C_NY])
                    qx, qy = _to_world(ca, sa, cf[k, C_PX], cf[k, C_PY])
                    px, py = _to_world(cb, sb, lx, ly)
                    px, py = px + xb, py + yb
                    separation = (px - qx - xa) * nx + (py - qy - ya) * ny - cf[k, C_RA] - cf[k, C_RB]
                else:  # FACE_B: the reference face is b's, the points a's
                    nx, ny = _to_world(cb, sb, cf[k, C_NX], cf[k, C_NY])
                    qx, qy = _to_world(cb, sb, cf[k, C_PX], cf[k, C_PY])
                    px, py = _to_world(ca, sa, lx, ly)
                    px, py = px + xa, py + ya
                    separation = (px - qx - xb) * nx + (py - qy - yb) * ny - cf[k, C_RA] - cf[k, C_RB]
                    nx, ny = -nx, -ny
                least = min(least, separation)
                rax, ray = px - xa, py - ya
                rbx, rby = px - xb, py - yb
                correction = min(max(BAUMGARTE * (separation + LINEAR_SLOP), -MAX_LINEAR_CORRECTION), 0.0)
                rna, rnb = rax * ny - ray * nx, rbx * ny - rby * nx
                mass = ma + mb + ia * rna * rna + ib * rnb * rnb
                impulse = -correction / mass if mass > 0.0 else 0.0
                jx, jy = impulse * nx, impulse * ny
                if a >= 0:
                    pose[a, 0] -= ma * jx
                    pose[a, 1] -= ma * jy
                    pose[a, 2] -= ia * (rax * jy - ray * jx)
                pose[b, 0] += mb * jx
                pose[b, 1] += mb * jy
                pose[b, 2] += ib * (rbx * jy - rby * jx)
        if least >= -3.0 * LINEAR_SLOP:
            break


@njit(cache=True)
def mark_touching(pose, velocity, delta, dt, n_robots, radius, halves, skin, arena, ci, cf, touching):
    """Which bodies are in a contact where the corrected step ends (``pose`` + ``velocity`` dt + ``delta``,
    where Box2D's next step begins): ``touching`` (N,) bool. ``pose`` is overwritten."""
    for b in range(pose.shape[0]):
        touching[b] = False
        for col in range(3):
            pose[b, col] += velocity[b, col] * dt + delta[b, col]
    for k in range(contacts(pose, n_robots, radius, halves, skin, arena, ci, cf)):
        if ci[k, C_A] >= 0:
            touching[ci[k, C_A]] = True
        touching[ci[k, C_B]] = True


@njit(cache=True)
def correct(pose, velocity, dt, inv_mass, inv_inertia, n_robots, radius, halves, skin, arena, ci, cf, out):
    """Box2D's position correction of one world: its contacts where the bodies are (``pose`` (N, 3)),
    solved where ``velocity`` (N, 3) takes them in ``dt``; ``out`` (N, 3) gets each body's correction
    (0 where none). Returns how many contacts there were."""
    count = contacts(pose, n_robots, radius, halves, skin, arena, ci, cf)
    n = pose.shape[0]
    for b in range(n):
        for col in range(3):
            out[b, col] = pose[b, col] + velocity[b, col] * dt
    if count:
        solve(out, inv_mass, inv_inertia, ci, cf, count, POSITION_ITERATIONS)
    for b in range(n):
        for col in range(3):
            out[b, col] -= pose[b, col] + velocity[b, col] * dt
    return count


class PositionArrays(NamedTuple):
    """What ``native.advance`` needs for ``correct`` (sim.physics.box2d_positions), built once per batch."""

    n_robots: int
    radius: float  # the robots'
    halves: np.ndarray  # (M,) the resources' half sides
    skin: float  # sim.physics.polygon_skin: the resources' and the walls' radius
    arena: float
    inv_mass: np.ndarray  # (N,) robots, then resources
    inv_inertia: np.ndarray  # (N,)
    pose: np.ndarray  # work (N, 3): positions as Chipmunk holds them after its step
    velocity: np.ndarray  # work (N, 3): the velocity (with the bias velocity) its next move uses
    ci: np.ndarray  # work: contacts (``work_arrays``)
    cf: np.ndarray
    delta: np.ndarray  # work (N, 3): the corrections
    mark: bool  # sim.physics.rest_only_untouched: mark the bodies in contact where the next step begins
    touching: np.ndarray  # out (W, N) bool (with ``mark``; else any shape)


def position_arrays(
    n_robots: int, radius: float, halves, skin: float, arena: float, masses, moments, touching: np.ndarray
):
    """A batch's PositionArrays (``masses`` and ``moments`` of the robots, then the resources; ``touching``
    (W, N) to mark, or (0, 0))."""
    n = len(masses)
    ci, cf = work_arrays(n)
    return PositionArrays(
        n_robots, float(radius), np.asarray(halves, dtype=float), float(skin), float(arena),
        1.0 / np.asarray(masses, dtype=float), 1.0 / np.asarray(moments, dtype=float),
        np.zeros((n, 3)), np.zeros((n, 3)), ci, cf, np.zeros((n, 3)), touching.size > 0, touching,
    )  # fmt: skip


#: No position pass (``native.advance`` without it): the same types, empty.
NO_POSITIONS = PositionArrays(
    0, 0.0, np.zeros(0), 0.0, 0.0, np.zeros(0), np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3)),
    np.zeros((0, 4), dtype=np.int64), np.zeros((0, 10)), np.zeros((0, 3)), False,
    np.zeros((0, 0), dtype=bool),
)  # fmt: skip
