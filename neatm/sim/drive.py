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

from .state import ANGLE, COS, SIN, SPIN, VX, VY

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
    bounce_e: float  # force drive: sim.pickup.weld_bounce's restitution of a welded pair, 0: off
    before_solve: bool  # sim.physics.friction_before_solve: ground friction applied here, as forces
    scale: float  # decay / physics dt: a velocity change -> the force per kg that makes it
    as_velocity: bool  # sim.physics.kick_before_solve: every row's force becomes the velocity it leaves
    split_friction: bool  # sim.physics.bounce_before_friction: the friction stays a force (``friction``)
    passes: int  # sim.physics.friction_per_iteration: the friction joint's passes (0: one whole-step test)
    between: bool  # sim.physics.friction_between_contacts: the passes after the first as ground joints
    untouched: bool  # sim.physics.rest_only_untouched: the stop-at-rest limit only for untouched bodies
    pair_spin: bool  # sim.physics.weld_spin_friction: a welded robot's spin friction on the pair's spin
    spin_cap: float  # the cap on each body's spin, rad/s (sim.physics.max_rotation)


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
    masses: np.ndarray  # (M,) the resources' masses
    holders: np.ndarray  # (W, M) robots holding each resource
    bounce: np.ndarray  # (W, R) in/out: each welded robot's separation from its face (force_drive)
    limits: np.ndarray  # (N, 2, 2) the ground-tied bodies' (static, kinetic) x (force, torque) limits
    ground_inertia: np.ndarray  # (N, 2) their masses and moments of inertia
    also_force: np.ndarray  # (W, R + M, 3) out (as_velocity): each row's force and torque against damping
    friction: np.ndarray  # (W, R + M, 3) work (split_friction; else any shape): the friction forces
    joint_limits: np.ndarray  # (W, R + M) out (friction_between_contacts; else any shape): the ground
    # pivots' force limits for the next step
    touching: np.ndarray  # (W, R + M) bool (rest_only_untouched; else any shape): each body in a contact
    # where the next step begins (native.advance's position pass writes it)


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
            error = (target_heading - robots[w, r, ANGLE] + math.pi) % (2 * math.pi) - math.pi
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
            h = robots[w, r, ANGLE]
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
    bounce_e,  # sim.pickup.weld_bounce: the welded pair's restitution (0: off)
    attached,  # (W, R) resource index or -1
    masses,  # (M,) the resources' masses
    holders,  # (W, M) robots holding each resource
    bounce,  # (W, R) in/out: how fast each welded robot left the last step separating from its face
):
    """Each act adds the two wheels' forces (held for ``period``) and applies the damping impulse and
    spin cut at once, as the original's robot step does: the change they make to the velocity that the
    next physics step's solver starts from (before damping).

    With ``bounce_e`` a welded robot's own readings (ramp, damping) see it ``bounce`` slower along its
    heading than its resource, by its share of the pair's mass, as JBox2D's solver leaves the pair
    (sim.pickup.weld_bounce); the change applied to the pair in pymunk is the same impulse."""
    for w in range(robots.shape[0]):
        if done[w]:
            continue
        for r in range(robots.shape[1]):
            ux, uy = rotations[w, r, COS], rotations[w, r, SIN]
            vx, vy, om = robots[w, r, VX], robots[w, r, VY], robots[w, r, SPIN]
            lag = 0.0
            if bounce_e > 0.0:
                m = attached[w, r]
                if m < 0:
                    bounce[w, r] = 0.0
                else:
                    pair = masses[m] + holders[w, m] * mass
                    lag = (pair - mass) / pair * bounce[w, r]
                    vx -= lag * ux
                    vy -= lag * uy
            vx0, vy0 = vx, vy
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
            if lag == 0.0:  # (the same numbers as before weld_bounce when it is off)
                change[w, r, 0] = vx + kick * ux - robots[w, r, VX]
                change[w, r, 1] = vy + kick * uy - robots[w, r, VY]
            else:
                change[w, r, 0] = vx - vx0 + kick * ux
                change[w, r, 1] = vy - vy0 + kick * uy
            if bounce_e > 0.0 and attached[w, r] >= 0:
                # the robot's approach on its face as the solver starts: its change minus the lead the
                # resource kept; the contact sends it back at restitution x that (none if it recedes)
                approach = (vx - vx0 + kick * ux) * ux + (vy - vy0 + kick * uy) * uy - bounce[w, r]
                bounce[w, r] = bounce_e * approach if approach > 0.0 else 0.0
            spin_change[w, r] = om + period * half_axle * (f_right - f_left) / inertia - robots[w, r, SPIN]


