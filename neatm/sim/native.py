"""Every world of a batch driven, stepped and read in one compiled call, through Chipmunk's own functions.

A control step's per-world physics work is a handful of C calls: write the drive's velocities (or forces)
into the bodies, take the physics steps, read every body's state back, switch the ground friction of the
bodies that started or stopped moving. Made from Python (pymunk's wrappers, a numpy copy or two and a
method call each) it cost more than the physics itself of a 0.1 s step. Here numba kernels do the same
with the same values in the same order, over all live worlds, so the results are pymunk's Python API's
bit for bit:

- the physics step is Chipmunk's own ``cpSpaceStep`` from the library pymunk loaded (through ctypes,
  which numba calls from compiled code);
- the bodies' state (position by its transform, angle, velocity, spin, force, torque; ``struct cpBody``)
  and the joints' force limits (``struct cpConstraint``) are read and written in Chipmunk's memory, as
  its getters and setters (``cpBodyGetPosition``, ``cpBodySetForce``, ``cpConstraintSetMaxForce``...)
  read and write them; the setters' only other work, waking the bodies, is a no-op with sleeping off.
  pymunk.batch's record iterators (``cpSpaceEachBody``), a C call per body and field that cost about
  as much as the rest of the control phase, run once, at construction, to check that both read the
  same records bit for bit. The records keep pymunk.batch's packing (``get_space_bodies``), and its
  structs (``pmBatchedData``, ``pmFloatArray``) in numpy memory stay at hand for a bulk write.

Nothing here adds or removes bodies, joints or shapes (attach and release stay pymunk calls between
steps), and sleeping stays off: it reorders the batch rows, and would make the setters' wake-up count.
The layouts are checked at import, as ``physics.py`` checks pymunk.batch's record packing.
"""

from __future__ import annotations

import ctypes
import math
import time
from collections.abc import Sequence

import llvmlite.binding as llvm
import numpy as np
import pymunk
import pymunk._chipmunk as _chipmunk_module
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic
from pymunk._chipmunk import ffi

from .physics import _STATE_FIELDS, _STRIDE, _VEL, STATE_COLUMNS, World
from .positions import NO_POSITIONS, PositionArrays, correct, mark_touching
from .state import ANGLE, POSE_WIDTH, SPIN, VX, VY, X, Y

# Chipmunk's functions, by name, from the library pymunk loaded (the same code and data), made visible to
# numba's linker so that the kernels call them directly and can be cached on disk. Pointers go as 64-bit
# integers, as they are passed on every platform pymunk wheels exist for.
llvm.load_library_permanently(_chipmunk_module.__file__)
_space_step = types.ExternalFunction("cpSpaceStep", types.void(types.uint64, types.float64))
_each_body = types.ExternalFunction("cpSpaceEachBody", types.void(types.uint64, types.uint64, types.uint64))
_LIB = ctypes.CDLL(_chipmunk_module.__file__)
# pymunk.batch's record iterators, get then set: addresses of this process, so passed to the kernels as
# arguments (a cached kernel must not hold them).
_ITERATORS = np.array(
    [ctypes.cast(getattr(_LIB, f"pmSpaceBody{kind}IteratorFuncBatched"), ctypes.c_void_p).value
     for kind in ("Get", "Set")],
    dtype=np.uint64,
)  # fmt: skip
_GET, _SET = 0, 1
# The physics share of the timings is measured inside the kernel (CLOCK_MONOTONIC, as perf_counter).
_clock_gettime = types.ExternalFunction("clock_gettime", types.int32(types.int32, types.uint64))
_CLOCK_MONOTONIC = time.CLOCK_MONOTONIC  # the platform's number for it

if (
    [(name, ffi.offsetof("pmFloatArray", name)) for name in ("num", "max", "arr")]
    != [("num", 0), ("max", 4), ("arr", 8)]
    or [(name, ffi.offsetof("pmBatchedData", name)) for name in ("intArray", "floatArray", "fields")]
    != [("intArray", 0), ("floatArray", 8), ("fields", 16)]
    or ffi.sizeof("pmIntArray") != 16
    or ffi.sizeof("cpFloat") != 8
):
    raise ImportError("this pymunk lays out its batch structs differently; neatm.sim.native needs updating")

