"""Calibration scenes and figures of the two worlds: ``python -m neatm.sim.calibration``.

Scripted one-world scenes (given start poses) and the measurements the calibration tests check (top speed
by heading, turning, how many robots move a resource, pushing, binding, carriers, walls, wandering
episodes). The first tables put ``world=original`` beside the running original's figures, measured in
the report's own Java system (benchmarks/original) and read here as data (``data/*.json``): its shuffled
order (mean and range over seeds) and a fixed one, with the ratio. Then a table of both worlds beside the
facts sheet's figures (sections (a)-(b); the original's with the fixed update order, as the facts sheet
emulated it, and with MASON's shuffled order), and the sensors' figures (section (c)), read at the
scenes' start.
"""

from __future__ import annotations

import json
import math
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np

from .config import PARTS, SimConfig, TaskConfig, task_for
from .morphology import KHEPERA, KHEPERA_ORIGINAL, Morphology, Sensor, SensorType
from .pickup import BOTTOM, LEFT, RIGHT, TOP
from .presets import world_config
from .world import COLLECTED, WorldBatch

FAR = [18.0, 18.0, 0.0]  # a task needs a resource: one out of the way


def scene(
    robots,
    resources,
    sizes=(0,),
    sim: SimConfig | None = None,
    morphology: Morphology = KHEPERA,
    max_steps: int = 10_000,
    seed: int = 0,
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
    return WorldBatch([morphology], [seed], task, sim or SimConfig(), starts=starts)


def drive(batch: WorldBatch, wheels, steps: int) -> None:
    """Drive every robot with the same (left, right) command for a number of control steps."""
    commands = np.broadcast_to(np.asarray(wheels, dtype=float), (batch.n_worlds, batch.n_robots, 2))
    for _ in range(steps):
        batch.act(commands)
        batch.step()


class _ReplayedOrder:
    """An update-order stream that replays a recorded one (see replay_order)."""

    def __init__(self, before):
        self.draws, self.i = np.array([0.25 if b else 0.75 for b in before] + [0.75] * 1024), 0

    def random(self, shape):
        block = self.draws[self.i : self.i + shape[0]]
        self.i += shape[0]
        return np.repeat(block[:, None], shape[1], axis=1)


def replay_order(batch: WorldBatch, before) -> None:
    """World 0 of ``batch`` follows a recorded shuffled order (the original's, from its traces): in step k
    every robot acts before the physics if ``before[k]``, else after it; past the record, after."""
    batch._order_rngs[0] = _ReplayedOrder(before)


def speed_over(batch: WorldBatch, wheels, warmup: int, steps: int, body: str = "robots") -> float:
    """Mean speed (m/s) of body 0 (a robot or a resource) over ``steps`` control steps after a warm-up."""
    drive(batch, wheels, warmup)
    start = getattr(batch, body)[0, 0, :2].copy()
    drive(batch, wheels, steps)
    return float(np.hypot(*(getattr(batch, body)[0, 0, :2] - start))) * batch.sim.physics.control_hz / steps


def top_speed(sim: SimConfig, heading: float, seed: int = 0) -> float:
    """Mean speed of a lone robot with both wheels at +1, facing ``heading`` (radians), after 2 s."""
    batch = scene([[10.0, 10.0, heading]], [FAR], sim=sim, seed=seed)
    return speed_over(batch, (1.0, 1.0), 20, 30)


def spin_rate(sim: SimConfig, difference: float, seed: int = 0) -> float:
    """Mean turn rate (rad/s) of a lone robot with wheels (-difference / 2, +difference / 2)."""
    batch = scene([[10.0, 10.0, math.pi / 2]], [FAR], sim=sim, seed=seed)
    wheels = (-difference / 2, difference / 2)
    drive(batch, wheels, 10)
    turned, previous = 0.0, batch.robots[0, 0, 2]
    for _ in range(20):
        drive(batch, wheels, 1)
        turned += (batch.robots[0, 0, 2] - previous + math.pi) % (2 * math.pi) - math.pi
        previous = batch.robots[0, 0, 2]
    return turned / 2.0


def carry(sim: SimConfig, size: int, n: int, steps: int = 30, seed: int = 0) -> float:
    """Speed (m/s) of a resource with n robots joined to its north face as a pickup joins them, guided
    south by the heuristic; NaN when the resource has fewer slots than n."""
    if 0 < sim.pickup.slots()[size] < n:
        return math.nan
    side = sim.arena.resource_sides()[size]
    robots = [[10.0 + (i - (n - 1) / 2) * 0.35, 12.0 + side / 2 + 0.3, -math.pi / 2] for i in range(n)]
    batch = scene(robots, [[10.0, 12.0, 0.0]], sizes=(size,), sim=sim, seed=seed)
    for r in range(n):
        batch.attach(0, r, 0, TOP, r if sim.pickup.slots()[size] else -1)
    return speed_over(batch, (1.0, 1.0), 0, steps, body="resources")


def push(
    sim: SimConfig, size: int, n: int, line: bool = False, steps: int = 30, error: float = 0.0, seed: int = 0
) -> float:
    """Speed (m/s) at which n robots abreast (or nose to tail) push a resource north, unattached, each
    heading ``error`` radians off north."""
    return push_bound(sim, size, n, line, steps, error, seed)[0]


def push_bound(
    sim: SimConfig, size: int, n: int, line: bool = False, steps: int = 30, error: float = 0.0, seed: int = 0
) -> tuple[float, int]:
    """``push``'s speed and how many of the pushers the pickup has bound at the end
    (``sim.pickup.guidance``)."""
    side = sim.arena.resource_sides()[size]
    robots = []
    for i in range(n):
        if line:
            x, y = 10.0, 12.0 - side / 2 - 0.152 - 0.302 * i
        else:
            x, y = 10.0 + (i - (n - 1) / 2) * 0.302, 12.0 - side / 2 - 0.152
        robots.append([x, y, math.pi / 2 + error])
    batch = scene(robots, [[10.0, 12.0, 0.0]], sizes=(size,), sim=sim, seed=seed)
    drive(batch, (1.0, 1.0), steps)
    speed = float(np.hypot(*(batch.resources[0, 0, :2] - [10.0, 12.0]))) * sim.physics.control_hz / steps
    return speed, int((batch.attached[0] >= 0).sum())


def carrier_east(sim: SimConfig, seed: int = 0, steps: int = 100) -> tuple[float, float]:
    """A robot welded to the west face of a small resource at (10, 12), facing east (the quadrant rule
    asks for (1, 0)): its heading change (rad) and the resource's displacement (m) after ``steps``."""
    r = sim.arena.robot_radius
    batch = scene([[10.0 - 0.2 - r - 0.01, 12.0, 0.0]], [[10.0, 12.0, 0.0]], sim=sim, seed=seed)
    batch.attach(0, 0, 0, LEFT, 0 if sim.pickup.slots()[0] else -1)
    heading, turned = batch.robots[0, 0, 2], 0.0
    for _ in range(steps):
        drive(batch, (0.0, 0.0), 1)  # the heuristic drives a carrier
        turned += (batch.robots[0, 0, 2] - heading + math.pi) % (2 * math.pi) - math.pi
        heading = batch.robots[0, 0, 2]
    return turned, float(np.hypot(*(batch.resources[0, 0, :2] - [10.0, 12.0])))


def pickup_probe(sim: SimConfig, heading: float, seed: int = 0, steps: int = 200) -> int:
    """A robot driving (1, 1) at a small resource's face from 0.5 m away, facing ``heading``: the step
    at which the pickup binds it, or 0 if it does not within ``steps``."""
    d = 0.2 + sim.arena.robot_radius + 0.5
    start = [10.0 - d * math.cos(heading), 10.0 - d * math.sin(heading), heading]
    batch = scene([start], [[10.0, 10.0, 0.0]], sim=sim, seed=seed)
    for t in range(1, steps + 1):
        drive(batch, (1.0, 1.0), 1)
        if batch.attached[0, 0] >= 0:
            return t
    return 0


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


def carrier_delivery(sim: SimConfig, facing: str, seed: int = 0, steps: int = 3000) -> int:
    """A robot welded (the pickup's joint) to a small resource at (10, 12), facing ``facing``: "east",
    "west", "north", or "east-wall" (facing east, the resource against the east wall); the heuristic
    steers it. The control step at which the resource is collected, 0 if not within ``steps``."""
    heading = {"east": 0.0, "east-wall": 0.0, "west": math.pi, "north": math.pi / 2}[facing]
    side = {"east": LEFT, "east-wall": LEFT, "west": RIGHT, "north": BOTTOM}[facing]
    x = sim.arena.arena_size - 0.2 - 0.001 if facing == "east-wall" else 10.0
    off = 0.2 + sim.arena.robot_radius + 0.01
    start = [x - off * math.cos(heading), 12.0 - off * math.sin(heading), heading]
    batch = scene([start], [[x, 12.0, 0.0]], sim=sim, seed=seed, max_steps=steps)
    batch.attach(0, 0, 0, side, 0 if sim.pickup.slots()[0] else -1)
    for t in range(1, steps + 1):
        drive(batch, (0.0, 0.0), 1)  # the heuristic drives a carrier
        if batch.status[0, 0] == COLLECTED:
            return t
    return 0


def wall_squaring(sim: SimConfig, seed: int = 0) -> tuple[float, float]:
    """A robot at (10, 19.5) driving (1, 1) at the north wall 11 degrees off square: after 500 steps its
    heading's distance from square (rad) and how far it moved over steps 100-500 (m)."""
    batch = scene([[10.0, 19.5, math.pi / 2 - math.radians(11)]], [FAR], sim=sim, seed=seed)
    drive(batch, (1.0, 1.0), 100)
    start = batch.robots[0, 0, :2].copy()
    drive(batch, (1.0, 1.0), 400)
    off = (batch.robots[0, 0, 2] - math.pi / 2 + math.pi) % (2 * math.pi) - math.pi
    return abs(off), float(np.hypot(*(batch.robots[0, 0, :2] - start)))


def approach(sim: SimConfig, size: int, n: int, seed: int = 0) -> tuple[int, float]:
    """n robots abreast 0.5 m south of a resource at (10, 12), driving (1, 1) north with the pickup on:
    after 100 steps how many are bound and the resource's displacement (m)."""
    side = sim.arena.resource_sides()[size]
    y = 12.0 - side / 2 - 0.152 - 0.5
    robots = [[10.0 + (i - (n - 1) / 2) * 0.302, y, math.pi / 2] for i in range(n)]
    batch = scene(robots, [[10.0, 12.0, 0.0]], sizes=(size,), sim=sim, seed=seed)
    drive(batch, (1.0, 1.0), 100)
    return int((batch.attached[0] >= 0).sum()), float(np.hypot(*(batch.resources[0, 0, :2] - [10.0, 12.0])))


def wander_episode(sim: SimConfig, experiment: str, seed: int, steps: int = 10_000) -> dict:
    """One episode of ``experiment`` (its layout from ``seed``) under a wandering controller: each
    robot's wheels redrawn uniformly in [-1, 1] every 20 steps from its own stream (seed, robot).
    Returns pickups (robots becoming bound), collected, value, cooperative (collected with 2+ robots
    joined), steps and fitness."""
    task = task_for(experiment, max_steps=steps)
    batch = WorldBatch([KHEPERA], [seed], task, sim)
    streams = [np.random.default_rng([seed, r]) for r in range(task.n_robots)]
    commands = np.zeros((1, task.n_robots, 2))
    pickups, held = 0, batch.attached[0] >= 0
    for t in range(steps):
        if batch.done[0]:
            break
        if t % 20 == 0:
            commands[0] = [rng.uniform(-1.0, 1.0, 2) for rng in streams]
        batch.act(commands)
        batch.step()
        now = batch.attached[0] >= 0
        pickups += int((now & ~held).sum())
        held = now
    result = batch.results()[0]
    collected = batch.status[0] == COLLECTED
    return {
        "pickups": pickups,
        "collected": int(collected.sum()),
        "value": result.value_collected,
        "cooperative": int((batch.collected_by[0][collected] >= 2).sum()),
        "steps": result.steps,
        "fitness": result.fitness,
    }


#: The running original's figures (benchmarks/original: its Calib harness on hons-simulator 8d3385f, with
#: the command that measured them), read as data: neatm never calls Java.
ORIGINAL_DATA = Path(__file__).with_name("data") / "original_calibration.json"
#: Seeds of neatm's shuffled order per figure, as many as the original's MASON seeds (1..10).
SEEDS = 10
#: What "matches" means per unit: within 15 % of the original's shuffled mean or this far from it.
TOLERANCE = {"m/s": 0.04, "rad/s": 0.3, "robots": 0.3, "rad": 0.3, "m": 0.3, "share": 0.2}
_SIZES = ("small", "medium", "large")
_PROBES = {"west": math.pi, "east": 0.0, "south": -math.pi / 2, "north": math.pi / 2}


@lru_cache(maxsize=1)
def original_data() -> dict:
    """The running original's table: {"command", "rows": {label: {"shuffled": {mean, min, max},
    "fixed"}}, "probes": [...]} (benchmarks/original/tables.py made it)."""
    return json.loads(ORIGINAL_DATA.read_text())


def original_figures() -> list[tuple[str, str, object]]:
    """(the original's row label, unit, measure(sim, seed) -> float) for every figure compared."""
    rows: list[tuple[str, str, object]] = []
    for name, heading in (("west", math.pi), ("east", 0.0), ("north", math.pi / 2), ("south", -math.pi / 2),
                          ("45 deg (NE)", math.pi / 4)):  # fmt: skip
        rows.append((f"top speed facing {name} (m/s)", "m/s",
                     lambda s, k, h=heading: top_speed(s, h, seed=k)))  # fmt: skip
    for d in (0.5, 1.0, 1.4, 1.5, 1.6, 2.0):
        rows.append((f"turn rate, wheels ({-d / 2:.3f}, {d / 2:.3f}) (rad/s)", "rad/s",
                     lambda s, k, d=d: spin_rate(s, d, seed=k)))  # fmt: skip
    for size, name in enumerate(_SIZES):
        for n in range(1, size + 2):
            rows.append((f"{name}, {n} joined robot(s), at weld pose, steps 0-30 (m/s)", "m/s",
                         lambda s, k, size=size, n=n: carry(s, size, n, seed=k)))  # fmt: skip
    for size, name in enumerate(_SIZES):
        for n in range(1, 4):
            rows.append(
                (
                    f"{name}, {n} robot(s) pushing, pickup off (m/s)",
                    "m/s",
                    lambda s, k, size=size, n=n: push(s.replace(pickup={"guidance": False}), size, n, seed=k),
                )
            )
            rows.append((f"{name}, {n} robot(s) pushing, pickup on: robots bound after 30 steps", "robots",
                         lambda s, k, size=size, n=n: push_bound(s, size, n, seed=k)[1]))  # fmt: skip
    rows.append(("carrier facing east (face normal east), heading change over 100 steps (rad)", "rad",
                 lambda s, k: carrier_east(s, seed=k)[0]))  # fmt: skip
    rows.append(("carrier facing east, resource displacement over 100 steps (m)", "m",
                 lambda s, k: carrier_east(s, seed=k)[1]))  # fmt: skip
    for name, heading in _PROBES.items():
        rows.append((f"pickup probe, driving {name}: bound within 200 steps", "share",
                     lambda s, k, h=heading: float(pickup_probe(s, h, seed=k) > 0)))  # fmt: skip
    return rows


def original_row(label: str) -> dict:
    """The original's {"shuffled": {mean, min, max}, "fixed"} for a label (probes as shares)."""
    data = original_data()
    if label in data["rows"]:
        return data["rows"][label]
    heading = label.split("driving ")[1].split(":")[0]
    by_order = {p["order"]: p["bound"] / p["runs"] for p in data["probes"] if p["heading"] == heading}
    shares = [p["bound"] / p["runs"] for p in data["probes"] if p["heading"] == heading and p["runs"] > 1]
    return {"shuffled": {"mean": by_order["shuffled"], "min": min(shares), "max": max(shares)},
            "fixed": by_order["fixed"]}  # fmt: skip


def matches(unit: str, value: float, original: float) -> bool:
    """Within 15 % of the original's figure, or TOLERANCE[unit] of it."""
    return abs(value - original) <= max(0.15 * abs(original), TOLERANCE[unit])


def measure_original(label: str, sim: SimConfig | None = None, seeds: int = SEEDS) -> list[float]:
    """A figure of ``original_figures`` in ``sim`` (default world=original) over seeds 0..seeds-1."""
    measure = {lab: m for lab, _, m in original_figures()}[label]
    sim = sim if sim is not None else world_config("original")
    return [float(measure(sim, k)) for k in range(seeds)]


def comparison(seeds: int = SEEDS, **overrides) -> list[tuple[str, ...]]:
    """Rows of (figure, the original shuffled mean [min, max], the original fixed, world=original
    shuffled mean [min, max], world=original fixed, ratio of the shuffled means, match)."""
    shuffled = world_config("original", **overrides)
    fixed = world_config(
        "original", **{**overrides, "drive": {**overrides.get("drive", {}), "shuffled_order": False}}
    )
    rows = []
    for label, unit, _ in original_figures():
        ref = original_row(label)
        ours = measure_original(label, shuffled, seeds)
        mine, theirs = float(np.mean(ours)), ref["shuffled"]["mean"]
        ratio = f"{mine / theirs:.2f}" if theirs else "-"
        rows.append((
            label,
            f"{theirs:.3f} [{ref['shuffled']['min']:.3f}, {ref['shuffled']['max']:.3f}]",
            f"{ref['fixed']:.3f}",
            f"{mine:.3f} [{min(ours):.3f}, {max(ours):.3f}]",
            f"{measure_original(label, fixed, 1)[0]:.3f}",
            ratio,
            "yes" if matches(unit, mine, theirs) else "NO",
        ))  # fmt: skip
    return rows


ORIGINAL_BEHAVIOURS = Path(__file__).with_name("data") / "original_behaviours.json"


@lru_cache(maxsize=1)
def original_behaviours() -> dict:
    """The running original's behaviour records (benchmarks/original/harness/Behaviours.java), by kind
    and scene: {"carrier": {"east": [{"seed", "delivered_at"}...]}, "wall", "approach", "episode"}."""
    return json.loads(ORIGINAL_BEHAVIOURS.read_text())


def behaviour_records(kind: str, name: str, sim: SimConfig | None = None, seeds: int = SEEDS) -> list[dict]:
    """neatm's records of one of Behaviours.java's scenes (seeds 0..seeds-1), with the original's keys."""
    sim = sim if sim is not None else world_config("original")
    out = []
    for k in range(seeds):
        if kind == "carrier":
            out.append({"delivered_at": carrier_delivery(sim, name, seed=k)})
        elif kind == "wall":
            off, moved = wall_squaring(sim, seed=k)
            out.append({"off_square": off, "moved": moved})
        elif kind == "approach":
            size, n = name.split()
            bound, moved = approach(sim, _SIZES.index(size), int(n), seed=k)
            out.append({"bound": bound, "moved": moved})
        else:
            out.append(wander_episode(sim, name, k))
    return out


def _summary(kind: str, records: list[dict]) -> str:
    if kind == "carrier":
        steps = [r["delivered_at"] for r in records if r["delivered_at"] > 0]
        median = f", median step {np.median(steps):.0f}" if steps else ""
        return f"delivered {len(steps)} of {len(records)}{median}"
    keys = [k for k in records[0] if k not in ("seed", "steps", "team_fitness", "value_total", "fitness")]
    return ", ".join(f"{k} {np.mean([r[k] for r in records]):.3f}" for k in keys)


def behaviour_comparison(episodes: bool = True, **overrides) -> list[tuple[str, str, str]]:
    """Rows of (scene, the original (shuffled, seeds 1-10), world=original (seeds 0-9)): means."""
    rows = []
    for kind, scenes in original_behaviours().items():
        if kind in ("command", "source") or (kind == "episode" and not episodes):
            continue
        for name, theirs in scenes.items():
            mine = behaviour_records(kind, name, world_config("original", **overrides), len(theirs))
            rows.append((f"{kind} {name}", _summary(kind, theirs), _summary(kind, mine)))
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


ORIGINAL_ULTRASONIC = Path(__file__).with_name("data") / "original_ultrasonic.json"


@lru_cache(maxsize=1)
def original_ultrasonic() -> dict:
    """The running original's ultrasonic readings of the walls (benchmarks/original/harness/
    UltrasonicWalls.java): {"command", "columns", "along": [[x, y, angle, us 0, us +90, us -90], ...],
    "control": [...]}; "along": fields near parallel to a wall, "control": random poses."""
    return json.loads(ORIGINAL_ULTRASONIC.read_text())


def ultrasonic_wall_readings(sim: SimConfig, poses) -> np.ndarray:
    """neatm's readings, float32 (N, 3), of the original Khepera's three ultrasonic sensors (0, +90, -90
    degrees) for a robot alone in the arena at each pose (x, y, heading), one world each, at the start (its
    one resource far outside the arena): UltrasonicWalls.java's cases."""
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    task = TaskConfig(n_small=1, n_medium=0, n_large=0, n_robots=1, max_steps=10)
    outside = np.array([[-50.0, -50.0, 0.0]])
    starts = [(outside, pose[None, :]) for pose in poses]
    batch = WorldBatch([KHEPERA_ORIGINAL] * len(poses), list(range(len(poses))), task, sim, starts=starts)
    columns = [1 + i for i, s in enumerate(KHEPERA_ORIGINAL.sensors) if s.type is SensorType.ULTRASONIC]
    return batch.observe()[:, 0, columns]


def ultrasonic_mismatches(sim: SimConfig | None = None) -> dict[str, tuple[int, int, int]]:
    """Per case set of original_ultrasonic: (readings, readings that differ from the original's rounded to
    float32, readings more than 1e-4 off), for world=original unless ``sim`` is given."""
    sim = sim if sim is not None else world_config("original")
    data, out = original_ultrasonic(), {}
    for name in ("along", "control"):
        rows = np.array(data[name])
        mine = ultrasonic_wall_readings(sim, rows[:, :3]).astype(np.float64)
        theirs = rows[:, 3:].astype(np.float32).astype(np.float64)
        out[name] = (mine.size, int((mine != theirs).sum()), int((np.abs(mine - theirs) > 1e-4).sum()))
    return out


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


def parse_overrides(pairs: dict[str, str]) -> dict[str, dict[str, str]]:
    """FIELD=VALUE overrides as world_config's per-part ones: FIELD is ``part.field`` (e.g.
    ``physics.friction_before_solve``) or a bare field name that one part alone has."""
    owners: dict[str, list[str]] = {}
    for part, cls in PARTS.items():
        for name in cls.__dataclass_fields__:
            owners.setdefault(name, []).append(part)
    out: dict[str, dict[str, str]] = {}
    for key, value in pairs.items():
        part, dot, name = key.rpartition(".")
        if not dot:
            parts = owners.get(name, [])
            if len(parts) != 1:
                where = f"is in {parts}" if parts else "is no field of any part"
                raise SystemExit(f"{key}: {where}; name it as part.field (parts: {list(PARTS)})")
            part = parts[0]
        elif part not in PARTS or name not in PARTS[part].__dataclass_fields__:
            raise SystemExit(f"{key}: no such field (name it as part.field; parts: {list(PARTS)})")
        out.setdefault(part, {})[name] = value
    return out


def main() -> None:
    """``python -m neatm.sim.calibration [--no-episodes] [FIELD=VALUE ...]``: the overrides change
    world=original (e.g. ``physics.friction_before_solve=true``, or a bare field name one part alone
    has) in the comparison with the running original."""
    given = dict(arg.split("=", 1) for arg in sys.argv[1:] if "=" in arg)
    overrides = parse_overrides(given)
    if given:
        print(f"world=original with {given}")
    print(f"world=original against the running original ({original_data()['command']})")
    print(f"shuffled: mean [min, max] over the original's MASON seeds 1-10 and neatm's seeds 0-{SEEDS - 1};")
    print("fixed: one run in insertion order; ratio: neatm's shuffled mean over the original's")
    print()
    print("| figure | original, shuffled | original, fixed | world=original, shuffled | world=original, fixed"
          " | ratio | within 15 % or tolerance |")  # fmt: skip
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for row in comparison(**overrides):
        print("| " + " | ".join(row) + " |")
    print()
    print(f"Behaviours ({original_behaviours()['command']}); means over 10 seeds each; episodes: the")
    print("wandering controller, 10,000 steps (pickups, collected, value, cooperative collections)")
    print()
    print("| scene | the original (shuffled) | world=original (shuffled) |")
    print("| --- | --- | --- |")
    for row in behaviour_comparison("--no-episodes" not in sys.argv, **overrides):
        print("| " + " | ".join(row) + " |")
    print()
    print("| figure | facts sheet | world=original: fixed order (shuffled) | world=report |")
    print("| --- | --- | --- | --- |")
    for row in figures():
        print("| " + " | ".join(row) + " |")
    print()
    print("| sensor figure (m: NaN = not seen) | facts sheet (c) | world=original | world=report |")
    print("| --- | --- | --- | --- |")
    for row in sensor_figures():
        print("| " + " | ".join(row) + " |")
    print()
    print(f"Ultrasonic readings of the walls ({original_ultrasonic()['command']})")
    print()
    print("| cases | readings | differ (float32) | more than 1e-4 off |")
    print("| --- | --- | --- | --- |")
    for name, (n, differ, off) in ultrasonic_mismatches(world_config("original", **overrides)).items():
        print(f"| {name} | {n} | {differ} | {off} |")


if __name__ == "__main__":
    main()
