"""Wheel commands -> control-body motion for all robots of all worlds, with the guidance heuristic.

Differential drive: wheel speeds ``max_speed * command``, forward speed their mean, spin their difference
over the axle. The control body moves at a constant velocity for a whole control step, so it is aimed
along the chord of the step's arc (heading + w T / 2, speed * sinc(w T / 2)): the robot then stays on its
differential-drive arc without any per-physics-step work. Attached robots are driven by the guidance
heuristic (section 4.1.5) instead: turn toward the target area, drive forward once facing it.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def drive_law(
    robots,  # (W, R, >=3) x, y, heading
    commands,  # (W, R, 2) left, right in [-1, 1]
    attached,  # (W, R) resource index or -1
    done,  # (W,) bool
    max_speed,
    axle,
    period,  # control period, s
    gain,  # the heuristic's steering gain, wheel command per radian
    target_heading,  # the direction of the target area
    velocity,  # out (W, R, 2)
    spin,  # out (W, R)
):
    for w in range(robots.shape[0]):
        if done[w]:
            continue
        for r in range(robots.shape[1]):
            h = robots[w, r, 2]
            if attached[w, r] >= 0:
                error = (target_heading - h + math.pi) % (2 * math.pi) - math.pi
                turn = min(max(gain * error, -1.0), 1.0)
                forward = max(math.cos(error), 0.0)
                left, right = forward - turn, forward + turn
                scale = max(1.0, abs(left), abs(right))
                left, right = left / scale, right / scale
            else:
                left, right = commands[w, r, 0], commands[w, r, 1]
            speed = max_speed * (left + right) / 2
            omega = max_speed * (right - left) / axle
            half = omega * period / 2
            if half != 0.0:
                speed *= math.sin(half) / half
            velocity[w, r, 0] = speed * math.cos(h + half)
            velocity[w, r, 1] = speed * math.sin(h + half)
            spin[w, r] = omega
