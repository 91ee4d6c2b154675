"""Calibration scenes and figures of the two worlds: ``python -m neatm.sim.calibration``.

Scripted one-world scenes (given start poses), the measurements the calibration tests check (top speed
by heading, turning, how many robots move a resource) and a table of them for ``world=report`` and
``world=original`` beside the facts sheet's figures (sections (a)-(b)). The
original's figures are given with the fixed update order, as the facts sheet emulated it, and with
MASON's shuffled order, the preset's. A second table gives the sensors' figures (section (c)), read at
the scenes' start.
"""

from __future__ import annotations

import math

import numpy as np

from .config import SimConfig, TaskConfig
from .morphology import KHEPERA, Morphology, Sensor, SensorType
from .pickup import TOP
from .presets import world_config
from .world import WorldBatch

FAR = [18.0, 18.0, 0.0]  # a task needs a resource: one out of the way


def scene(
    robots,
    resources,
    sizes=(0,),
    sim: SimConfig | None = None,
    morphology: Morphology = KHEPERA,
    max_steps: int = 10_000,
) -> WorldBatch:
    """One world with robots (x, y, heading) and resources (x, y, angle) of the given sizes (0/1/2).

    The task lists resources large first, so give them in that order."""
    counts = [list(sizes).count(k) for k in range(3)]
    if list(sizes) != sorted(sizes, reverse=True):
        raise ValueError("resources are ordered large, medium, small")
    task = TaskConfig(
        n_small=counts[0], n_medium=counts[1], n_large=counts[2], n_robots=len(robots), max_steps=max_steps
    )
    starts = [(np.array(resources, dtype=float), np.array(robots, dtype=float))]
    return WorldBatch([morphology], [0], task, sim or SimConfig(), starts=starts)


def drive(batch: WorldBatch, wheels, steps: int) -> None:
    """Drive every robot with the same (left, right) command for a number of control steps."""
    commands = np.broadcast_to(np.asarray(wheels, dtype=float), (batch.n_worlds, batch.n_robots, 2))
    for _ in range(steps):
        batch.act(commands)
        batch.step()


def speed_over(batch: WorldBatch, wheels, warmup: int, steps: int, body: str = "robots") -> float:
    """Mean speed (m/s) of body 0 (a robot or a resource) over ``steps`` control steps after a warm-up."""
    drive(batch, wheels, warmup)
    start = getattr(batch, body)[0, 0, :2].copy()
    drive(batch, wheels, steps)
    return float(np.hypot(*(getattr(batch, body)[0, 0, :2] - start))) * batch.sim.physics.control_hz / steps


def top_speed(sim: SimConfig, heading: float) -> float:
    """Mean speed of a lone robot with both wheels at +1, facing ``heading`` (radians), after 2 s."""
    batch = scene([[10.0, 10.0, heading]], [FAR], sim=sim)
    return speed_over(batch, (1.0, 1.0), 20, 30)


def spin_rate(sim: SimConfig, difference: float) -> float:
    """Mean turn rate (rad/s) of a lone robot with wheels (-difference / 2, +difference / 2)."""
    batch = scene([[10.0, 10.0, math.pi / 2]], [FAR], sim=sim)
    wheels = (-difference / 2, difference / 2)
    drive(batch, wheels, 10)
    turned, previous = 0.0, batch.robots[0, 0, 2]
    for _ in range(20):
        drive(batch, wheels, 1)
        turned += (batch.robots[0, 0, 2] - previous + math.pi) % (2 * math.pi) - math.pi
        previous = batch.robots[0, 0, 2]
    return turned / 2.0


def carry(sim: SimConfig, size: int, n: int, steps: int = 30) -> float:
    """Speed (m/s) of a resource with n robots joined to its north face as a pickup joins them, guided
    south by the heuristic; NaN when the resource has fewer slots than n."""
    if 0 < sim.pickup.slots()[size] < n:
        return math.nan
    side = sim.arena.resource_sides()[size]
    robots = [[10.0 + (i - (n - 1) / 2) * 0.35, 12.0 + side / 2 + 0.3, -math.pi / 2] for i in range(n)]
    batch = scene(robots, [[10.0, 12.0, 0.0]], sizes=(size,), sim=sim)
    for r in range(n):
        batch.attach(0, r, 0, TOP, r if sim.pickup.slots()[size] else -1)
    return speed_over(batch, (1.0, 1.0), 0, steps, body="resources")