#: The record set of pymunk.batch's structs (index of their first axis): a body's whole state.
_STATE = 0
#: No friction switches (``advance``), no poses kept (``state``).
_NO_SWITCH = np.zeros((0, 0), dtype=bool)
_NO_POSES = np.zeros((0, 0, 3))
#: No drive (``read``: the state only).
_NO_DRIVE, _NO_SPIN = np.zeros((0, 0, 2)), np.zeros((0, 0))
#: No force beside the velocities (``advance``).
_NO_FORCE = np.zeros((0, 0, 3))
_NO_LIMITS = np.zeros((0, 0))
#: Byte offsets in Chipmunk's ``struct cpBody`` (chipmunk_structs.h: two function pointers, m, m_inv, i,
#: i_inv, cog, then p, v, f, a, w, t and the transform a, b, c, d, tx, ty); checked below.
_P, _V, _F, _ANGLE, _SPIN, _TORQUE, _TRANSFORM = 64, 80, 96, 112, 120, 128, 136
#: ... the centre of gravity (body frame), and after the transform and the user data the bias velocity and
#: spin, which Chipmunk adds to the next position update (sim.physics.box2d_positions reads them).
_COG, _V_BIAS, _W_BIAS = 48, 192, 208
#: ... and in ``struct cpConstraint`` (its class, space, a, b, next_a, next_b, then maxForce); checked below.
_MAX_FORCE = 48
#: Where a body's angle, position, velocity and spin lie in its record (pymunk.batch's packing).
_REC_X, _REC_Y, _REC_ANGLE = (int(c) for c in STATE_COLUMNS[:3])


@intrinsic
def _load(typingctx, address, offset):
    """The float64 ``offset`` bytes past ``address``."""

    def codegen(context, builder, signature, args):
        pointer = builder.inttoptr(builder.add(args[0], args[1]), ir.DoubleType().as_pointer())
        return builder.load(pointer)

    return types.float64(address, offset), codegen


@intrinsic
def _store(typingctx, address, offset, value):
    """Writes the float64 ``value`` ``offset`` bytes past ``address``."""

    def codegen(context, builder, signature, args):
        pointer = builder.inttoptr(builder.add(args[0], args[1]), ir.DoubleType().as_pointer())
        builder.store(args[2], pointer)
        return context.get_dummy_value()

    return types.void(address, offset, value), codegen


@njit(cache=True, inline="always")
def _read_body(body, record):
    """A body's record as pymunk.batch's get iterator makes it: cpBodyGetAngle, cpBodyGetPosition (the
    transform's image of the origin, with its arithmetic), cpBodyGetVelocity, cpBodyGetAngularVelocity."""
    t = _TRANSFORM
    record[_REC_ANGLE] = _load(body, _ANGLE)
    record[_REC_X] = _load(body, t) * 0.0 + _load(body, t + 16) * 0.0 + _load(body, t + 32)
    record[_REC_Y] = _load(body, t + 8) * 0.0 + _load(body, t + 24) * 0.0 + _load(body, t + 40)
    record[_VEL] = _load(body, _V)
    record[_VEL + 1] = _load(body, _V + 8)
    record[_VEL + 2] = _load(body, _SPIN)


@njit(cache=True)
def _probe(body, values):
    """What the kernels read from a body and then write to it (the import-time check)."""
    out = np.zeros(_STRIDE + 3)
    _read_body(body, out)
    out[_STRIDE], out[_STRIDE + 1], out[_STRIDE + 2] = (
        _load(body, _F),
        _load(body, _F + 8),
        _load(body, _TORQUE),
    )
    _store(body, _V, values[0])
    _store(body, _V + 8, values[1])
    _store(body, _SPIN, values[2])
    _store(body, _F, values[3])
    _store(body, _F + 8, values[4])
    _store(body, _TORQUE, values[5])
    return out


