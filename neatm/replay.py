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
  python -m neatm.replay --run outputs/2026-01-01/12-00-00 --steps 1000 --out best.gif
  python -m neatm.replay --run outputs/.../checkpoint.json --heldout --scenario 2 --out heldout.gif
  python -m neatm.replay --seed 3 --genome my_genome.json --steps 1000 --out best.gif

A run's replay (``--run``, or a genome inside a run's folder) is the episode it was scored on: its world,
task and decoder (its protocol's activation), the scenario of ``--generation`` (its layout when the run
used ``layouts: fixed``) or a held-out layout.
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
from neatm.sim.world import COLLECTED, Scenario, Snapshot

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
    scenario: Scenario | int,
    source: CommandSource,
    task: TaskConfig,
    sim: SimConfig | None = None,
    steps: int | None = None,
    every: int = 1,
) -> tuple[list[Snapshot], WorldBatch]:
    """Run one world of ``scenario`` (or a plain seed) for ``steps`` control steps (default: until it is
    done); a snapshot every ``every``."""
    if every < 1 or (steps is not None and steps < 1):
        raise ValueError("steps and every must be positive")
    batch = WorldBatch([morphology], [scenario], task, sim)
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
    return f"t {snapshot.step / sim.physics.control_hz:.0f} s, {collected}/{len(snapshot.status)} collected"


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
    parser.add_argument("--seed", type=int, help="episode seed (start positions; default 0)")
    parser.add_argument("--morphology", default="khepera", help="a named morphology or a JSON file")
    parser.add_argument("--experiment", help="exp1, exp2 (the default) or exp3 (table 5)")
    parser.add_argument("--commands", default="wander", help="command source (see above)")
    parser.add_argument(
        "--genome",
        help="a saved genome (genome.json): its network drives every robot, as the evaluator drives it, "
        "and its sensors are the morphology (replaces --morphology and --commands). Inside a run's "
        "folder (RUN/best/genome.json) it is replayed as --run RUN",
    )
    parser.add_argument(
        "--run",
        help="a training run's folder, checkpoint.json or config.yaml: its world, task, decoder and "
        "scenarios, and its best genome unless --genome is given (replaces --seed, --experiment, --world)",
    )
    parser.add_argument(
        "--generation", type=int, help="--run: the generation whose scenario to replay (default: its last)"
    )
    parser.add_argument("--scenario", type=int, default=0, help="--run: which of its runs (default 0)")
    parser.add_argument("--heldout", action="store_true", help="--run: a held-out layout (--scenario's)")
    parser.add_argument("--steps", type=int, default=300, help="control steps (10 per simulated second)")
    parser.add_argument("--every", type=int, default=2, help="keep one frame every this many steps")
    parser.add_argument("--scale", type=float, default=30.0, help="pixels per metre")
    parser.add_argument("--no-sensors", action="store_true", help="do not draw the sensor fields")
    parser.add_argument("--out", default="replay.gif", help="output .gif (animation) or .png (last frame)")
    parser.add_argument(
        "--world", choices=[*WORLDS, "both"], help="conf/world preset (default report) or both"
    )
    args = parser.parse_args(argv)
    try:
        if Path(args.out).suffix.lower() not in (".gif", ".png"):
            raise ValueError(f"--out {args.out} must end in .gif or .png")
        if (args.seed or 0) < 0 or args.steps < 1 or args.every < 1 or not args.scale > 0:
            raise ValueError("--seed must be >= 0 and --steps, --every, --scale positive")
        if args.run is None and args.genome and _run_folder(Path(args.genome)) is not None:
            args.run = str(_run_folder(Path(args.genome)))
        episodes, note = _run_episodes(args) if args.run else _free_episodes(args)
    except (ValueError, OSError) as e:  # MorphologyError, PopulationFileError, ConfigError are ValueErrors
        parser.error(str(e))
    runs, lines = [], []
    for name, morphology, scenario, make_source, task, sim in episodes:
        snapshots, batch = run_episode(morphology, scenario, make_source(), task, sim, args.steps, args.every)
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
    names = [e[0] for e in episodes]
    path = render_worlds(runs, args.out, args.scale, not args.no_sensors, names if len(names) > 1 else ())
    frames = max(len(s) for s, _ in runs) if path.suffix == ".gif" else 1
    print(f"{path}: {frames} frame(s); " + "; ".join(lines) + note)


def _run_folder(genome: Path) -> Path | None:
    """The run folder a saved genome sits in (RUN/best/genome.json), if it is one."""
    folder = genome.resolve().parent.parent
    return folder if (folder / "checkpoint.json").exists() or (folder / "config.yaml").exists() else None


def _run_episodes(args):
    """A run's episode: its world, task and decoder, the scenario it scored its genome on."""
    # The training package is imported only here: neatm.train's own replay imports this module.
    from neatm.train.replay import load_run, run_decoder, run_scenario

    given = [f"--{n}" for n in ("seed", "experiment", "world") if getattr(args, n) is not None]
    if given:
        raise ValueError(f"--run takes the world, task and scenarios from the run: drop {', '.join(given)}")
    config, done = load_run(args.run)
    folder = Path(args.run) if Path(args.run).is_dir() else Path(args.run).parent
    genome = load_genome(args.genome or folder / "best" / "genome.json", SENSOR_CODEC)
    generation = args.generation if args.generation is not None else max((done or 1) - 1, 0)
    if generation < 0 or (done is not None and generation >= done):
        raise ValueError(f"--generation {generation}: the run has generations 0 to {(done or 1) - 1}")
    scenario = run_scenario(config, generation, args.scenario, args.heldout)
    decoder = run_decoder(config)
    morphology = genome_commands(genome, decoder)[0]
    episode = (config.world, morphology, scenario, lambda: genome_commands(genome, decoder)[1])
    where = "" if args.heldout else f"generation {generation}, "
    return [(*episode, config.task, config.sim)], f" ({where}{scenario.describe()})"


def _free_episodes(args):
    """An episode of a named world, a seed and a morphology or a genome decoded as a default run."""
    if args.generation is not None or args.heldout or args.scenario:
        raise ValueError("--generation, --scenario and --heldout need --run")
    seed, task = args.seed or 0, task_for(args.experiment or "exp2")
    note = ""
    if args.genome:
        genome = load_genome(args.genome, SENSOR_CODEC)
        decoder = GenomeDecoder.for_run(NEATConfig(), EvaluatorConfig())
        note = " (decoded as a protocol=report run; --run decodes it as its own run did)"
        morphology = genome_commands(genome, decoder)[0]

        def make_source():
            return genome_commands(genome, decoder)[1]
    else:
        morphology = get_morphology(args.morphology)

        def make_source():
            return command_source(args.commands, seed, morphology)

        make_source()  # a bad --commands fails here
    world = args.world or "report"
    names = ["report", "original"] if world == "both" else [world]
    return [(name, morphology, seed, make_source, task, world_config(name)) for name in names], note


if __name__ == "__main__":
    main()
