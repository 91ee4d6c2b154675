"""Wheel commands -> robot motion for all robots of all worlds: the heuristic's override and two drives.

``wheel_commands`` puts the pickup heuristic's commands in place of the controller's for attached robots.
``kinematic_drive`` (neatm): wheel speeds ``max_speed * command``, forward speed their mean, spin their
difference over the axle; the control body moves at a constant velocity for a whole control step, so it is
aimed along the chord of the step's arc (heading + w T / 2, speed * sinc(w T / 2)) and the robot stays on
its differential-drive arc without any per-physics-step work. ``force_drive`` (the original, facts sheet
(a)): each wheel's force and the forward-damping impulse, as the change they make to the robot's velocity.
``ground_states`` decides which bodies are static for the next step (their static friction limits hold).
``drive_step`` is a control step's whole drive phase over all worlds in one call, made of these.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

#: ``steering`` codes of ``wheel_commands`` (sim.pickup.steering).
TURN_TO_TARGET, QUADRANT = 0, 1


class DriveSettings(NamedTuple):
    """What ``drive_step`` reads of a batch's configs, fixed for the batch's life: the steering of the
    heuristic, which drive law with which constants, and the ground-friction switch."""

    steering: int  # TURN_TO_TARGET or QUADRANT
    gain: float  # TURN_TO_TARGET's steering gain, wheel command per radian
    target_heading: float  # the compass direction of the target area
    shuffled: bool  # MASON's shuffled update order: each robot acts before or after the physics step
    kinematic: bool  # the kinematic drive, else the force drive
    max_speed: float
    axle: float
    period: float  # control period, s
    mass: float
    inertia: float
    full: float  # one wheel's force at full torque, N
    half_axle: float  # each wheel's distance from the centre line, m
    ramp_start: float
    world_x: bool  # the ramp reads the world-frame x velocity (the original's bug)
    damping: float  # forward-damping fraction of min(m v_fwd, cap)
    cap: float
    spin_cut: float
    force_scale: float  # force drive: velocity change -> the force that makes it in one physics step
    torque_scale: float  # ... spin change -> torque
    switching: bool  # ground friction switches between static and kinetic limits
    decay: float  # damping factor of one physics step
    static_speed: float  # static below this speed, m/s ...
    static_spin: float  # ... and this spin, rad/s


class DriveArrays(NamedTuple):
    """The arrays ``drive_step`` reads and writes, each a batch's own, written in place."""

    robots: np.ndarray  # (W, R, 6) x, y, heading, vx, vy, spin
    rotations: np.ndarray  # (W, R, 2) cos and sin of the heading
    resources: np.ndarray  # (W, M, 6) the same of the resources
    commands: np.ndarray  # (W, R, 2) the controller's left, right in [-1, 1]
    attached: np.ndarray  # (W, R) resource index or -1
    done: np.ndarray  # (W,) bool
    draws: np.ndarray  # (W, B, R) each world's update-order numbers, a block of steps (if shuffled)
    acts: np.ndarray  # (W, R) int, in/out: how often each robot acts before the next physics step
    after: np.ndarray  # (W, R) int, in/out: whether it acted after the last one
    wheels: np.ndarray  # work (W, R, 2)
    new_velocity: np.ndarray  # work (W, R, 2)
    new_spin: np.ndarray  # work (W, R)
    velocity: np.ndarray  # out (W, R, 2): the control bodies' velocities (kinematic) or the robots' forces
    spin: np.ndarray  # out (W, R): their spins or torques
    ground: np.ndarray  # work (W, N, 3): the ground-tied bodies' velocities as the step starts (robots first)
    kinetic: np.ndarray  # (W, N) bool, in/out (ground_states)
    changed: np.ndarray  # out (W, N) bool