@njit(cache=True)
def _load_position(body):
    """A body's p and a (sim.physics.kick_keeps_positions writes them; the import-time check)."""
    return _load(body, _P), _load(body, _P + 8), _load(body, _ANGLE)


@njit(cache=True)
def _rotation_error(body):
    """How far the cosine and sine of a body's angle in its transform are from numba's (0: the same)."""
    angle = _load(body, _ANGLE)
    return abs(_load(body, _TRANSFORM) - math.cos(angle)) + abs(_load(body, _TRANSFORM + 8) - math.sin(angle))


@njit(cache=True)
def _probe_joint(joint, value):
    """A joint's force limit as the kernels read it, then ``value`` written there."""
    out = _load(joint, _MAX_FORCE)
    _store(joint, _MAX_FORCE, value)
    return out


def _check_layouts() -> None:
    body = pymunk.Body(1.5, 2.5)
    body.position, body.angle = (0.375, -1.625), 0.8125
    body.velocity, body.angular_velocity = (2.25, -3.75), -4.5
    body.force, body.torque = (5.125, -6.875), 7.25
    record = np.zeros(_STRIDE + 3)
    record[[_REC_X, _REC_Y, _REC_ANGLE]] = *body.position, body.angle
    record[_VEL : _VEL + 3] = *body.velocity, body.angular_velocity
    record[_STRIDE:] = *body.force, body.torque
    written = np.array([-1.25, 1.75, 3.5, -8.5, 9.75, -10.25])
    read = _probe(_address(body._body), written)
    if read.tobytes() != record.tobytes() or [
        *body.velocity,
        body.angular_velocity,
        *body.force,
        body.torque,
    ] != list(written):
        raise ImportError("this pymunk lays out its cpBody differently; neatm.sim.native needs updating")
    # The transform's rotation is Chipmunk's cos and sin of the angle (cpvforangle); the kernels read it
    # for numba's, which must be the same library's values.
    for angle in np.linspace(-40.0, 40.0, 2001):
        body.angle = float(angle)
        if _rotation_error(_address(body._body)) != 0.0:
            raise ImportError("Chipmunk's cos and sin differ from numba's; neatm.sim.native needs updating")
    if _load_position(_address(body._body)) != (*body.position, body.angle):
        raise ImportError("this pymunk lays out its cpBody differently; neatm.sim.native needs updating")
    _check_bias()
    joint = pymunk.PivotJoint(body, pymunk.Body(1.0, 1.0), (0, 0))
    joint.max_force = 11.5
    if _probe_joint(_address(joint._constraint), 12.25) != 11.5 or joint.max_force != 12.25:
        raise ImportError(
            "this pymunk lays out its cpConstraint differently; neatm.sim.native needs updating"
        )


@njit(cache=True)
def _load_bias(body):
    """A body's bias velocity and spin, and its centre of gravity (the import-time check)."""
    return _load(body, _V_BIAS), _load(body, _V_BIAS + 8), _load(body, _W_BIAS), _load(body, _COG), _load(
        body, _COG + 8
    )


def _check_bias() -> None:
    """Chipmunk's position update is p + (v + v_bias) dt (cpBodyUpdatePosition): a body pushed out of a
    wall by the contact bias moves by exactly what its velocity and the bias read here say."""
    space = pymunk.Space()
    space.add(pymunk.Segment(space.static_body, (-5, 0), (5, 0), 0.5))
    body = pymunk.Body(1.0, 1.0)
    body.position, body.angle = (0.25, 0.625), 0.3
    shape = pymunk.Poly.create_box(body, (0.5, 0.5))
    space.add(body, shape)
    space.step(0.1)
    bx, by, bw, cx, cy = _load_bias(_address(body._body))
    (px, py), a, (vx, vy), w = body.position, body.angle, body.velocity, body.angular_velocity
    space.step(0.1)
    expected = (px + (vx + bx) * 0.1, py + (vy + by) * 0.1, a + (w + bw) * 0.1)
    if by <= 0.0 or (cx, cy) != (0.0, 0.0) or (*body.position, body.angle) != expected:
        raise ImportError("this pymunk lays out its cpBody differently; neatm.sim.native needs updating")