@njit(cache=True, inline="always")
def _ground_friction(vx, vy, om, mass, inertia, limits, dt, static_speed, static_spin):
    """The change the original's ground friction makes to a body's velocity (after the drive and the
    damping) over one solve of ``dt``; ``limits`` (static, kinetic) x (force, torque)."""
    static = vx * vx + vy * vy < static_speed * static_speed and abs(om) < static_spin
    speed = math.sqrt(vx * vx + vy * vy)
    dvx = dvy = dom = 0.0
    # linear: static holds (stops the body) while the force that stops it is within the static limit
    if static and mass * speed / dt > limits[0, 0]:
        static = False
    if static:
        dvx, dvy = -vx, -vy
    elif speed > 0.0:
        cut = min(speed, limits[1, 0] * dt / mass) / speed
        dvx, dvy = -vx * cut, -vy * cut
        left = speed - cut * speed
        static = left * left < static_speed * static_speed and abs(om) < static_spin  # slowed to rest
    # angular, in the state the linear part left
    if static and inertia * abs(om) / dt > limits[0, 1]:
        static = False
    if static:
        dom = -om
    elif om != 0.0:
        dom = -min(abs(om), limits[1, 1] * dt / inertia) * (1.0 if om > 0.0 else -1.0)
    return dvx, dvy, dom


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


@njit(cache=True, inline="always")
def _spin_torque(t, static, limits):
    """One pass's friction torque ``t`` (what would stop the spin within the pass) as the joint applies
    it: it stays static while within the static limit, and kinetic is clamped to the kinetic limit.
    Returns the torque and whether the hold is still static."""
    if static and abs(t) > limits[0, 1]:
        static = False
    if not static:
        t = min(max(t, -limits[1, 1]), limits[1, 1])
    return t, static


@njit(cache=True, inline="always")
def _friction_passes(vx, vy, om, mass, inertia, limits, dt, static_speed, static_spin, passes, run):
    """sim.physics.friction_per_iteration: the change JBox2D's TopDownFrictionJoint makes to a body's velocity
    in the first ``run`` of ``passes`` velocity iterations of dt / passes, contacts aside: static (stopped,
    while the force that stops it within a pass is below the static limit) if it starts below both
    thresholds, else kinetic (at most the kinetic limit per pass), and static again from the pass that
    leaves it below them."""
    h = dt / passes
    x, y, w = vx, vy, om
    static = x * x + y * y < static_speed * static_speed and abs(w) < static_spin
    for _ in range(run):
        fx, fy = mass * x / h, mass * y / h
        f = math.sqrt(fx * fx + fy * fy)
        if static and f > limits[0, 0]:
            static = False
        if not static and f > limits[1, 0]:
            fx, fy = fx * limits[1, 0] / f, fy * limits[1, 0] / f
        x -= fx * h / mass
        y -= fy * h / mass
        if not static and x * x + y * y < static_speed * static_speed and abs(w) < static_spin:
            static = True
        t, static = _spin_torque(inertia * w / h, static, limits)
        w -= t * h / inertia
        if not static and x * x + y * y < static_speed * static_speed and abs(w) < static_spin:
            static = True
    return x - vx, y - vy, w - om


@njit(cache=True, inline="always")
def _body_friction(vx, vy, om, mass_inertia, limits, dt, static_speed, static_spin, passes):
    """One body's ground-friction change: the joint's own ``passes`` (friction_per_iteration) if > 0, else
    the one-step rule."""
    if passes > 0:
        m, inertia = mass_inertia[0], mass_inertia[1]
        return _friction_passes(vx, vy, om, m, inertia, limits, dt, static_speed, static_spin, passes, passes)
    return _ground_friction(
        vx, vy, om, mass_inertia[0], mass_inertia[1], limits, dt, static_speed, static_spin
    )


@njit(cache=True, inline="always")
def _between_contacts(vx, vy, om, mass_inertia, limits, dt, static_speed, static_spin, passes, rest=True):
    """sim.physics.friction_between_contacts: a body's ground friction split as JBox2D interleaves it with
    the contacts. Returns the change the first pass makes to the velocity and all passes to the spin, and
    the force limit of the ground pivot that Chipmunk solves after the contacts for the other passes:
    their kinetic share or, where the passes alone (no contact) would bring the body to rest (static
    again), what stops it from the velocity the first pass leaves (only with ``rest``: see
    sim.physics.rest_only_untouched). (No gear: the spin is all here.)"""
    m, inertia = mass_inertia[0], mass_inertia[1]
    ss, sw = static_speed, static_spin
    fx, fy, _ = _friction_passes(vx, vy, om, m, inertia, limits, dt, ss, sw, passes, 1)
    ax, ay, aw = _friction_passes(vx, vy, om, m, inertia, limits, dt, ss, sw, passes, passes)
    limit = limits[1, 0] * (passes - 1) / passes
    if rest and (vx + ax) ** 2 + (vy + ay) ** 2 < 1e-24:
        x, y = vx + fx, vy + fy
        limit = max(limit, m * math.sqrt(x * x + y * y) / dt)
    return fx, fy, aw, limit