@njit(cache=True)
def wheel_commands(
    robots,  # (W, R, >=3) x, y, heading
    commands,  # (W, R, 2) the controller's left, right in [-1, 1]
    attached,  # (W, R) resource index or -1
    done,  # (W,) bool
    steering,  # TURN_TO_TARGET or QUADRANT
    gain,  # TURN_TO_TARGET's steering gain, wheel command per radian
    target_heading,  # the compass direction of the target area
    wheels,  # out (W, R, 2)
):
    half_pi = math.pi / 2
    for w in range(robots.shape[0]):
        if done[w]:
            continue
        for r in range(robots.shape[1]):
            if attached[w, r] < 0:
                wheels[w, r, 0], wheels[w, r, 1] = commands[w, r, 0], commands[w, r, 1]
                continue
            error = (target_heading - robots[w, r, 2] + math.pi) % (2 * math.pi) - math.pi
            if steering == TURN_TO_TARGET:
                turn = min(max(gain * error, -1.0), 1.0)
                forward = max(math.cos(error), 0.0)
                left, right = forward - turn, forward + turn
                scale = max(1.0, abs(left), abs(right))
                left, right = left / scale, right / scale
            elif error >= 0.0:  # the original's four quadrants of the target's bearing
                if error < half_pi:
                    left, right = (half_pi - error) / half_pi, 1.0
                else:
                    left, right = -(error - half_pi) / half_pi, -1.0
            elif error < -half_pi:
                left, right = -1.0, (error + half_pi) / half_pi
            else:
                left, right = 1.0, (half_pi + error) / half_pi
            wheels[w, r, 0], wheels[w, r, 1] = left, right


@njit(cache=True)
def kinematic_drive(
    robots,  # (W, R, >=3) x, y, heading
    wheels,  # (W, R, 2) left, right in [-1, 1]
    done,  # (W,) bool
    max_speed,
    axle,
    period,  # control period, s
    velocity,  # out (W, R, 2): the control bodies'
    spin,  # out (W, R)
):
    for w in range(robots.shape[0]):
        if done[w]:
            continue
        for r in range(robots.shape[1]):
            h = robots[w, r, 2]
            left, right = wheels[w, r, 0], wheels[w, r, 1]
            speed = max_speed * (left + right) / 2
            omega = max_speed * (right - left) / axle
            half = omega * period / 2
            if half != 0.0:
                speed *= math.sin(half) / half
            velocity[w, r, 0] = speed * math.cos(h + half)
            velocity[w, r, 1] = speed * math.sin(h + half)
            spin[w, r] = omega


@njit(cache=True, inline="always")
def _wheel_force(command, speed, full, ramp_start, ramp_end):
    """One wheel's force: command x torque(speed) / wheel radius, the torque falling linearly from full
    at ``ramp_start`` to 0 at ``ramp_end``; ``speed`` limits only when it has the command's sign."""
    if command == 0.0 or speed == 0.0 or (speed > 0.0) != (command > 0.0):
        return command * full
    speed = abs(speed)
    if speed <= ramp_start:
        return command * full
    if speed >= ramp_end:
        return 0.0
    return command * full * (1.0 - (speed - ramp_start) / (ramp_end - ramp_start))


@njit(cache=True)
def force_drive(
    robots,  # (W, R, 6) x, y, heading, vx, vy, spin
    rotations,  # (W, R, 2) cos and sin of the heading
    wheels,  # (W, R, 2) left, right in [-1, 1]
    acts,  # (W, R) int: how many times each robot acts before this physics step (0, 1 or 2)
    done,  # (W,) bool
    mass,
    inertia,
    full,  # one wheel's force at full torque, N
    half_axle,  # each wheel's distance from the centre line, m
    ramp_start,
    ramp_end,
    world_x,  # the ramp reads the world-frame x velocity (the original's bug), else the forward speed
    damping,  # forward-damping fraction of min(m v_fwd, cap)
    cap,
    spin_cut,
    period,  # the time the wheels' force acts, s
    change,  # out (W, R, 2): the robots' velocity change before the solver
    spin_change,  # out (W, R)
):
    """Each act adds the two wheels' forces (held for ``period``) and applies the damping impulse and
    spin cut at once, as the original's robot step does: the change they make to the velocity that the
    next physics step's solver starts from (before damping)."""
    for w in range(robots.shape[0]):
        if done[w]:
            continue
        for r in range(robots.shape[1]):
            ux, uy = rotations[w, r, 0], rotations[w, r, 1]
            vx, vy, om = robots[w, r, 3], robots[w, r, 4], robots[w, r, 5]
            left, right = wheels[w, r, 0], wheels[w, r, 1]
            f_left = f_right = 0.0
            for _ in range(acts[w, r]):
                speed = vx if world_x else vx * ux + vy * uy
                f_left += _wheel_force(left, speed, full, ramp_start, ramp_end)
                f_right += _wheel_force(right, speed, full, ramp_start, ramp_end)
                forward = mass * (vx * ux + vy * uy)  # momentum along the heading
                j = -damping * min(max(forward, -cap), cap)
                vx += j * ux / mass
                vy += j * uy / mass
                om -= spin_cut * om
            kick = period * (f_left + f_right) / mass
            change[w, r, 0] = vx + kick * ux - robots[w, r, 3]
            change[w, r, 1] = vy + kick * uy - robots[w, r, 4]
            spin_change[w, r] = om + period * half_axle * (f_right - f_left) / inertia - robots[w, r, 5]