def _address(cdata) -> int:
    return int(ffi.cast("uintptr_t", cdata))


_check_layouts()


class NativeWorlds:
    """The pymunk spaces of a batch's worlds (same bodies, same order), driven, stepped and read in bulk.

    ``records`` (W, rows, 6) holds every body's state in pymunk.batch's packing after ``read`` or
    ``advance`` (rows: pymunk.batch's order, robots, resources, control bodies, the static body).
    """

    def __init__(self, worlds: Sequence[World]):
        n_worlds, rows = len(worlds), worlds[0].n_bodies
        self.n_bodies = rows
        self.bodies = np.zeros((n_worlds, rows), dtype=np.uint64)
        for w, world in enumerate(worlds):
            ordered = [*world.robots, *world.resources, *world.controls, world.space.static_body]
            if len(ordered) != rows:
                raise RuntimeError("pymunk.batch rows are not robots, resources, controls, static body")
            self.bodies[w] = [_address(body._body) for body in ordered]
        # Two rows more than needed, so that pymunk.batch's iterators never grow them.
        self.records = np.zeros((n_worlds, rows + 2, _STRIDE))
        #: Each body's cos and sin of its angle, as Chipmunk computed them for its transform (read with
        #: the records): what math.cos and math.sin give, without computing them again.
        self.rotations = np.zeros((n_worlds, rows, 2))
        # pmFloatArray (num, max: int32; arr: pointer) and pmBatchedData (intArray, floatArray: pointers;
        # fields: int) per world; one empty pmIntArray (no BODY_ID field is ever asked for).
        self._arrays = np.zeros((1, n_worlds, 2), dtype=np.int64)
        self._data = np.zeros((1, n_worlds, 3), dtype=np.int64)
        self._ints = np.zeros(2, dtype=np.int64)
        self._ints_storage = np.zeros(1, dtype=np.uint64)
        self._ints[1] = self._ints_storage.ctypes.data
        self._counts = self._arrays.view(np.int32).reshape(1, n_worlds, 4)  # [..., 0] num, [..., 1] max
        for w in range(n_worlds):
            self._counts[_STATE, w, 1] = self.records[w].size
            self._arrays[_STATE, w, 1] = self.records[w].ctypes.data
            self._data[_STATE, w] = (
                self._ints.ctypes.data,
                self._arrays[_STATE, w].ctypes.data,
                _STATE_FIELDS.value,
            )
        self.spaces = np.array([_address(world.space._space) for world in worlds], dtype=np.uint64)
        self._data_addresses = np.array([[d.ctypes.data for d in self._data[_STATE]]], dtype=np.uint64)
        # The ground-friction joints (``World.ground``) whose force limits advance switches.
        self.pivots = np.zeros((n_worlds, len(worlds[0].ground)), dtype=np.uint64)
        self.gears = np.zeros_like(self.pivots)
        for w, world in enumerate(worlds):
            for k, (pivot, gear) in enumerate(world.ground):
                self.pivots[w, k], self.gears[w, k] = _address(pivot._constraint), _address(gear._constraint)
        self.friction_limits = worlds[0].friction_limits
        #: Per world, whether the last ``state`` found a value that is not finite.
        self.non_finite = np.zeros(n_worlds, dtype=bool)
        self._clock = np.zeros(2, dtype=np.int64)
        everything = np.arange(n_worlds)
        _iterate(self.spaces, _ITERATORS[_GET], everything, self._counts, self._data_addresses)
        if np.any(self._counts[_STATE, :, 0] != rows * _STRIDE) or np.any(
            self._arrays[_STATE, :, 1] != [r.ctypes.data for r in self.records]
        ):
            raise RuntimeError("pymunk.batch did not fill the state records in place")
        by_iterator = self.records.copy()
        self.read(everything)
        if self.records.tobytes() != by_iterator.tobytes():
            raise RuntimeError("the bodies' state read from their memory is not pymunk.batch's")

    def read(self, worlds: np.ndarray) -> None:
        """Every body's state of ``worlds`` into ``records`` (and ``rotations``)."""
        _advance(
            self.bodies, self.spaces, worlds, self.records, self.rotations, _NO_DRIVE, _NO_SPIN,
            0, 0, np.inf, False, 0, 0.0, False, _NO_SWITCH, _NO_SWITCH, self.pivots, self.gears,
            self.friction_limits, self._clock, False, _NO_FORCE, False, False, _NO_LIMITS, False,
            NO_POSITIONS,
        )  # fmt: skip

    def advance(
        self,
        worlds: np.ndarray,
        drive: np.ndarray,
        spin: np.ndarray,
        driven: int,
        force: bool,
        spin_cap: float,
        substeps: int,
        dt: float,
        changed: np.ndarray | None = None,
        kinetic: np.ndarray | None = None,
        also_force: np.ndarray | None = None,
        keep_positions: bool = False,
        joint_limits: np.ndarray | None = None,
        positions: PositionArrays | None = None,
    ) -> float:
        """One control step of ``worlds``: switch the ground friction, write the drive, take ``substeps``
        physics steps, read back.

        ``drive`` (W, R, 2) and ``spin`` (W, R) go into the rows from ``driven`` on: as forces and torques
        with ``force`` (the robots' rows; every other body's are 0, as Chipmunk clears them after each
        step), else as velocities, the spin capped at ``spin_cap`` (the control bodies' rows). Every other
        body keeps the velocity ``read`` found (the records mirror the bodies between steps), its spin
        capped: only a body whose spin exceeds the cap is written, so the bodies untouched wait for the
        physics step itself to bring them into the caches.
        With ``changed``, ground-tied body k of world w first gets its kinetic (``kinetic[w, k]``) or
        static limits (``World.friction_limits``) wherever ``changed[w, k]``.
        With ``also_force`` (W, rows, 3), velocities (not ``force``) and each driven row also gets that
        force and torque (sim.physics.kick_before_solve); with ``keep_positions`` each body so written is
        first moved back by what the change of its velocity adds to the step's position update
        (sim.physics.kick_keeps_positions). With ``joint_limits`` (W, ground-tied bodies) each
        ground-tied body's pivot first gets that force limit
        (sim.physics.friction_between_contacts). With ``positions`` (``positions.PositionArrays``), after
        the physics steps each robot's and resource's position and angle get Box2D's position correction
        (``positions.correct``; sim.physics.box2d_positions).
        Returns the seconds spent in the physics steps themselves.
        """
        switching = changed is not None
        if not switching:
            changed = kinetic = _NO_SWITCH
        return _advance(
            self.bodies, self.spaces, worlds, self.records, self.rotations, drive, spin, driven,
            drive.shape[1], spin_cap, force, substeps, dt, switching, changed, kinetic, self.pivots,
            self.gears, self.friction_limits, self._clock, also_force is not None,
            _NO_FORCE if also_force is None else also_force, keep_positions,
            joint_limits is not None, _NO_LIMITS if joint_limits is None else joint_limits,
            positions is not None, NO_POSITIONS if positions is None else positions,
        )  # fmt: skip

    def replay(self, worlds: np.ndarray, substeps: int, dt: float) -> None:
        """Every body of ``worlds`` set to its row of ``records`` (one bulk write with pymunk.batch's set
        iterator), then ``substeps`` physics steps of ``dt``: bare pymunk, no drive, friction switch or
        read back (benchmarks/evaluator.py's shadow worlds)."""
        _replay(self.spaces, _ITERATORS[_SET], worlds, self._counts, self._data_addresses, substeps, dt)

    def state(self, worlds: np.ndarray, out: np.ndarray, poses: np.ndarray | None = None) -> int:
        """x, y, angle, vx, vy, spin (``out.shape[2]`` is 6) of the first ``out.shape[1]`` bodies (robots,
        then resources) into ``out``; with ``poses`` (W, bodies, 3), out's poses are first copied there. A
        value that is not finite is set to 0 and its world marked in ``non_finite``; returns how many
        worlds were."""
        keep = poses is not None
        return _gather(worlds, self.records, out, keep, poses if keep else _NO_POSES, self.non_finite)


