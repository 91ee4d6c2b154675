"""A morphology drawn as in the report's figures 14c and 18: the robot seen from above, each sensor a
cone from its point on the rim (IR red, ultrasonic blue), the bottom sensor a grey mark at the centre.

The drawing is schematic: cone lengths and widths show the sensor type, not the simulated range (the
ultrasonic range is some 30 robot radii, which would hide the robot).
"""

from __future__ import annotations

import math

from matplotlib.axes import Axes
from matplotlib.patches import Circle, FancyArrow, Rectangle, Wedge

from neatm.sim.morphology import Morphology, SensorType

# Robot radius 1; forward is up in the drawing (figure 14c).
CONE = {SensorType.IR: (1.0, 30.0, "tab:red"), SensorType.ULTRASONIC: (1.8, 50.0, "tab:blue")}
FORWARD_DEG = 90.0


def draw_morphology(ax: Axes, morphology: Morphology, title: str = "") -> None:
    ax.add_patch(Circle((0, 0), 1.0, facecolor="0.92", edgecolor="black", zorder=2))
    ax.add_patch(FancyArrow(0, 0, 0, 0.6, width=0.05, color="0.4", zorder=3))  # heading
    ax.add_patch(Rectangle((-0.12, -0.42), 0.24, 0.16, color="0.5", zorder=3))  # bottom sensor
    for s in morphology.sensors:
        length, fov, colour = CONE[s.type]
        rim = math.radians(FORWARD_DEG) + s.bearing
        x, y = math.cos(rim), math.sin(rim)
        heading = math.degrees(rim + s.orientation)
        ax.add_patch(
            Wedge((x, y), length, heading - fov / 2, heading + fov / 2, color=colour, alpha=0.45, zorder=1)
        )
        ax.add_patch(Circle((x, y), 0.07, color=colour, zorder=4))
    reach = 1.1 + max((CONE[s.type][0] for s in morphology.sensors), default=0.0)
    ax.set_xlim(-reach, reach)
    ax.set_ylim(-reach, reach)
    ax.set_aspect("equal")
    ax.set_axis_off()
    n_ir = sum(s.type is SensorType.IR for s in morphology.sensors)
    counts = f"{n_ir} IR, {len(morphology.sensors) - n_ir} ultrasonic + bottom"
    ax.set_title(f"{title}\n{counts}" if title else counts, fontsize=8)