def push(sim: SimConfig, size: int, n: int, line: bool = False, steps: int = 30, error: float = 0.0) -> float:
    """Speed (m/s) at which n robots abreast (or nose to tail) push a resource north, unattached, each
    heading ``error`` radians off north."""
    side = sim.arena.resource_sides()[size]
    robots = []
    for i in range(n):
        if line:
            x, y = 10.0, 12.0 - side / 2 - 0.152 - 0.302 * i
        else:
            x, y = 10.0 + (i - (n - 1) / 2) * 0.302, 12.0 - side / 2 - 0.152
        robots.append([x, y, math.pi / 2 + error])
    batch = scene(robots, [[10.0, 12.0, 0.0]], sizes=(size,), sim=sim)
    drive(batch, (1.0, 1.0), steps)
    return float(np.hypot(*(batch.resources[0, 0, :2] - [10.0, 12.0]))) * sim.physics.control_hz / steps


def figures() -> list[tuple[str, str, str, str]]:
    """Rows of (figure, facts sheet, world=original: fixed order (shuffled), world=report)."""
    worlds = [
        world_config("original", drive={"shuffled_order": False}),
        world_config("original"),
        world_config("report"),
    ]
    measures = [
        ("top speed facing west (m/s)", "0.64", lambda s: top_speed(s, math.pi)),
        ("top speed facing east (m/s)", "0.26", lambda s: top_speed(s, 0.0)),
        ("top speed at 45 degrees (m/s)", "0.36", lambda s: top_speed(s, math.pi / 4)),
        ("turn rate, wheel difference 1.4 (rad/s)", "0 below 1.47", lambda s: spin_rate(s, 1.4)),
        ("turn rate, wheel difference 1.5 (rad/s)", "> 0", lambda s: spin_rate(s, 1.5)),
        ("turn rate, wheels (-1, 1) (rad/s)", "up to 15.7", lambda s: spin_rate(s, 2.0)),
    ]
    facts = ("moves with 1 (about 0.45)", "needs 2", "creeps with 3 (0-0.016)")
    for size, name in enumerate(("small", "medium", "large")):
        for n in range(1, 4):
            label = f"{name}, {n} joined robot(s) (m/s)"
            measures.append((label, facts[size], lambda s, size=size, n=n: carry(s, size, n)))
    for size, name in enumerate(("small", "medium", "large")):
        for n in range(1, 4):
            label = f"{name}, {n} robot(s) pushing, unattached (m/s)"
            measures.append(
                (label, "-", lambda s, size=size, n=n: push(s.replace(pickup={"guidance": False}), size, n))
            )
    rows = []
    for label, fact, measure in measures:
        fixed, shuffled, report = (measure(sim) for sim in worlds)
        rows.append((label, fact, f"{fixed:.3f} ({shuffled:.3f})", f"{report:.3f}"))
    rows = [tuple(cell.replace("nan", "capped") for cell in row) for row in rows]
    return rows


US = Morphology((Sensor(SensorType.ULTRASONIC, 0.0),), name="us")
IR = Morphology((Sensor(SensorType.IR, 0.0),), name="ir")
APEX = (10.15, 10.0)  # the forward apex of a robot at (10, 10) facing +x


def reading(sim: SimConfig, robots, resources=(FAR,), morphology: Morphology = US, column: int = 1) -> float:
    """Robot 0's reading in one observation column (0: the bottom sensor) at the scene's start."""
    return float(scene(robots, list(resources), sim=sim, morphology=morphology).observe()[0, 0, column])


def us_metres(value: float, sim: SimConfig) -> float:
    """The distance an ultrasonic reading beyond its blind distance stands for (span curve); NaN for 0."""
    if value == 0.0:
        return math.nan
    return sim.sensors.ultrasonic_blind + (1 - value) * (
        sim.sensors.ultrasonic_range - sim.sensors.ultrasonic_blind
    )