@njit(cache=True)
def _now(clock) -> float:
    _clock_gettime(_CLOCK_MONOTONIC, clock.ctypes.data)
    return clock[0] + 1e-9 * clock[1]


@njit(cache=True)
def _iterate(spaces, iterator, worlds, counts, data):
    """pymunk.batch's ``iterator`` over every body of ``worlds``, on their whole records."""
    for w in worlds:
        counts[_STATE, w, 0] = 0
        _each_body(spaces[w], iterator, data[_STATE, w])


@njit(cache=True)
def _replay(spaces, iterator, worlds, counts, data, substeps, dt):
    """pymunk.batch's ``iterator`` over every body of ``worlds`` (the set one: the records written in),
    then ``substeps`` steps."""
    for w in worlds:
        counts[_STATE, w, 0] = 0
        _each_body(spaces[w], iterator, data[_STATE, w])
        for _ in range(substeps):
            _space_step(spaces[w], dt)


@njit(cache=True)
def _advance(
    bodies, spaces, worlds, records, rotations, drive, spin, driven, n_driven, spin_cap, force, substeps, dt,
    switching, changed, kinetic, pivots, gears, limits, clock, with_force, also_force, keep_positions,
    with_limits, joint_limits, with_positions, positions,
):  # fmt: skip
    physics = 0.0
    rows = bodies.shape[1]
    for w in worlds:
        if with_limits:  # (the gears are not in the space then: the drive kernel does the spin)
            for k in range(joint_limits.shape[1]):
                _store(pivots[w, k], _MAX_FORCE, joint_limits[w, k])
        if switching:
            for k in range(changed.shape[1]):
                if changed[w, k]:
                    moving = 1 if kinetic[w, k] else 0
                    _store(pivots[w, k], _MAX_FORCE, limits[k, moving, 0])  # cpConstraintSetMaxForce
                    _store(gears[w, k], _MAX_FORCE, limits[k, moving, 1])
        for b in range(driven, driven + n_driven):
            vx, vy, om = drive[w, b - driven, 0], drive[w, b - driven, 1], spin[w, b - driven]
            if force:  # cpBodySetForce, cpBodySetTorque
                _store(bodies[w, b], _F, vx)
                _store(bodies[w, b], _F + 8, vy)
                _store(bodies[w, b], _TORQUE, om)
            else:  # cpBodySetVelocity, cpBodySetAngularVelocity, the spin capped as np.clip (NaN stays)
                _store(bodies[w, b], _V, vx)
                _store(bodies[w, b], _V + 8, vy)
                if om > spin_cap:
                    om = spin_cap
                elif om < -spin_cap:
                    om = -spin_cap
                if keep_positions:  # Chipmunk moves a body before it solves: with the velocity it had
                    body, record = bodies[w, b], records[w, b]
                    _store(body, _P, _load(body, _P) - (vx - record[_VEL]) * dt)
                    _store(body, _P + 8, _load(body, _P + 8) - (vy - record[_VEL + 1]) * dt)
                    _store(body, _ANGLE, _load(body, _ANGLE) - (om - record[_VEL + 2]) * dt)
                _store(bodies[w, b], _SPIN, om)
                if with_force:
                    _store(bodies[w, b], _F, also_force[w, b - driven, 0])
                    _store(bodies[w, b], _F + 8, also_force[w, b - driven, 1])
                    _store(bodies[w, b], _TORQUE, also_force[w, b - driven, 2])
        for b in range(rows):  # every other body keeps its velocity (as read), its spin capped
            if (force or not driven <= b < driven + n_driven) and abs(records[w, b, _VEL + 2]) > spin_cap:
                _store(bodies[w, b], _SPIN, spin_cap if records[w, b, _VEL + 2] > 0.0 else -spin_cap)
        if substeps > 0:
            start = _now(clock)
            for _ in range(substeps):
                _space_step(spaces[w], dt)
            physics += _now(clock) - start
        for b in range(rows):
            _read_body(bodies[w, b], records[w, b])
            rotations[w, b, 0] = _load(bodies[w, b], _TRANSFORM)
            rotations[w, b, 1] = _load(bodies[w, b], _TRANSFORM + 8)
        if with_positions and substeps > 0:  # (after the reads: see _box2d_positions)
            _box2d_positions(bodies[w], positions, dt, w)
    return physics


