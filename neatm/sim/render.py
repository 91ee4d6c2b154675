"""Pictures of a foraging world: PNG frames and animated GIFs in the report's colours (figure 10).

Uncollected resources are yellow, collected ones cyan, collected then pushed out magenta; robots are
green circles with a black heading mark (darker green while the pickup heuristic holds a resource);
sensor fields are translucent cones or triangles, as the SimConfig's ``sensor_field``: the IR's blue,
the ultrasonic's (4 m, wide) a faint grey, so that they do not hide the arena; a free robot's pickup
field is a red outline (where it really is); the target area is a pale band along its wall. A frame's
label sits inside it, top left, on a pale box.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from PIL import Image, ImageDraw, ImageFont

from .config import SimConfig
from .morphology import SensorType
from .sensors import field_outline, sensor_model
from .world import COLLECTED, PUSHED_OUT, Snapshot

BACKGROUND = (255, 255, 255)
TARGET_AREA = (222, 235, 222)
WALL = (0, 0, 0)
ROBOT = (40, 170, 60)
ROBOT_HOLDING = (10, 100, 30)
HEADING = (0, 0, 0)
RESOURCE = {0: (255, 220, 0), COLLECTED: (0, 220, 230), PUSHED_OUT: (230, 0, 200)}  # 0: uncollected
SENSOR_FIELD = {SensorType.IR: (40, 90, 200, 110), SensorType.ULTRASONIC: (90, 90, 90, 14)}
LABEL_BOX = (255, 255, 255, 200)
#: Pixels between the image's edge and the arena's wall.
MARGIN = 4
PICKUP_FIELD = (200, 60, 60)


def render_frame(
    snapshot: Snapshot, sim: SimConfig, scale: float = 30.0, sensors: bool = True
) -> Image.Image:
    """One RGB frame of a world; ``scale`` pixels per metre."""
    if not scale > 0:
        raise ValueError(f"scale must be positive, got {scale!r}")
    margin = MARGIN
    size = int(round(sim.arena.arena_size * scale)) + 2 * margin

    def px(x: float, y: float) -> tuple[float, float]:
        return margin + x * scale, margin + (sim.arena.arena_size - y) * scale  # image y points down

    image = Image.new("RGB", (size, size), BACKGROUND)
    draw = ImageDraw.Draw(image)
    draw.rectangle([px(0, sim.arena.target_depth), px(sim.arena.arena_size, 0)], fill=TARGET_AREA)
    draw.rectangle([px(0, sim.arena.arena_size), px(sim.arena.arena_size, 0)], outline=WALL, width=2)

    if sensors and snapshot.morphology.sensors:
        overlay = Image.new("RGBA", image.size, (0, 0, 0, 0))
        fields = ImageDraw.Draw(overlay)
        shown = snapshot.morphology.sensors
        models = [sensor_model(s, sim) for s in shown]
        colours = [SENSOR_FIELD[s.type] for s in shown]
        r = sim.arena.robot_radius
        outlines = [field_outline(*model[:4], sim) for model in models]
        # The wide fields first, so that the IR's small ones stay visible on top.
        order = sorted(range(len(shown)), key=lambda k: shown[k].type is SensorType.IR)
        for x, y, h in snapshot.robots:
            c, s = math.cos(h), math.sin(h)
            for k in order:
                (bearing, orientation, reach, fov, *_), outline, colour = models[k], outlines[k], colours[k]
                if outline is not None:
                    fields.polygon(
                        [px(x + c * u - s * v, y + s * u + c * v) for u, v in outline], fill=colour
                    )
                    continue
                ax, ay = x + r * math.cos(h + bearing), y + r * math.sin(h + bearing)
                axis = math.degrees(h + bearing + orientation)
                cx, cy = px(ax, ay)
                box = [cx - reach * scale, cy - reach * scale, cx + reach * scale, cy + reach * scale]
                half = math.degrees(fov) / 2
                # PIL measures angles clockwise on screen: the world's angle a is -a there.
                fields.pieslice(box, -axis - half, -axis + half, fill=colour)
        image = Image.alpha_composite(image.convert("RGBA"), overlay).convert("RGB")
        draw = ImageDraw.Draw(image)

    for (x, y, a), side, status in zip(snapshot.resources, snapshot.sides, snapshot.status, strict=True):
        c, s = math.cos(a), math.sin(a)
        h = side / 2
        corners = [
            px(x + c * lx - s * ly, y + s * lx + c * ly) for lx, ly in ((-h, -h), (h, -h), (h, h), (-h, h))
        ]
        draw.polygon(corners, fill=RESOURCE[int(status)], outline=(60, 60, 60))

    r = sim.arena.robot_radius
    # The pickup field where it really is: ahead of the rim, or (the original's bug) inside the body.
    ahead = r + sim.pickup.pickup_depth / 2 if sim.pickup.pickup_in_front else 0.0
    field = [
        (-sim.pickup.pickup_depth / 2, -sim.pickup.pickup_width / 2),
        (sim.pickup.pickup_depth / 2, -sim.pickup.pickup_width / 2),
    ]
    field += [
        (sim.pickup.pickup_depth / 2, sim.pickup.pickup_width / 2),
        (-sim.pickup.pickup_depth / 2, sim.pickup.pickup_width / 2),
    ]
    for (x, y, h), held in zip(snapshot.robots, snapshot.attached, strict=True):
        cx, cy = px(x, y)
        draw.ellipse(
            [cx - r * scale, cy - r * scale, cx + r * scale, cy + r * scale],
            fill=ROBOT_HOLDING if held >= 0 else ROBOT,
        )
        draw.line(
            [(cx, cy), px(x + r * math.cos(h), y + r * math.sin(h))],
            fill=HEADING,
            width=max(1, int(scale / 15)),
        )
        if sim.pickup.guidance and held < 0:
            c, s = math.cos(h), math.sin(h)
            corners = [px(x + c * (ahead + fx) - s * fy, y + s * (ahead + fx) + c * fy) for fx, fy in field]
            draw.polygon(corners, outline=PICKUP_FIELD)
    return image


def beside(frames: Sequence[Image.Image], labels: Sequence[str] = (), gap: int = 6) -> Image.Image:
    """Frames side by side, left to right, on the background colour, each with its label (if given)
    inside its top-left corner."""
    if len(frames) == 1 and not labels:
        return frames[0]
    width = sum(f.width for f in frames) + gap * (len(frames) - 1)
    image = Image.new("RGB", (width, max(f.height for f in frames)), BACKGROUND)
    x = 0
    for k, frame in enumerate(frames):
        image.paste(label(frame, labels[k]) if k < len(labels) and labels[k] else frame, (x, 0))
        x += frame.width + gap
    return image


def label(frame: Image.Image, text: str) -> Image.Image:
    """``frame`` with ``text`` inside its top-left corner on a pale box, in the largest font up to 1/32 of
    the frame's width that keeps every line inside the frame."""
    inset = MARGIN + 4
    room = frame.width - 2 * inset - 8
    for size in range(max(10, frame.width // 32), 7, -1):
        font = ImageFont.load_default(size=size)
        box = ImageDraw.Draw(frame).multiline_textbbox((0, 0), text, font=font)
        if box[2] - box[0] <= room:
            break
    overlay = Image.new("RGBA", frame.size, (0, 0, 0, 0))
    ImageDraw.Draw(overlay).rectangle([inset, inset, inset + box[2] + 8, inset + box[3] + 8], fill=LABEL_BOX)
    out = Image.alpha_composite(frame.convert("RGBA"), overlay).convert("RGB")
    ImageDraw.Draw(out).multiline_text((inset + 4, inset + 4), text, font=font, fill=WALL)
    return out


def save_png(frame: Image.Image, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    frame.save(path, format="PNG")
    return path


def save_gif(frames: Sequence[Image.Image], path: str | Path, fps: float = 10.0) -> Path:
    """An animated GIF, looping, at ``fps`` frames per second."""
    if not frames:
        raise ValueError("no frames to save")
    if not fps > 0:
        raise ValueError(f"fps must be positive, got {fps!r}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    first, *rest = [f.convert("P", palette=Image.Palette.ADAPTIVE, colors=64) for f in frames]
    first.save(path, format="GIF", save_all=True, append_images=rest, duration=int(round(1000 / fps)), loop=0)
    return path
