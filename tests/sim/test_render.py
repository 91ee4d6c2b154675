"""Rendering: a replay of a few hundred steps into a temporary folder, and its frames."""

import numpy as np
import pytest
from PIL import Image

from neatm.replay import clock, command_source, main, render, run_episode
from neatm.sim import KHEPERA, MINIMAL, SensorType, SimConfig, task_for
from neatm.sim.render import MARGIN, RESOURCE, ROBOT, SENSOR_FIELD, label, render_frame


def colours(image: Image.Image) -> set[tuple[int, int, int]]:
    return {
        tuple(int(v) for v in c) for c in np.unique(np.asarray(image.convert("RGB")).reshape(-1, 3), axis=0)
    }


def test_replay_gif_frames(tmp_path):
    sim = SimConfig()
    source = command_source("wander", 4, KHEPERA)
    snapshots, batch = run_episode(KHEPERA, 4, source, task_for("exp2"), sim, steps=200, every=10)
    assert [s.step for s in snapshots] == list(range(0, 201, 10))
    path = render(snapshots, sim, tmp_path / "replay.gif", scale=12)
    with Image.open(path) as gif:
        assert gif.n_frames == len(snapshots)
        assert gif.size == (12 * 20 + 8,) * 2
        gif.seek(gif.n_frames - 1)
        last = gif.convert("RGB")
    assert RESOURCE[0] in colours(last)  # uncollected resources are yellow
    first, final = (np.asarray(render_frame(s, sim, 12)) for s in (snapshots[0], snapshots[-1]))
    assert not np.array_equal(first, final)  # the robots moved


def test_png_colours_follow_figure_10():
    sim = SimConfig()
    snapshots, _ = run_episode(MINIMAL, 1, command_source("0,0", 1, MINIMAL), task_for("exp2"), sim, steps=1)
    snap = snapshots[-1]
    snap.status[:3] = [0, 1, 2]  # uncollected, collected, collected then pushed out
    seen = colours(render_frame(snap, sim, scale=10, sensors=False))
    assert {RESOURCE[0], RESOURCE[1], RESOURCE[2], ROBOT} <= seen
    with_fields = colours(render_frame(snap, sim, scale=10, sensors=True))
    assert len(with_fields) > len(seen)  # translucent sensor fields blend new colours


def test_replay_command_line(tmp_path, capsys):
    out = tmp_path / "last.png"
    main(["--seed", "2", "--morphology", "minimal", "--steps", "5", "--commands", "0.5,1", "--out", str(out)])
    assert out.exists() and "5 steps" in capsys.readouterr().out
    morph = tmp_path / "m.json"
    KHEPERA.save(morph)
    main(
        [
            "--seed",
            "2",
            "--morphology",
            str(morph),
            "--steps",
            "4",
            "--every",
            "2",
            "--out",
            str(tmp_path / "a.gif"),
        ]
    )
    with Image.open(tmp_path / "a.gif") as gif:
        assert gif.n_frames == 3


@pytest.mark.parametrize(
    "argv", [["--commands", "fly"], ["--morphology", "nope"], ["--experiment", "exp9"], ["--out", "x.mp3"]]
)
def test_replay_refuses_bad_arguments(argv, tmp_path):
    with pytest.raises(SystemExit):
        main([*argv, "--steps", "1"])


def test_fields_drawn_as_the_sim_shapes_them():
    """Cones or the original's triangles (facts sheet (c)): 3.5 m out along an ultrasonic axis lies inside
    the 4 m cone but beyond the triangle's 3.28 m reach; just beside the apex both are drawn."""
    from neatm.sim import Morphology, Sensor, SensorType

    from ._sim_scenes import scene

    us = Morphology((Sensor(SensorType.ULTRASONIC, 0.0),), name="us")
    frames = {}
    for shape in ("cone", "triangle"):
        sim = SimConfig().replace(sensors={"sensor_field": shape, "ultrasonic_fov": 1.22})
        batch = scene([[5.0, 10.0, 0.0]], [[2.0, 18.0, 0.0]], sim=sim, morphology=us)
        frames[shape] = np.asarray(render_frame(batch.snapshot(0), sim, scale=20))

    def pixel(frame, x, y):
        return tuple(int(v) for v in frame[int(round(4 + (20 - y) * 20)), int(round(4 + x * 20))])

    white = (255, 255, 255)
    assert pixel(frames["cone"], 5.15 + 3.5, 10.0) != white
    assert pixel(frames["triangle"], 5.15 + 3.5, 10.0) == white
    assert pixel(frames["cone"], 5.15 + 1.0, 10.0) == pixel(frames["triangle"], 5.15 + 1.0, 10.0) != white


def test_replay_renders_both_worlds_side_by_side(tmp_path, capsys):
    out = tmp_path / "worlds.png"
    main("--seed 3 --world both --commands forward --steps 20 --scale 10 --out".split() + [str(out)])
    with Image.open(out) as image:
        assert image.size == (2 * (10 * 20 + 8) + 6, 10 * 20 + 8)
        left, right = np.asarray(image)[:, :208], np.asarray(image)[:, 214:]
    assert not np.array_equal(left, right)  # the same seed, two worlds
    printed = capsys.readouterr().out
    assert "world report" in printed and "world original" in printed


def test_each_frame_says_when_it_is_and_what_is_collected():
    sim = SimConfig()
    still = command_source("0,0", 1, MINIMAL)
    snapshots, _ = run_episode(MINIMAL, 1, still, task_for("exp2"), sim, steps=120)
    snap = snapshots[-1]
    snap.status[:] = 0
    snap.status[:2] = 1
    assert clock(snap, sim) == f"t 12 s, 2/{len(snap.status)} collected"  # 120 steps at 10 Hz


def test_a_label_stays_inside_its_frame_and_the_wide_fields_stay_faint():
    sim = SimConfig()
    snapshots, _ = run_episode(KHEPERA, 1, command_source("0,0", 1, KHEPERA), task_for("exp2"), sim, steps=1)
    frame = render_frame(snapshots[-1], sim, scale=15)
    text = "exp2 x neatm, seed 12: generation 249 best\nt 1000 s, 15/15 collected"
    shown = np.asarray(label(frame, text))
    assert shown.shape == np.asarray(frame).shape
    # the text is drawn (dark pixels near the top left) and the right edge is untouched: it fits
    assert (shown[MARGIN:40, MARGIN:60] < 60).any()
    np.testing.assert_array_equal(shown[:, -MARGIN - 2 :], np.asarray(frame)[:, -MARGIN - 2 :])
    assert SENSOR_FIELD[SensorType.ULTRASONIC][3] < SENSOR_FIELD[SensorType.IR][3] / 4