def ahead(distance: float, angle: float = 0.0, turn: float = 0.0) -> list[float]:
    """A pose ``distance`` from APEX, ``angle`` off its axis, turned by ``turn``."""
    return [APEX[0] + distance * math.cos(angle), APEX[1] + distance * math.sin(angle), turn]


def sensor_figures() -> list[tuple[str, str, str, str]]:
    """Rows of (figure, facts sheet (c), world=original, world=report); metres: NaN = not seen."""
    me, south = [10.0, 10.0, 0.0], -math.pi / 2
    #: Facts sheet (c), "IR proximity": the reading at a gap of so many mm.
    ir_facts = {0: "0", 1: "0.54", 2: "0.92", 3: "1.0", 5: "0.81", 10: "0.19", 15: "0.03", 20: "0.004"}

    def ir_gap(mm):
        return lambda s: reading(s, [me, [10.3 + mm / 1000, 10.0, 0.0]], morphology=IR)

    def edge(sim: SimConfig) -> float:
        """The ultrasonic field's half-angle: its edge rays' bearing."""
        return sim.sensors.ultrasonic_fov / 2

    measures = [(f"IR, robot {mm} mm ahead", fact, ir_gap(mm)) for mm, fact in ir_facts.items()]
    measures += [
        ("IR, wall 2 mm ahead at a 0.05 rad slant", "-",
         lambda s: reading(s, [[19.998 - 0.15 * math.cos(0.05), 10.0, 0.05]], morphology=IR)),
        ("US, robot 0.1 m ahead", "1.0", lambda s: reading(s, [me, ahead(0.25)])),
        ("US, robot 0.2 m ahead", "1.0", lambda s: reading(s, [me, ahead(0.35)])),
        ("US, robot 1.2 m ahead", "1 - 1.0/3.8 = 0.737", lambda s: reading(s, [me, ahead(1.35)])),
        ("US, nothing in the field", "0", lambda s: reading(s, [me])),
        ("bottom, centre 10 cm outside the area, facing it", "1.0 (over the area)",
         lambda s: reading(s, [[10.0, 4.1, south]], column=0)),
        ("bottom, its point 5 mm outside", "0.43", lambda s: reading(s, [[10.0, 4.1475, south]], column=0)),
        ("bottom, its point 10 mm outside", "0.08", lambda s: reading(s, [[10.0, 4.1525, south]], column=0)),
        ("US m, robot whose near side is 3.35 m ahead", "triangle reach 3.28",
         lambda s: us_metres(reading(s, [me, ahead(3.5)]), s)),
        ("US m, 40 cm square 2 m out, 20 degrees off the axis", "missed by 3 rays",
         lambda s: us_metres(reading(s, [me], [ahead(2.0, math.radians(20))]), s)),
        ("US m, square face 1.8 m along the edge ray", "x cos(fov/2) = 1.475",
         lambda s: us_metres(reading(s, [me], [ahead(2.0, edge(s), edge(s))]), s)),
        ("US m, robot straddling the edge line (near side 1.890)", "-",
         lambda s: us_metres(reading(s, [me, ahead(2.0, edge(s) + math.radians(3))]), s)),
        ("US m, wall 0.351 m ahead at a 0.1 rad slant", "-",
         lambda s: us_metres(reading(s, [[19.5, 10.0, 0.1]]), s)),
    ]  # fmt: skip
    original, report = world_config("original"), world_config("report")
    return [
        (label, fact, f"{measure(original):.4f}", f"{measure(report):.4f}")
        for label, fact, measure in measures
    ]


def main() -> None:
    print("| figure | facts sheet | world=original: fixed order (shuffled) | world=report |")
    print("| --- | --- | --- | --- |")
    for row in figures():
        print("| " + " | ".join(row) + " |")
    print()
    print("| sensor figure (m: NaN = not seen) | facts sheet (c) | world=original | world=report |")
    print("| --- | --- | --- | --- |")
    for row in sensor_figures():
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