@njit(cache=True)
def _box2d_positions(bodies, positions, dt, w):
    """sim.physics.box2d_positions: Box2D's position correction of one world's robots and resources, added
    to their positions (cpBody p, a and the transform, as cpBodySetTransform makes it with the centre of
    gravity at the body's origin, checked at import) after the records were read: pymunk's positions lag
    Box2D's by a step, so the records hold where Box2D's step began, which is where its contacts, and so
    the original's sensors and pickup sensor, see the bodies; the correction belongs to the end of Box2D's
    step, which pymunk's next move reaches."""
    pos, vel = positions.pose, positions.velocity
    for b in range(pos.shape[0]):
        body = bodies[b]
        pos[b, 0], pos[b, 1], pos[b, 2] = _load(body, _P), _load(body, _P + 8), _load(body, _ANGLE)
        vel[b, 0] = _load(body, _V) + _load(body, _V_BIAS)
        vel[b, 1] = _load(body, _V + 8) + _load(body, _V_BIAS + 8)
        vel[b, 2] = _load(body, _SPIN) + _load(body, _W_BIAS)
    p = positions
    delta = p.delta
    correct(pos, vel, dt, p.inv_mass, p.inv_inertia, p.n_robots, p.radius, p.halves, p.skin, p.arena, p.ci,
            p.cf, delta)  # fmt: skip
    for b in range(pos.shape[0]):
        if delta[b, 0] == 0.0 and delta[b, 1] == 0.0 and delta[b, 2] == 0.0:
            continue
        body = bodies[b]
        x, y, angle = pos[b, 0] + delta[b, 0], pos[b, 1] + delta[b, 1], pos[b, 2] + delta[b, 2]
        _store(body, _P, x)
        _store(body, _P + 8, y)
        _store(body, _ANGLE, angle)
        c, s = math.cos(angle), math.sin(angle)
        _store(body, _TRANSFORM, c)
        _store(body, _TRANSFORM + 8, s)
        _store(body, _TRANSFORM + 16, -s)
        _store(body, _TRANSFORM + 24, c)
        _store(body, _TRANSFORM + 32, x)
        _store(body, _TRANSFORM + 40, y)
    if p.mark:  # sim.physics.rest_only_untouched
        mark_touching(pos, vel, delta, dt, p.n_robots, p.radius, p.halves, p.skin, p.arena, p.ci, p.cf,
                      p.touching[w])  # fmt: skip


