"""Every world of a batch driven, stepped and read in one compiled call, through Chipmunk's own functions.

A control step's per-world physics work is a handful of C calls: write the drive's velocities (or forces)
into the bodies, take the physics steps, read every body's state back, switch the ground friction of the
bodies that started or stopped moving. Made from Python (pymunk's wrappers, a numpy copy or two and a
method call each) it cost more than the physics itself of a 0.1 s step. Here numba kernels make the same
calls with the same values in the same order, over all live worlds, so the results are pymunk's Python
API's bit for bit:

- the functions are the ones pymunk loaded (its Chipmunk library, through ctypes, which numba calls from
  compiled code): ``cpSpaceStep``, ``cpSpaceEachBody`` with pymunk.batch's own record iterators (the same
  packing as ``pymunk.batch.get_space_bodies`` / ``set_space_bodies``), ``cpConstraintSetMaxForce``;
- the records are numpy arrays, handed to those iterators through pymunk.batch's structs
  (``pmBatchedData``, ``pmFloatArray``) laid out in numpy memory, two rows larger than needed so that the
  iterators never grow them (they would ``realloc`` numpy's memory).

Nothing here adds or removes bodies, joints or shapes (attach and release stay pymunk calls between
steps), and sleeping stays off: it reorders the batch rows, and every write wakes the bodies it sets.
The layouts are checked at import, as ``physics.py`` checks pymunk.batch's record packing.
"""

from __future__ import annotations

import ctypes
import time
from collections.abc import Sequence

import llvmlite.binding as llvm
import numpy as np
import pymunk._chipmunk as _chipmunk_module
from numba import njit, types
from pymunk._chipmunk import ffi

from .physics import _FORCE_FIELDS, _STATE_FIELDS, _STRIDE, _VEL, _VELOCITY_FIELDS, STATE_COLUMNS, World

# Chipmunk's functions, by name, from the library pymunk loaded (the same code and data), made visible to
# numba's linker so that the kernels call them directly and can be cached on disk. Pointers go as 64-bit
# integers, as they are passed on every platform pymunk wheels exist for.
llvm.load_library_permanently(_chipmunk_module.__file__)
_space_step = types.ExternalFunction("cpSpaceStep", types.void(types.uint64, types.float64))
_each_body = types.ExternalFunction("cpSpaceEachBody", types.void(types.uint64, types.uint64, types.uint64))
_set_max_force = types.ExternalFunction("cpConstraintSetMaxForce", types.void(types.uint64, types.float64))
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

#: The three record sets a world exchanges with pymunk: its state (read), velocities and forces (written).
_STATE, _VELOCITY, _FORCE = 0, 1, 2
#: No friction switches (``advance``), no poses kept (``state``).
_NO_SWITCH = np.zeros((0, 0), dtype=bool)
_NO_POSES = np.zeros((0, 0, 3))


def _address(cdata) -> int:
    return int(ffi.cast("uintptr_t", cdata))


class NativeWorlds:
    """The pymunk spaces of a batch's worlds (same bodies, same order), driven, stepped and read in bulk.

    ``records`` (W, rows, 6) holds every body's state in pymunk.batch's packing after ``read`` or
    ``advance``; ``velocities`` and ``forces`` (W, rows, 3) are what ``advance`` writes.
    """

    def __init__(self, worlds: Sequence[World]):
        n_worlds, rows = len(worlds), worlds[0].n_bodies
        self.n_bodies = rows
        self.records = np.zeros((n_worlds, rows + 2, _STRIDE))
        self.velocities = np.zeros((n_worlds, rows + 2, 3))
        self.forces = np.zeros((n_worlds, rows + 2, 3))
        # pmFloatArray (num, max: int32; arr: pointer) and pmBatchedData (intArray, floatArray: pointers;
        # fields: int) per record set and world; one empty pmIntArray (no BODY_ID field is ever asked for).
        self._arrays = np.zeros((3, n_worlds, 2), dtype=np.int64)
        self._data = np.zeros((3, n_worlds, 3), dtype=np.int64)
        self._ints = np.zeros(2, dtype=np.int64)
        self._ints_storage = np.zeros(1, dtype=np.uint64)
        self._ints[1] = self._ints_storage.ctypes.data
        self._counts = self._arrays.view(np.int32).reshape(3, n_worlds, 4)  # [..., 0] num, [..., 1] max
        for kind, (target, fields) in enumerate(
            ((self.records, _STATE_FIELDS), (self.velocities, _VELOCITY_FIELDS), (self.forces, _FORCE_FIELDS))
        ):
            for w in range(n_worlds):
                self._counts[kind, w, 1] = target[w].size
                self._arrays[kind, w, 1] = target[w].ctypes.data
                array = self._arrays[kind, w].ctypes.data
                self._data[kind, w] = (self._ints.ctypes.data, array, fields.value)
        self.spaces = np.array([_address(world.space._space) for world in worlds], dtype=np.uint64)
        self._data_addresses = np.array(
            [[self._data[kind, w].ctypes.data for w in range(n_worlds)] for kind in range(3)], dtype=np.uint64
        )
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
        self.read(np.arange(n_worlds))
        if np.any(self._counts[_STATE, :, 0] != rows * _STRIDE) or np.any(
            self._arrays[_STATE, :, 1] != [r.ctypes.data for r in self.records]
        ):
            raise RuntimeError("pymunk.batch did not fill the state records in place")

    def read(self, worlds: np.ndarray) -> None:
        """Every body's state of ``worlds`` into ``records``."""
        _advance(
            self.spaces, _ITERATORS, worlds, self._counts, self._data_addresses, self.records,
            self.velocities, self.forces, np.zeros((0, 0, 2)), np.zeros((0, 0)), 0, 0, np.inf, False, False,
            0, 0.0, _NO_SWITCH, _NO_SWITCH, self.pivots, self.gears, self.friction_limits, self._clock,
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
    ) -> float:
        """One control step of ``worlds``: switch the ground friction, write the drive, take ``substeps``
        physics steps, read back.

        ``drive`` (W, R, 2) and ``spin`` (W, R) go into the rows from ``driven`` on: as forces and torques
        with ``force`` (the robots' rows; pymunk clears them after each step), else as velocities (the
        control bodies' rows). Every other body gets back the velocity ``read`` found, its spin capped at
        ``spin_cap``; with ``force`` velocities are written only in a world where a spin exceeds the cap.
        With ``changed``, ground-tied body k of world w first gets its kinetic (``kinetic[w, k]``) or
        static limits (``World.friction_limits``) wherever ``changed[w, k]``.
        Returns the seconds spent in the physics steps themselves.
        """
        write_velocity = not force or np.isfinite(spin_cap)
        if changed is None:
            changed = kinetic = _NO_SWITCH
        return _advance(
            self.spaces, _ITERATORS, worlds, self._counts, self._data_addresses, self.records,
            self.velocities, self.forces, drive, spin, driven, drive.shape[1], spin_cap, write_velocity,
            force, substeps, dt, changed, kinetic, self.pivots, self.gears, self.friction_limits, self._clock,
        )  # fmt: skip

    def state(self, worlds: np.ndarray, out: np.ndarray, poses: np.ndarray | None = None) -> int:
        """x, y, angle, vx, vy, spin of the first ``out.shape[1]`` bodies (robots, then resources) into
        ``out``; with ``poses`` (W, bodies, 3), out's poses are first copied there. A value that is not
        finite is set to 0 and its world marked in ``non_finite``; returns how many worlds were."""
        return _gather(
            worlds, self.records, STATE_COLUMNS, out, _NO_POSES if poses is None else poses, self.non_finite
        )