@njit(cache=True)
def ground_states(
    velocity,  # (W, N, 3) vx, vy, spin of the ground-tied bodies as the next physics step starts
    decay,  # damping factor of one physics step
    speed,  # static below this speed, m/s ...
    spin,  # ... and this spin, rad/s
    done,  # (W,) bool
    kinetic,  # (W, N) bool, in/out: which bodies have their kinetic limits
    changed,  # out (W, N) bool
):
    """The original's joint is static while the body's post-force velocity is below both thresholds."""
    for w in range(velocity.shape[0]):
        for k in range(velocity.shape[1]):
            changed[w, k] = False
            if done[w]:
                continue
            vx, vy, om = velocity[w, k, 0] * decay, velocity[w, k, 1] * decay, velocity[w, k, 2] * decay
            moving = vx * vx + vy * vy >= speed * speed or abs(om) >= spin
            if moving != kinetic[w, k]:
                kinetic[w, k] = moving
                changed[w, k] = True


@njit(cache=True)
def drive_step(settings, arrays, k):
    """A control step's drive phase for every live world: the heuristic's wheel commands, the update
    order (row ``k`` of the draws' block), the drive law and the ground-friction decision for the next
    physics step. ``settings`` is a DriveSettings, ``arrays`` a DriveArrays."""
    c, a = settings, arrays
    robots, done, acts, after = a.robots, a.done, a.acts, a.after
    wheels, new_velocity, new_spin, velocity, spin = a.wheels, a.new_velocity, a.new_spin, a.velocity, a.spin
    wheel_commands(robots, a.commands, a.attached, done, c.steering, c.gain, c.target_heading, wheels)
    n_worlds, n_robots = robots.shape[0], robots.shape[1]
    if c.shuffled:
        draws = a.draws
        for w in range(n_worlds):
            if done[w]:
                continue
            for r in range(n_robots):
                before = 1 if draws[w, k, r] < 0.5 else 0
                acts[w, r] = after[w, r] + before
                after[w, r] = 1 - before
    if c.kinematic:
        kinematic_drive(robots, wheels, done, c.max_speed, c.axle, c.period, new_velocity, new_spin)
        for w in range(n_worlds):
            for r in range(n_robots):
                if acts[w, r] > 0:  # a robot that did not act keeps its control body's motion
                    velocity[w, r, 0], velocity[w, r, 1] = new_velocity[w, r, 0], new_velocity[w, r, 1]
                    spin[w, r] = new_spin[w, r]
    else:
        force_drive(
            robots, a.rotations, wheels, acts, done, c.mass, c.inertia, c.full, c.half_axle, c.ramp_start,
            c.max_speed, c.world_x, c.damping, c.cap, c.spin_cut, c.period, new_velocity, new_spin,
        )  # fmt: skip
        for w in range(n_worlds):
            for r in range(n_robots):
                velocity[w, r, 0] = new_velocity[w, r, 0] * c.force_scale
                velocity[w, r, 1] = new_velocity[w, r, 1] * c.force_scale
                spin[w, r] = new_spin[w, r] * c.torque_scale
    if not c.switching:
        return
    # The force drive's robots come first, with their velocity after the drive's change (not the force
    # that makes it); the resources follow with theirs.
    first = 0 if c.kinematic else n_robots
    ground, resources = a.ground, a.resources
    for w in range(n_worlds):
        for r in range(first):
            ground[w, r, 0] = robots[w, r, 3] + new_velocity[w, r, 0]
            ground[w, r, 1] = robots[w, r, 4] + new_velocity[w, r, 1]
            ground[w, r, 2] = robots[w, r, 5] + new_spin[w, r]
        for m in range(resources.shape[1]):
            for col in range(3):
                ground[w, first + m, col] = resources[w, m, 3 + col]
    ground_states(ground, c.decay, c.static_speed, c.static_spin, done, a.kinetic, a.changed)
