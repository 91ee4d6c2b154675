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

from numba import njit

#: ``steering`` codes of ``wheel_commands`` (SimConfig.steering).
TURN_TO_TARGET, QUADRANT = 0, 1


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
    bounce_e,  # SimConfig.weld_bounce: the welded pair's restitution (0: off)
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
    (SimConfig.weld_bounce); the change applied to the pair in pymunk is the same impulse."""
    for w in range(robots.shape[0]):
        if done[w]:
            continue
        for r in range(robots.shape[1]):
            ux, uy = rotations[w, r, 0], rotations[w, r, 1]
            vx, vy, om = robots[w, r, 3], robots[w, r, 4], robots[w, r, 5]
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
                change[w, r, 0] = vx + kick * ux - robots[w, r, 3]
                change[w, r, 1] = vy + kick * uy - robots[w, r, 4]
            else:
                change[w, r, 0] = vx - vx0 + kick * ux
                change[w, r, 1] = vy - vy0 + kick * uy
            if bounce_e > 0.0 and attached[w, r] >= 0:
                # the robot's approach on its face as the solver starts: its change minus the lead the
                # resource kept; the contact sends it back at restitution x that (none if it recedes)
                approach = (vx - vx0 + kick * ux) * ux + (vy - vy0 + kick * uy) * uy - bounce[w, r]
                bounce[w, r] = bounce_e * approach if approach > 0.0 else 0.0
            spin_change[w, r] = om + period * half_axle * (f_right - f_left) / inertia - robots[w, r, 5]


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
def _friction_passes(vx, vy, om, mass, inertia, limits, dt, static_speed, static_spin, passes):
    """SimConfig.friction_per_iteration: the change JBox2D's TopDownFrictionJoint makes to a body's velocity
    in ``passes`` velocity iterations of dt / passes, contacts aside: static (stopped, while the force that
    stops it within a pass is below the static limit) if it starts below both thresholds, else kinetic
    (at most the kinetic limit per pass), and static again from the pass that leaves it below them."""
    h = dt / passes
    x, y, w = vx, vy, om
    static = x * x + y * y < static_speed * static_speed and abs(w) < static_spin
    for _ in range(passes):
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
        t = inertia * w / h
        if static and abs(t) > limits[0, 1]:
            static = False
        if not static:
            t = min(max(t, -limits[1, 1]), limits[1, 1])
        w -= t * h / inertia
        if not static and x * x + y * y < static_speed * static_speed and abs(w) < static_spin:
            static = True
    return x - vx, y - vy, w - om


@njit(cache=True)
def _friction_forces(
    robots, resources, change, spin_change, done, decay, period, static_speed, static_spin, limits,
    ground_inertia, scale, velocity, spin, friction, passes,
):  # fmt: skip
    """SimConfig.friction_before_solve: each robot's drive change gains its ground friction's, found on the
    velocity the drive and the damping leave it; each resource's friction goes into its force row of
    ``velocity`` / ``spin`` (after the robots'), as the force that makes the change. With ``friction``
    (W, R + M, 3), each row's friction force and torque are also written there
    (SimConfig.bounce_before_friction); with ``passes`` > 0 the friction is the joint's own passes
    (SimConfig.friction_per_iteration)."""
    n_robots = robots.shape[1]
    for w in range(robots.shape[0]):
        if done[w]:
            continue
        for r in range(n_robots):
            vx = (robots[w, r, 3] + change[w, r, 0]) * decay
            vy = (robots[w, r, 4] + change[w, r, 1]) * decay
            om = (robots[w, r, 5] + spin_change[w, r]) * decay
            if passes > 0:
                dvx, dvy, dom = _friction_passes(
                    vx, vy, om, ground_inertia[r, 0], ground_inertia[r, 1], limits[r], period, static_speed,
                    static_spin, passes,
                )  # fmt: skip
            else:
                dvx, dvy, dom = _ground_friction(
                    vx, vy, om, ground_inertia[r, 0], ground_inertia[r, 1], limits[r], period, static_speed,
                    static_spin,
                )  # fmt: skip
            change[w, r, 0] += dvx / decay
            change[w, r, 1] += dvy / decay
            spin_change[w, r] += dom / decay
            if friction.shape[0] > 0:
                f = ground_inertia[r, 0] * scale / decay
                friction[w, r, 0], friction[w, r, 1] = dvx * f, dvy * f
                friction[w, r, 2] = dom * ground_inertia[r, 1] * scale / decay
        for m in range(resources.shape[1]):
            k = n_robots + m
            vx, vy, om = resources[w, m, 3] * decay, resources[w, m, 4] * decay, resources[w, m, 5] * decay
            if passes > 0:
                dvx, dvy, dom = _friction_passes(
                    vx, vy, om, ground_inertia[k, 0], ground_inertia[k, 1], limits[k], period, static_speed,
                    static_spin, passes,
                )  # fmt: skip
            else:
                dvx, dvy, dom = _ground_friction(
                    vx, vy, om, ground_inertia[k, 0], ground_inertia[k, 1], limits[k], period, static_speed,
                    static_spin,
                )  # fmt: skip
            f = ground_inertia[k, 0] * scale / decay
            velocity[w, k, 0], velocity[w, k, 1] = dvx * f, dvy * f
            spin[w, k] = dom * ground_inertia[k, 1] * scale / decay
            if friction.shape[0] > 0:
                friction[w, k, 0], friction[w, k, 1] = velocity[w, k, 0], velocity[w, k, 1]
                friction[w, k, 2] = spin[w, k]


@njit(cache=True)
def _as_velocities(
    robots, resources, done, decay, scale, ground_inertia, velocity, spin, also_force, friction, spin_cap
):  # fmt: skip
    """SimConfig.kick_before_solve: each row's force and torque (what the drive and friction make) turned
    into the velocity they leave the body with, damping included, written before the step (so that its
    contacts see it, as Box2D's do), and the force that keeps pymunk's own damping from taking it again.
    With ``friction`` (W, rows, 3; SimConfig.bounce_before_friction) that part stays a force: the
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
            if friction.shape[0] > 0:
                fx, fy, fw = friction[w, k, 0], friction[w, k, 1], friction[w, k, 2]
            tx = decay * (body[3] + (velocity[w, k, 0] - fx) / (m * scale))
            ty = decay * (body[4] + (velocity[w, k, 1] - fy) / (m * scale))
            tw = decay * (body[5] + (spin[w, k] - fw) / (inertia * scale))
            if fw != 0.0 and abs(tw) > spin_cap:
                total = decay * (body[5] + spin[w, k] / (inertia * scale))
                tw = spin_cap if tw > 0.0 else -spin_cap
                fw = (min(max(total, -spin_cap), spin_cap) - tw) * inertia * scale / decay
            velocity[w, k, 0], velocity[w, k, 1], spin[w, k] = tx, ty, tw
            also_force[w, k, 0], also_force[w, k, 1], also_force[w, k, 2] = (
                m * tx * keep + fx,
                m * ty * keep + fy,
                inertia * tw * keep + fw,
            )


@njit(cache=True)
def drive_step(
    robots,  # (W, R, 6) x, y, heading, vx, vy, spin
    rotations,  # (W, R, 2) cos and sin of the heading
    resources,  # (W, M, 6) the same of the resources
    commands,  # (W, R, 2) the controller's left, right in [-1, 1]
    attached,  # (W, R) resource index or -1
    done,  # (W,) bool
    steering,  # TURN_TO_TARGET or QUADRANT
    gain,
    target_heading,
    draws,  # (W, B, R) each world's update-order numbers, a block of steps; (0, 0, 0): no shuffled order
    k,  # this step's row of the block
    acts,  # (W, R) int, in/out: how often each robot acts before the next physics step
    after,  # (W, R) int, in/out: whether it acted after the last one
    kinematic,  # the kinematic drive, else the force drive
    max_speed,
    axle,
    period,  # control period, s
    mass,
    inertia,
    full,
    half_axle,
    ramp_start,
    world_x,
    damping,
    cap,
    spin_cut,
    force_scale,  # force drive: velocity change -> the force that makes it in one physics step
    torque_scale,  # ... spin change -> torque
    switching,  # ground friction switches between static and kinetic limits
    decay,
    static_speed,
    static_spin,
    wheels,  # work (W, R, 2)
    new_velocity,  # work (W, R, 2)
    new_spin,  # work (W, R)
    velocity,  # out (W, R, 2): the control bodies' velocities (kinematic) or the robots' forces (force)
    spin,  # out (W, R): their spins or torques
    ground,  # work (W, N, 3): the ground-tied bodies' velocities as the step starts (robots first, force)
    kinetic,  # (W, N) bool, in/out (ground_states)
    changed,  # out (W, N) bool
    bounce_e,  # force drive: SimConfig.weld_bounce's restitution, 0 off
    masses,  # (M,) the resources' masses
    holders,  # (W, M) robots holding each resource
    bounce,  # (W, R) in/out (force_drive)
    before_solve,  # SimConfig.friction_before_solve: ground friction applied here, as forces
    limits,  # (N, 2, 2) the ground-tied bodies' (static, kinetic) x (force, torque) limits
    ground_inertia,  # (N, 2) their masses and moments of inertia
    scale,  # decay / physics dt: a velocity change -> the force per kg that makes it
    as_velocity,  # SimConfig.kick_before_solve: velocity / spin become every row's velocities ...
    also_force,  # (W, R + M, 3) out: ... and this their force and torque against pymunk's damping
    friction=None,  # (W, R + M, 3) work, or (0, 0, 3): SimConfig.bounce_before_friction
    passes=0,  # SimConfig.friction_per_iteration: the friction joint's passes (0: one whole-step test)
    spin_cap=math.inf,  # the cap on each body's spin, rad/s (SimConfig.max_rotation)
):
    """A control step's drive phase for every live world: the heuristic's wheel commands, the update
    order, the drive law and the ground-friction decision for the next physics step."""
    wheel_commands(robots, commands, attached, done, steering, gain, target_heading, wheels)
    n_worlds, n_robots = robots.shape[0], robots.shape[1]
    if draws.shape[0] > 0:
        for w in range(n_worlds):
            if done[w]:
                continue
            for r in range(n_robots):
                before = 1 if draws[w, k, r] < 0.5 else 0
                acts[w, r] = after[w, r] + before
                after[w, r] = 1 - before
    if kinematic:
        kinematic_drive(robots, wheels, done, max_speed, axle, period, new_velocity, new_spin)
        for w in range(n_worlds):
            for r in range(n_robots):
                if acts[w, r] > 0:  # a robot that did not act keeps its control body's motion
                    velocity[w, r, 0], velocity[w, r, 1] = new_velocity[w, r, 0], new_velocity[w, r, 1]
                    spin[w, r] = new_spin[w, r]
    else:
        force_drive(
            robots, rotations, wheels, acts, done, mass, inertia, full, half_axle, ramp_start, max_speed,
            world_x, damping, cap, spin_cut, period, new_velocity, new_spin, bounce_e, attached, masses,
            holders, bounce,
        )  # fmt: skip
        if before_solve:
            _friction_forces(
                robots, resources, new_velocity, new_spin, done, decay, period, static_speed, static_spin,
                limits, ground_inertia, scale, velocity, spin, friction, passes,
            )  # fmt: skip
        for w in range(n_worlds):
            for r in range(n_robots):
                velocity[w, r, 0] = new_velocity[w, r, 0] * force_scale
                velocity[w, r, 1] = new_velocity[w, r, 1] * force_scale
                spin[w, r] = new_spin[w, r] * torque_scale
        if as_velocity:
            _as_velocities(
                robots, resources, done, decay, scale, ground_inertia, velocity, spin, also_force, friction,
                spin_cap,
            )  # fmt: skip
    if not switching:
        return
    # The force drive's robots come first, with their velocity after the drive's change (not the force
    # that makes it); the resources follow with theirs.
    first = 0 if kinematic else n_robots
    for w in range(n_worlds):
        for r in range(first):
            ground[w, r, 0] = robots[w, r, 3] + new_velocity[w, r, 0]
            ground[w, r, 1] = robots[w, r, 4] + new_velocity[w, r, 1]
            ground[w, r, 2] = robots[w, r, 5] + new_spin[w, r]
        for m in range(resources.shape[1]):
            for c in range(3):
                ground[w, first + m, c] = resources[w, m, 3 + c]
    ground_states(ground, decay, static_speed, static_spin, done, kinetic, changed)