@njit(cache=True)
def _now(clock) -> float:
    _clock_gettime(_CLOCK_MONOTONIC, clock.ctypes.data)
    return clock[0] + 1e-9 * clock[1]


@njit(cache=True)
def _advance(
    spaces, iterators, worlds, counts, data, records, velocities, forces, drive, spin, driven, n_driven,
    spin_cap, write_velocity, force, substeps, dt, changed, kinetic, pivots, gears, limits, clock,
):  # fmt: skip
    physics = 0.0
    rows = velocities.shape[1] - 2
    for w in worlds:
        if changed.shape[0] > 0:
            for k in range(changed.shape[1]):
                if changed[w, k]:
                    moving = 1 if kinetic[w, k] else 0
                    _set_max_force(pivots[w, k], limits[k, moving, 0])
                    _set_max_force(gears[w, k], limits[k, moving, 1])
        if force:
            for r in range(n_driven):
                forces[w, driven + r, 0] = drive[w, r, 0]
                forces[w, driven + r, 1] = drive[w, r, 1]
                forces[w, driven + r, 2] = spin[w, r]
            counts[_FORCE, w, 0] = 0
            _each_body(spaces[w], iterators[_SET], data[_FORCE, w])
        write = write_velocity
        if force and write:  # the force drive writes velocities only where a spin is capped (or NaN)
            write = False
            for b in range(rows):
                write = write or not abs(records[w, b, _VEL + 2]) <= spin_cap
        if write:
            for b in range(rows):
                for c in range(3):
                    velocities[w, b, c] = records[w, b, _VEL + c]
            if not force:
                for r in range(n_driven):
                    velocities[w, driven + r, 0] = drive[w, r, 0]
                    velocities[w, driven + r, 1] = drive[w, r, 1]
                    velocities[w, driven + r, 2] = spin[w, r]
            for b in range(rows):  # as np.clip: NaN stays NaN
                if velocities[w, b, 2] > spin_cap:
                    velocities[w, b, 2] = spin_cap
                elif velocities[w, b, 2] < -spin_cap:
                    velocities[w, b, 2] = -spin_cap
            counts[_VELOCITY, w, 0] = 0
            _each_body(spaces[w], iterators[_SET], data[_VELOCITY, w])
        if substeps > 0:
            start = _now(clock)
            for _ in range(substeps):
                _space_step(spaces[w], dt)
            physics += _now(clock) - start
        counts[_STATE, w, 0] = 0
        _each_body(spaces[w], iterators[_GET], data[_STATE, w])
    return physics


@njit(cache=True)
def _gather(worlds, records, columns, out, poses, non_finite):
    bad = 0
    for w in worlds:
        if poses.shape[0] > 0:
            for b in range(out.shape[1]):
                for c in range(3):
                    poses[w, b, c] = out[w, b, c]
        finite = True
        for b in range(out.shape[1]):
            for c in range(out.shape[2]):
                value = records[w, b, columns[c]]
                if not np.isfinite(value):
                    finite, value = False, 0.0
                out[w, b, c] = value
        non_finite[w] = not finite
        bad += not finite
    return bad
