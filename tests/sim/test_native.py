"""The compiled physics path (neatm.sim.native) is pymunk's Python API bit for bit: the same episodes
stepped once through it and once through pymunk's own attributes and Space.step give the same state."""

import math

import numpy as np
import pymunk.batch as pb
import pytest

from neatm.sim import KHEPERA, WorldBatch, task_for
from neatm.sim.physics import _STATE_FIELDS, _STRIDE
from neatm.sim.presets import world_config

WORLDS = {
    "report": world_config("report"),
    "original": world_config("original"),
    # spins capped often, with either drive
    "report, capped": world_config("report", physics={"max_rotation": 0.01}),
    "original, capped": world_config("original", physics={"max_rotation": 0.01}),
}


def python_advance(batch: WorldBatch, capped: list[int]):
    """NativeWorlds.advance made of pymunk attribute writes and Space.step, world by world (``capped``
    counts the spins it caps)."""

    def advance(
        worlds, drive, spin, driven, force, spin_cap, substeps, dt, changed=None, kinetic=None,
        also_force=None, keep_positions=False, joint_limits=None,
    ):  # fmt: skip
        # (no preset kicks before the solve or moves friction between the contacts)
        assert also_force is None and not keep_positions and joint_limits is None
        limits = batch.worlds[0].friction_limits
        for w in worlds:
            world = batch.worlds[w]
            for k in np.flatnonzero(changed[w]) if changed is not None else ():
                for joint, limit in zip(world.ground[k], limits[k, int(kinetic[w, k])], strict=True):
                    joint.max_force = float(limit)
            bodies = [*world.robots, *world.resources, *world.controls, world.space.static_body]
            for r, body in enumerate(bodies[driven : driven + drive.shape[1]]):
                if force:
                    body.force, body.torque = tuple(drive[w, r]), float(spin[w, r])
                else:
                    body.velocity = tuple(drive[w, r])
                    body.angular_velocity = float(np.clip(spin[w, r], -spin_cap, spin_cap))
                    capped[0] += abs(spin[w, r]) > spin_cap
            for b, body in enumerate(bodies):
                if (force or not driven <= b < driven + drive.shape[1]) and abs(
                    body.angular_velocity
                ) > spin_cap:
                    body.angular_velocity = math.copysign(spin_cap, body.angular_velocity)
                    capped[0] += 1
            for _ in range(substeps):
                world.space.step(dt)
        batch._physics.read(worlds)
        return 0.0

    return advance


def records(batch: WorldBatch, w: int) -> np.ndarray:
    buffer = pb.Buffer()
    pb.get_space_bodies(batch.worlds[w].space, _STATE_FIELDS, buffer)
    return np.frombuffer(buffer.float_buf(), dtype=np.float64).reshape(-1, _STRIDE)


@pytest.mark.parametrize("name", list(WORLDS))
def test_native_stepping_is_pymunks_python_api(name):
    sim = WORLDS[name]
    make = lambda: WorldBatch([KHEPERA] * 3, [5, 6, 7], task_for("exp3", max_steps=60), sim)  # noqa: E731
    native, python = make(), make()
    capped = [0]
    python._physics.advance = python_advance(python, capped)
    rng = np.random.default_rng(1)
    for _ in range(60):
        commands = rng.uniform(-1, 1, (3, native.n_robots, 2))
        for batch in (native, python):
            batch.observe()
            batch.act(commands)
            batch.step()
        np.testing.assert_array_equal(native._state, python._state)
        np.testing.assert_array_equal(native.attached, python.attached)
    for w in range(3):  # the records are pymunk.batch's, the rotations Chipmunk's cos and sin
        rows = native._physics.n_bodies
        assert native._physics.records[w, :rows].tobytes() == records(native, w).tobytes()
        angles = native._physics.records[w, :rows, 0]
        turns = [[math.cos(a), math.sin(a)] for a in angles]
        assert native._physics.rotations[w].tolist() == turns
    assert (capped[0] > 0) == ("capped" in name)
