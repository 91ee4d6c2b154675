"""The pickup heuristic's test for all robots of all worlds at once (section 4.1.5, facts sheet (b)).

A free robot picks up the nearest available resource (not collected, below its cap) that overlaps its
pickup field and, where an alignment is required, that it is square to. With slots and a sticky side
(the original's anchors) the pickup then needs the sticky side, a free slot on it and the robot's centre
within reach of that slot; the first robot fixes the side. The kernel updates the per-resource bookkeeping
(holders, sticky side, taken slots) itself, robot by robot, so a cap holds within one step too; the world
makes the joints.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .state import ANGLE, COS, SIN, X, Y

#: Sides of a resource in its own frame, and the heading (relative to the resource's angle) of a robot
#: square to each, facing into it.
LEFT, RIGHT, TOP, BOTTOM = 0, 1, 2, 3
SIDE_ANGLES = np.array([0.0, math.pi, -math.pi / 2, math.pi / 2])
#: Columns of a robot's row of ``pickups``' output: the resource it attaches to (-1 none), the side, the slot.
PICK_RESOURCE, PICK_SIDE, PICK_SLOT = range(3)


@njit(cache=True, inline="always")
def _closest_side(lx, ly, half):
    """The side nearest a point in the resource's frame (the original's rule)."""
    if abs(ly) < half:
        return RIGHT if lx > 0.0 else LEFT
    if abs(lx) < half:
        return TOP if ly > 0.0 else BOTTOM
    if abs(lx) > abs(ly):
        return RIGHT if lx > 0.0 else LEFT
    return TOP if ly > 0.0 else BOTTOM


@njit(cache=True, inline="always")
def anchor(side, slot, n_slots, half):
    """A slot's point in the resource's frame: slots evenly spaced along the side; slot -1 its middle."""
    along = 0.0 if slot < 0 else -half + 2.0 * half * (slot + 0.5) / n_slots
    if side == LEFT:
        return -half, along
    if side == RIGHT:
        return half, along
    if side == TOP:
        return along, half
    return along, -half


class PickupSettings(NamedTuple):
    """What ``pickups`` reads of a batch's configs, fixed for the batch's life: the pickup field and the
    rules of the heuristic."""

    depth: float  # the field's extent along the heading ...
    width: float  # ... and across it
    offset: float  # distance of the field's centre ahead of the robot's centre
    skin: float  # tolerance of the overlap test
    alignment: float  # largest angle between heading and a face normal; >= pi/4 is any heading
    use_sticky: bool  # sticky side, slots and reach apply
    reach: float  # largest distance of the robot's centre from its slot


class PickupArrays(NamedTuple):
    """The arrays ``pickups`` reads and writes, each a batch's own, written in place."""

    robots: np.ndarray  # (W, R, >=3)
    centers: np.ndarray  # (W, M, >=3) resource poses
    turns: np.ndarray  # (W, R, 2) cos and sin of the robots' headings
    squares: np.ndarray  # (W, M, 2) ... of the resources' angles
    half_sides: np.ndarray  # (M,)
    slots: np.ndarray  # (M,) int: the cap (slots per side); 0 no cap
    attached: np.ndarray  # (W, R) resource index or -1
    available: np.ndarray  # (W, M) bool: may be picked up (not collected)
    active: np.ndarray  # (W,) bool
    holders: np.ndarray  # (W, M) int, in/out: robots holding each resource
    sticky: np.ndarray  # (W, M) int, in/out: the sticky side, -1 none
    taken: np.ndarray  # (W, M, max slots) bool, in/out: slots taken on the sticky side
    out: np.ndarray  # (W, R, 3) int: PICK_RESOURCE (or -1), PICK_SIDE, PICK_SLOT (-1 the side's middle)


@njit(cache=True)
def pickups(settings, arrays):
    """Writes ``arrays.out`` and returns how many robots pick something up; ``settings`` is a
    PickupSettings, ``arrays`` a PickupArrays."""
    a = arrays  # (the loop's c and s are a resource's cosine and sine)
    depth, width, offset, skin = settings.depth, settings.width, settings.offset, settings.skin
    alignment, use_sticky, reach = settings.alignment, settings.use_sticky, settings.reach
    robots, centers, turns, squares, half_sides = a.robots, a.centers, a.turns, a.squares, a.half_sides
    slots, attached, available, active, out = a.slots, a.attached, a.available, a.active, a.out
    holders, sticky, taken = a.holders, a.sticky, a.taken
    quarter = math.pi / 2
    field_bound = math.sqrt(depth * depth + width * width) / 2 + skin
    picked = 0
    bound = np.empty(centers.shape[1])  # squared: how near a resource's centre must be to the field's
    for m in range(centers.shape[1]):
        bound[m] = (half_sides[m] * 1.4143 + field_bound) ** 2
    for w in range(robots.shape[0]):
        for r in range(robots.shape[1]):
            out[w, r, PICK_RESOURCE] = -1
            if not active[w] or attached[w, r] >= 0:
                continue
            x, y, h = robots[w, r, X], robots[w, r, Y], robots[w, r, ANGLE]
            ux, uy = turns[w, r, COS], turns[w, r, SIN]
            fx, fy = x + offset * ux, y + offset * uy
            nearest, best = np.inf, -1
            for m in range(centers.shape[1]):
                dx, dy = centers[w, m, X] - fx, centers[w, m, Y] - fy
                if (  # the distance first: it leaves out the most
                    dx * dx + dy * dy > bound[m]
                    or not available[w, m]
                    or (slots[m] > 0 and holders[w, m] >= slots[m])
                ):
                    continue
                hs = half_sides[m]
                theta = centers[w, m, ANGLE]
                skew = (h - theta + quarter / 2) % quarter - quarter / 2
                if abs(skew) > alignment:
                    continue
                c, s = squares[w, m, COS], squares[w, m, SIN]
                overlap = True  # separating axes; the skin widens the field (square corners, < 1 cm off)
                for axx, axy in ((ux, uy), (-uy, ux), (c, s), (-s, c)):
                    rect = depth / 2 * abs(axx * ux + axy * uy) + width / 2 * abs(-axx * uy + axy * ux)
                    square = hs * (abs(axx * c + axy * s) + abs(-axx * s + axy * c))
                    if abs(dx * axx + dy * axy) > rect + square + skin:
                        overlap = False
                        break
                if overlap:
                    d = (centers[w, m, X] - x) ** 2 + (centers[w, m, Y] - y) ** 2
                    if d < nearest:
                        nearest, best = d, m
            if best < 0:
                continue
            m, hs = best, half_sides[best]
            c, s = squares[w, m, COS], squares[w, m, SIN]
            rx, ry = x - centers[w, m, X], y - centers[w, m, Y]
            lx, ly = c * rx + s * ry, -s * rx + c * ry  # the robot's centre in the resource's frame
            side = _closest_side(lx, ly, hs)
            slot = -1
            if use_sticky:
                if sticky[w, m] >= 0 and sticky[w, m] != side:
                    continue
                closest = np.inf
                for k in range(slots[m]):
                    if not taken[w, m, k]:
                        ax, ay = anchor(side, k, slots[m], hs)
                        d = (ax - lx) ** 2 + (ay - ly) ** 2
                        if d < closest:
                            closest, slot = d, k
                if slot < 0 or closest > reach * reach:
                    continue
                sticky[w, m] = side
                taken[w, m, slot] = True
            holders[w, m] += 1
            out[w, r, PICK_RESOURCE], out[w, r, PICK_SIDE], out[w, r, PICK_SLOT] = m, side, slot
            picked += 1
    return picked
