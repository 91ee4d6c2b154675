"""Naive sensing for the benchmarks' baselines: every cone read by pymunk queries, robot by robot.

Exact, like the compiled kernel (``neatm/sim/sensors.py``), so that a baseline built on it does the same
work as the batched code: ``benchmarks/evaluator.py`` checks that the readings agree.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from neatm.sim import Morphology, SensorType, SimConfig


def pymunk_cone(space, apex, axis: float, half: float, reach: float, own: pymunk.ShapeFilter) -> float:
    """Distance to the nearest point of any shape inside one cone, by pymunk queries (inf: nothing).

    The same rule as the compiled kernel (neatm/sim/sensors.py): for a convex shape, the nearest point in
    the cone is the shape's own nearest point if that lies in the cone, else a first hit along one of the
    cone's two edge rays. Candidates come from a shape query with a kite that covers the cone.
    """
    ax, ay = apex
    tip = reach / math.cos(half)  # the edges' tangents to the arc meet on the axis at this distance
    kite = [(ax, ay)] + [
        (ax + d * math.cos(axis + a), ay + d * math.sin(axis + a))
        for d, a in ((reach, -half), (tip, 0.0), (reach, half))
    ]
    query = pymunk.Poly(None, kite)
    query.filter = own
    query.update(pymunk.Transform.identity())
    edges = [(ax + reach * math.cos(axis + a), ay + reach * math.sin(axis + a)) for a in (-half, half)]
    dx, dy, cos_half = math.cos(axis), math.sin(axis), math.cos(half)
    nearest = math.inf
    for info in space.shape_query(query):
        shape = info.shape
        point = shape.point_query(apex)
        if point.distance <= 0.0:
            return 0.0  # the apex is inside the shape
        vx, vy = point.point.x - ax, point.point.y - ay
        if vx * dx + vy * dy >= cos_half * math.hypot(vx, vy) - 1e-12:
            nearest = min(nearest, point.distance)
            continue
        for end in edges:
            hit = shape.segment_query(apex, end, 0.0)
            if hit is not None:
                nearest = min(nearest, hit.alpha * reach)
    return nearest


def isolate_robots(world) -> None:
    """Put each robot's shapes in a group of its own, so that a query from robot r skips its own body."""
    for r, body in enumerate(world.robots):
        for shape in body.shapes:
            shape.filter = pymunk.ShapeFilter(group=r + 1)


def pymunk_observe(space, poses, morphology: Morphology, sim: SimConfig) -> np.ndarray:
    """One world's observations, each cone read by pymunk queries robot by robot.

    ``poses`` holds each robot's (x, y, heading) in its first three columns; the robots' shapes must
    have been put in their own groups by ``isolate_robots``.
    """
    obs = np.zeros((len(poses), morphology.n_inputs), dtype=np.float32)
    rim = sim.robot_radius
    for r in range(len(poses)):
        x, y, heading = poses[r][:3]
        obs[r, 0] = 1.0 if y <= sim.target_depth else 0.0
        own = pymunk.ShapeFilter(group=r + 1)
        for s, sensor in enumerate(morphology.sensors, start=1):
            ir = sensor.type is SensorType.IR
            reach = sim.ir_range if ir else sim.ultrasonic_range
            half = (sim.ir_fov if ir else sim.ultrasonic_fov) / 2
            blind = 0.0 if ir else sim.ultrasonic_blind
            a = heading + sensor.bearing
            apex = (x + rim * math.cos(a), y + rim * math.sin(a))
            nearest = pymunk_cone(space, apex, a + sensor.orientation, half, reach, own)
            obs[r, s] = 0.0 if nearest >= reach else 1.0 - max(nearest, blind) / reach
    return obs