@njit(cache=True, inline="always")
def _friction_change(
    vx, vy, om, w, k, ground_inertia, limits, dt, static_speed, static_spin, passes, between, joint_limits,
    rest=True,
):  # fmt: skip
    """Body k's ground-friction change in world w: split around the contacts (``between``, which writes
    ``joint_limits[w, k]``, see _between_contacts) or whole (_body_friction)."""
    if between:
        dvx, dvy, dom, joint_limits[w, k] = _between_contacts(
            vx, vy, om, ground_inertia[k], limits[k], dt, static_speed, static_spin, passes, rest
        )
        return dvx, dvy, dom
    return _body_friction(vx, vy, om, ground_inertia[k], limits[k], dt, static_speed, static_spin, passes)


@njit(cache=True, inline="always")
def _pair_spin_friction(
    robot, resource, spin_change, decay, robot_inertia, resource_inertia, limits, dt, vx, vy, static_speed,
    static_spin, passes,
):  # fmt: skip
    """sim.physics.weld_spin_friction: a welded robot's spin friction as JBox2D's passes meet it, on the
    spin the weld shares between the robot and its resource (the pair's moment of inertia about its
    centre of mass): in each of ``passes`` passes of dt / passes the joint's torque is what would stop the
    robot alone within the pass (its own inertia), within its limit, and it turns the pair. Returns the
    change to the robot's own spin that makes this once pymunk's gear shares it (after the drive's)."""
    mr, ir = robot_inertia[0], robot_inertia[1]
    mb, ib = resource_inertia[0], resource_inertia[1]
    dx, dy = robot[0] - resource[0], robot[1] - resource[1]
    pair = ir + ib + mr * mb / (mr + mb) * (dx * dx + dy * dy)
    start = (robot[SPIN] + spin_change * ir / pair) * decay  # the pair's spin after the drive's impulse
    h = dt / passes
    x = start
    static = vx * vx + vy * vy < static_speed * static_speed and abs(x) < static_spin
    for _ in range(passes):
        t, static = _spin_torque(ir * x / h, static, limits)
        x -= t * h / pair
    return (x - start) * pair / ir


@njit(cache=True)
def _friction_forces(
    robots, resources, change, spin_change, done, decay, period, static_speed, static_spin, limits,
    ground_inertia, scale, velocity, spin, split, friction, passes, between, joint_limits, untouched,
    touching, pair_spin, attached,
):  # fmt: skip
    """sim.physics.friction_before_solve: each robot's drive change gains its ground friction's, found on the
    velocity the drive and the damping leave it; each resource's friction goes into its force row of
    ``velocity`` / ``spin`` (after the robots'), as the force that makes the change. With ``split``
    (sim.physics.bounce_before_friction), each row's friction force and torque are also written into
    ``friction`` (W, R + M, 3); with ``passes`` > 0 the friction is the joint's own passes
    (sim.physics.friction_per_iteration); with ``between`` (sim.physics.friction_between_contacts) only
    the first pass of the linear part acts here and ``joint_limits`` (W, R + M) gets each body's
    ground joints' limits for the rest (``_between_contacts``)."""
    n_robots = robots.shape[1]
    for w in range(robots.shape[0]):
        if done[w]:
            continue
        for r in range(n_robots):
            vx = (robots[w, r, VX] + change[w, r, 0]) * decay
            vy = (robots[w, r, VY] + change[w, r, 1]) * decay
            om = (robots[w, r, SPIN] + spin_change[w, r]) * decay
            dvx, dvy, dom = _friction_change(
                vx, vy, om, w, r, ground_inertia, limits, period, static_speed, static_spin, passes, between,
                joint_limits, not (untouched and touching[w, r]),
            )  # fmt: skip
            if pair_spin and attached[w, r] >= 0:
                dom = _pair_spin_friction(
                    robots[w, r], resources[w, attached[w, r]], spin_change[w, r], decay, ground_inertia[r],
                    ground_inertia[n_robots + attached[w, r]], limits[r], period, vx + dvx, vy + dvy,
                    static_speed, static_spin, passes,
                )  # fmt: skip
            change[w, r, 0] += dvx / decay
            change[w, r, 1] += dvy / decay
            spin_change[w, r] += dom / decay
            if split:
                f = ground_inertia[r, 0] * scale / decay
                friction[w, r, 0], friction[w, r, 1] = dvx * f, dvy * f
                friction[w, r, 2] = dom * ground_inertia[r, 1] * scale / decay
        for m in range(resources.shape[1]):
            k = n_robots + m
            vx, vy = resources[w, m, VX] * decay, resources[w, m, VY] * decay
            om = resources[w, m, SPIN] * decay
            dvx, dvy, dom = _friction_change(
                vx, vy, om, w, k, ground_inertia, limits, period, static_speed, static_spin, passes, between,
                joint_limits, not (untouched and touching[w, k]),
            )  # fmt: skip
            f = ground_inertia[k, 0] * scale / decay
            velocity[w, k, 0], velocity[w, k, 1] = dvx * f, dvy * f
            spin[w, k] = dom * ground_inertia[k, 1] * scale / decay
            if split:
                friction[w, k, 0], friction[w, k, 1] = velocity[w, k, 0], velocity[w, k, 1]
                friction[w, k, 2] = spin[w, k]


