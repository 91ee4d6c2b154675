"""Render one episode of the foraging world: ``python -m neatm.replay``.

The robots are driven by a command source, a callable from observations (W, R, inputs) to wheel commands
(W, R, 2) in [-1, 1]. Built in: ``random`` (new uniform commands every step), ``wander`` (random commands
held for 20 steps), ``forward``, ``spin`` and constant ``L,R`` (e.g. ``0.8,1``). Other parts add their own
with ``register_command_source`` (a saved genome, for instance).

The world is a preset of conf/world (``--world report``, the default, or ``original``); ``--world both``
runs the same seed and commands in both and draws them side by side (report left, original right).

Examples:
  python -m neatm.replay --seed 3 --morphology khepera --experiment exp2 --steps 300 --out replay.gif
  python -m neatm.replay --seed 3 --world both --commands forward --steps 300 --out worlds.gif
  python -m neatm.replay --seed 3 --morphology my_morph.json --commands 0.8,1 --out last.png
  python -m neatm.replay --seed 3 --genome outputs/.../best/genome.json --steps 1000 --out best.gif
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from neatm.evaluate import EvaluatorConfig, GenomeDecoder
from neatm.evaluate.rollout import genome_commands
from neatm.morph import SENSOR_CODEC
from neatm.neat.config import NEATConfig
from neatm.neat.serialization import load_genome
from neatm.sim import Morphology, SimConfig, TaskConfig, WorldBatch, get_morphology, task_for
from neatm.sim.presets import WORLDS, world_config
from neatm.sim.render import beside, render_frame, save_gif, save_png
from neatm.sim.world import COLLECTED, Snapshot

CommandSource = Callable[[np.ndarray], np.ndarray]
#: name -> factory(argument, seed, morphology) -> CommandSource; ``argument`` is what follows ``name:``.
COMMAND_SOURCES: dict[str, Callable[[str, int, Morphology], CommandSource]] = {}


def register_command_source(name: str, factory: Callable[[str, int, Morphology], CommandSource]) -> None:
    """Make ``--commands NAME`` (or ``NAME:ARGUMENT``) available; the factory gets the argument ('' if
    none), the episode seed and the morphology."""
    COMMAND_SOURCES[name] = factory


def _random(hold: int) -> Callable[[str, int, Morphology], CommandSource]:
    def factory(argument: str, seed: int, morphology: Morphology) -> CommandSource:
        # Its own stream of the seed: the world's placement uses SeedSequence(seed) itself.
        rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
        held: dict[str, np.ndarray] = {}
        count = [0]

        def source(observations: np.ndarray) -> np.ndarray:
            if count[0] % hold == 0:
                held["c"] = rng.uniform(-1.0, 1.0, (*observations.shape[:2], 2))
            count[0] += 1
            return held["c"]

        return source

    return factory


def _constant(left: float, right: float) -> Callable[[str, int, Morphology], CommandSource]:
    def factory(argument: str, seed: int, morphology: Morphology) -> CommandSource:
        return lambda observations: np.broadcast_to([left, right], (*observations.shape[:2], 2))

    return factory


register_command_source("random", _random(1))
register_command_source("wander", _random(20))
register_command_source("forward", _constant(1.0, 1.0))
register_command_source("spin", _constant(-1.0, 1.0))


def command_source(spec: str, seed: int, morphology: Morphology) -> CommandSource:
    """A command source from ``--commands``: a registered name, ``name:argument`` or ``L,R``."""
    name, _, argument = spec.partition(":")
    if name in COMMAND_SOURCES:
        return COMMAND_SOURCES[name](argument, seed, morphology)
    parts = spec.split(",")
    if len(parts) == 2:
        try:
            left, right = float(parts[0]), float(parts[1])
        except ValueError:
            left = right = float("nan")
        if abs(left) <= 1 and abs(right) <= 1:
            return _constant(left, right)(spec, seed, morphology)
    raise ValueError(
        f"unknown command source {spec!r}: use one of {sorted(COMMAND_SOURCES)} or two wheel commands "
        "in [-1, 1] such as 0.8,1"
    )


def run_episode(
    morphology: Morphology,
    seed: int,
    source: CommandSource,
    task: TaskConfig,
    sim: SimConfig | None = None,
    steps: int | None = None,
    every: int = 1,
) -> tuple[list[Snapshot], WorldBatch]:
    """Run one world for ``steps`` control steps (default: until it is done); a snapshot every ``every``."""
    if every < 1 or (steps is not None and steps < 1):
        raise ValueError("steps and every must be positive")
    batch = WorldBatch([morphology], [seed], task, sim)
    snapshots = [batch.snapshot(0)]
    limit = task.max_steps if steps is None else min(steps, task.max_steps)
    for k in range(1, limit + 1):
        batch.act(source(batch.observe()))
        batch.step()
        if k % every == 0 or batch.done[0]:
            snapshots.append(batch.snapshot(0))
        if batch.done[0]:
            break
    return snapshots, batch


def render(
    snapshots: list[Snapshot],
    sim: SimConfig,
    out: str | Path,
    scale: float = 30.0,
    sensors: bool = True,
    label: str = "",
):
    """``.gif``: every snapshot, animated; ``.png``: the last one. Returns the path written."""
    return render_worlds([(snapshots, sim)], out, scale, sensors, [label])


def clock(snapshot: Snapshot, sim: SimConfig) -> str:
    """What a frame shows of the episode: simulated time and resources collected so far."""
    collected = int(np.count_nonzero(snapshot.status == COLLECTED))
    return f"t {snapshot.step / sim.control_hz:.0f} s, {collected}/{len(snapshot.status)} collected"


def render_worlds(
    runs: list[tuple[list[Snapshot], SimConfig]],
    out: str | Path,
    scale: float = 30.0,
    sensors: bool = True,
    labels: Sequence[str] = (),
):
    """Episodes side by side, left to right (one world each, e.g. one seed in two worlds), each under
    its label and its ``clock``; a run that ended early holds its last frame. ``.gif``: animated;
    ``.png``: the last frames."""
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in (".gif", ".png"):
        raise ValueError(f"output {out} must end in .gif or .png")
    length = max(len(snapshots) for snapshots, _ in runs)
    steps = range(length) if suffix == ".gif" else [length - 1]
    names = [*labels, *[""] * (len(runs) - len(labels))]
    frames = []
    for k in steps:
        shown = [(s[min(k, len(s) - 1)], sim) for s, sim in runs]
        texts = [f"{n}\n{clock(snap, sim)}".strip() for n, (snap, sim) in zip(names, shown, strict=True)]
        frames.append(beside([render_frame(snap, sim, scale, sensors) for snap, sim in shown], texts))
    return save_gif(frames, out) if suffix == ".gif" else save_png(frames[0], out)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m neatm.replay",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--seed", type=int, default=0, help="episode seed (start positions)")
    parser.add_argument("--morphology", default="khepera", help="a named morphology or a JSON file")
    parser.add_argument("--experiment", default="exp2", help="exp1, exp2 or exp3 (table 5)")
    parser.add_argument("--commands", default="wander", help="command source (see above)")
    parser.add_argument(
        "--genome",
        help="a saved genome (genome.json): its network drives every robot, as the evaluator drives it, "
        "and its sensors are the morphology (replaces --morphology and --commands)",
    )
    parser.add_argument("--steps", type=int, default=300, help="control steps (10 per simulated second)")
    parser.add_argument("--every", type=int, default=2, help="keep one frame every this many steps")
    parser.add_argument("--scale", type=float, default=30.0, help="pixels per metre")
    parser.add_argument("--no-sensors", action="store_true", help="do not draw the sensor fields")
    parser.add_argument("--out", default="replay.gif", help="output .gif (animation) or .png (last frame)")
    parser.add_argument(
        "--world", default="report", choices=[*WORLDS, "both"], help="conf/world preset, or both side by side"
    )
    args = parser.parse_args(argv)
    try:
        if Path(args.out).suffix.lower() not in (".gif", ".png"):
            raise ValueError(f"--out {args.out} must end in .gif or .png")
        if args.seed < 0 or args.steps < 1 or args.every < 1 or not args.scale > 0:
            raise ValueError("--seed must be >= 0 and --steps, --every, --scale positive")
        task = task_for(args.experiment)
        if args.genome:
            genome = load_genome(args.genome, SENSOR_CODEC)
            # Decoded as a run with the default configs decodes it.
            decoder = GenomeDecoder.for_run(NEATConfig(), EvaluatorConfig())
            morphology = genome_commands(genome, decoder)[0]

            def make_source():
                return genome_commands(genome, decoder)[1]
        else:
            morphology = get_morphology(args.morphology)

            def make_source():
                return command_source(args.commands, args.seed, morphology)

            make_source()  # a bad --commands fails here
    except (ValueError, OSError) as e:  # MorphologyError and PopulationFileError are ValueErrors
        parser.error(str(e))
    names = ["report", "original"] if args.world == "both" else [args.world]
    runs, lines = [], []
    for name in names:
        sim = world_config(name)
        snapshots, batch = run_episode(
            morphology, args.seed, make_source(), task, sim, args.steps, args.every
        )
        runs.append((snapshots, sim))
        (result,) = batch.results()
        # Equation 5's time bonus assumes the episode ran to its end; a cut replay would earn it unfairly.
        score = (
            f"fitness {result.fitness:.2f}" if batch.done[0] else f"cut before the {task.max_steps}-step end"
        )
        lines.append(
            f"world {name}: {len(snapshots)} snapshot(s), {result.steps} steps, "
            f"value {result.value_collected:g}/{result.value_total:g}, {score}"
        )
    path = render_worlds(runs, args.out, args.scale, not args.no_sensors, names if len(names) > 1 else ())
    frames = max(len(s) for s, _ in runs) if path.suffix == ".gif" else 1
    print(f"{path}: {frames} frame(s); " + "; ".join(lines))


if __name__ == "__main__":
    main()
