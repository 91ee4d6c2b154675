"""The sensor calibration figures of both worlds (conf/world/report.yaml, conf/world/original.yaml) beside
the facts sheet's (shared/reference/original-implementation.md, section (c)), read through WorldBatch in
scripted scenes. tests/sim/test_sensor_calibration.py asserts the same figures.
Usage: python benchmarks/sensor_calibration.py
"""

from __future__ import annotations

import math

import numpy as np
from sensing import preset

from neatm.sim import Morphology, Sensor, SensorType, SimConfig, TaskConfig, WorldBatch

US = Morphology((Sensor(SensorType.ULTRASONIC, 0.0),), name="us")
IR = Morphology((Sensor(SensorType.IR, 0.0),), name="ir")
FAR = [2.0, 18.0, 0.0]  # a resource out of every field's way
APEX = (10.15, 10.0)  # the forward apex of a robot at (10, 10) facing +x


def reading(sim: SimConfig, robots, resources=(FAR,), morphology=US, column=1) -> float:
    task = TaskConfig(n_small=len(resources), n_medium=0, n_large=0, n_robots=len(robots))
    starts = [(np.array(resources, dtype=float), np.array(robots, dtype=float))]
    batch = WorldBatch([morphology], [0], task, sim, starts=starts)
    return float(batch.observe()[0, 0, column])


def us_metres(value: float, sim: SimConfig) -> float:
    """The distance an ultrasonic reading beyond 20 cm stands for; NaN for 0 (nothing seen)."""
    if value == 0.0:
        return math.nan
    return sim.ultrasonic_blind + (1 - value) * (sim.ultrasonic_range - sim.ultrasonic_blind)


def ahead(distance: float, angle: float = 0.0, turn: float = 0.0) -> list[float]:
    return [APEX[0] + distance * math.cos(angle), APEX[1] + distance * math.sin(angle), turn]


def figures(sim: SimConfig) -> list[tuple[str, float]]:
    me, south, half = [10.0, 10.0, 0.0], -math.pi / 2, sim.ultrasonic_fov / 2
    rows: list[tuple[str, float]] = []

    def add(name, robots, resources=(FAR,), morphology=US, column=1, metres=False):
        value = reading(sim, robots, resources, morphology, column)
        rows.append((name, us_metres(value, sim) if metres else value))

    for gap in (0, 1, 2, 3, 5, 10, 15, 20):
        add(f"IR, robot {gap} mm ahead", [me, [10.3 + gap / 1000, 10.0, 0.0]], morphology=IR)
    add(
        "IR, wall 2 mm ahead at a 0.05 rad slant",
        [[19.998 - 0.15 * math.cos(0.05), 10.0, 0.05]],
        morphology=IR,
    )
    for gap in (0.1, 0.2, 1.2):
        add(f"US, robot {gap:g} m ahead", [me, ahead(gap + 0.15)])
    add("US, nothing in the field", [me])
    add("bottom, centre 10 cm outside the area, facing it", [[10.0, 4.1, south]], column=0)
    for mm in (5, 10):
        add(f"bottom, its point {mm} mm outside", [[10.0, 4.1425 + mm / 1000, south]], column=0)
    add("US metres, robot whose near side is 3.35 m ahead", [me, ahead(3.5)], metres=True)
    add("US metres, 40 cm square 2 m out 20 deg off axis", [me], [ahead(2.0, math.radians(20))], metres=True)
    add("US metres, square face 1.8 m along the edge ray", [me], [ahead(2.0, half, half)], metres=True)
    add(
        "US metres, robot straddling the edge line (near 1.890 m)",
        [me, ahead(2, half + math.radians(3))],
        metres=True,
    )
    add("US metres, wall 0.351 m ahead at a 0.1 rad slant", [[19.5, 10.0, 0.1]], metres=True)
    return rows


FACTS = {  # facts sheet (c); "-": not given there
    "IR, robot 0 mm ahead": "0", "IR, robot 1 mm ahead": "0.54", "IR, robot 2 mm ahead": "0.92",
    "IR, robot 3 mm ahead": "1.0", "IR, robot 5 mm ahead": "0.81", "IR, robot 10 mm ahead": "0.19",
    "IR, robot 15 mm ahead": "0.03", "IR, robot 20 mm ahead": "0.004", "US, robot 0.1 m ahead": "1.0",
    "US, robot 0.2 m ahead": "1.0", "US, robot 1.2 m ahead": "1 - 1.0/3.8 = 0.737",
    "US, nothing in the field": "0",
    "bottom, centre 10 cm outside the area, facing it": "1.0 (over the area)",
    "bottom, its point 5 mm outside": "0.43", "bottom, its point 10 mm outside": "0.08",
    "US metres, robot whose near side is 3.35 m ahead": "triangle reach 3.28",
    "US metres, square face 1.8 m along the edge ray": "x cos(fov/2) = 1.475",
}  # fmt: skip


def main() -> None:
    report, original = figures(preset("report")), figures(preset("original"))
    print(f"{'figure (US metres: nan = not seen)':58} {'report':>10} {'original':>10}  facts sheet (c)")
    for (name, r), (_, o) in zip(report, original, strict=True):
        print(f"{name:58} {r:10.4f} {o:10.4f}  {FACTS.get(name, '-')}")


if __name__ == "__main__":
    main()