@njit(cache=True)
def _as_velocities(
    robots, resources, done, decay, scale, ground_inertia, velocity, spin, also_force, split, friction,
    spin_cap,
):  # fmt: skip
    """sim.physics.kick_before_solve: each row's force and torque (what the drive and friction make)
    turned into the velocity they leave the body with, damping included, written before the step (so that its
    contacts see it, as Box2D's do), and the force that keeps pymunk's own damping from taking it again.
    With ``split`` (sim.physics.bounce_before_friction) ``friction``'s part (W, rows, 3) stays a force: the
    contacts' restitution does not see it; a spin written above ``spin_cap`` is written as the cap and
    its friction torque made what leaves the spin the capped total (JBox2D caps the rotation its solve
    leaves, the friction's included)."""
    n_robots = robots.shape[1]
    keep = (1.0 - decay) * scale / decay  # the force per kg and m/s that offsets one step's damping
    for w in range(robots.shape[0]):
        if done[w]:
            continue
        for k in range(velocity.shape[1]):
            body = robots[w, k] if k < n_robots else resources[w, k - n_robots]
            m, inertia = ground_inertia[k, 0], ground_inertia[k, 1]
            fx = fy = fw = 0.0
            if split:
                fx, fy, fw = friction[w, k, 0], friction[w, k, 1], friction[w, k, 2]
            tx = decay * (body[VX] + (velocity[w, k, 0] - fx) / (m * scale))
            ty = decay * (body[VY] + (velocity[w, k, 1] - fy) / (m * scale))
            tw = decay * (body[SPIN] + (spin[w, k] - fw) / (inertia * scale))
            if fw != 0.0 and abs(tw) > spin_cap:
                total = decay * (body[SPIN] + spin[w, k] / (inertia * scale))
                tw = spin_cap if tw > 0.0 else -spin_cap
                fw = (min(max(total, -spin_cap), spin_cap) - tw) * inertia * scale / decay
            velocity[w, k, 0], velocity[w, k, 1], spin[w, k] = tx, ty, tw
            also_force[w, k, 0], also_force[w, k, 1], also_force[w, k, 2] = (
                m * tx * keep + fx,
                m * ty * keep + fy,
                inertia * tw * keep + fw,
            )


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
            c.bounce_e, a.attached, a.masses, a.holders, a.bounce,
        )  # fmt: skip
        if c.before_solve:
            _friction_forces(
                robots, a.resources, new_velocity, new_spin, done, c.decay, c.period, c.static_speed,
                c.static_spin, a.limits, a.ground_inertia, c.scale, velocity, spin, c.split_friction,
                a.friction, c.passes, c.between, a.joint_limits, c.untouched, a.touching, c.pair_spin,
                a.attached,
            )  # fmt: skip
        for w in range(n_worlds):
            for r in range(n_robots):
                velocity[w, r, 0] = new_velocity[w, r, 0] * c.force_scale
                velocity[w, r, 1] = new_velocity[w, r, 1] * c.force_scale
                spin[w, r] = new_spin[w, r] * c.torque_scale
        if c.as_velocity:
            _as_velocities(
                robots, a.resources, done, c.decay, c.scale, a.ground_inertia, velocity, spin, a.also_force,
                c.split_friction, a.friction, c.spin_cap,
            )  # fmt: skip
    if not c.switching:
        return
    # The force drive's robots come first, with their velocity after the drive's change (not the force
    # that makes it); the resources follow with theirs.
    first = 0 if c.kinematic else n_robots
    ground, resources = a.ground, a.resources
    for w in range(n_worlds):
        for r in range(first):
            ground[w, r, 0] = robots[w, r, VX] + new_velocity[w, r, 0]
            ground[w, r, 1] = robots[w, r, VY] + new_velocity[w, r, 1]
            ground[w, r, 2] = robots[w, r, SPIN] + new_spin[w, r]
        for m in range(resources.shape[1]):
            for col in range(3):
                ground[w, first + m, col] = resources[w, m, VX + col]
    ground_states(ground, c.decay, c.static_speed, c.static_spin, done, a.kinetic, a.changed)