@njit(cache=True)
def _gather(worlds, records, out, keep, poses, non_finite):
    bad = 0
    for w in worlds:
        if keep:  # the poses before this step, for stale contacts
            for b in range(out.shape[1]):
                for c in range(POSE_WIDTH):
                    poses[w, b, c] = out[w, b, c]
        finite = True
        for b in range(out.shape[1]):
            record = records[w, b]
            x, y, angle = record[_REC_X], record[_REC_Y], record[_REC_ANGLE]
            vx, vy, spin = record[_VEL], record[_VEL + 1], record[_VEL + 2]
            if not np.isfinite(x + y + angle + vx + vy + spin):  # rare (or an overflow): which ones
                for value in (x, y, angle, vx, vy, spin):
                    finite = finite and np.isfinite(value)
                x, y, angle = _finite(x), _finite(y), _finite(angle)
                vx, vy, spin = _finite(vx), _finite(vy), _finite(spin)
            out[w, b, X], out[w, b, Y], out[w, b, ANGLE] = x, y, angle
            out[w, b, VX], out[w, b, VY], out[w, b, SPIN] = vx, vy, spin
        non_finite[w] = not finite
        bad += not finite
    return bad


@njit(cache=True, inline="always")
def _finite(value):
    return value if np.isfinite(value) else 0.0
