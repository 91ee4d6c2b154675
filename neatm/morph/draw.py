"""The report's figure 18: an individual's network graph beside its robot seen from above.

Left: the network, inputs (bias first, then the bottom sensor and each positioned sensor, labelled with
type and bearing) on the left, outputs on the right, hidden nodes between them by their distance from the
inputs; every link carries its weight, disabled links are dashed. Right: the robot body from above,
heading up, each sensor's field (a cone, or the original's triangle, as the SimConfig says) drawn from
its place on the rim, IR fields red and ultrasonic fields blue. Fields longer than
``max_drawn_range`` are cut there so the body stays visible.
"""

from __future__ import annotations

import math
from pathlib import Path

from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch, Polygon, Wedge

from neatm.neat.genome import Genome, NodeType
from neatm.sim.config import SimConfig
from neatm.sim.morphology import Morphology, SensorType
from neatm.sim.sensors import field_outline

from .genes import N_OUTPUTS, morphology_of

FIELD_COLOURS = {SensorType.IR: "tab:red", SensorType.ULTRASONIC: "tab:blue"}


def sensor_fields(sim: SimConfig) -> dict[SensorType, tuple[float, float]]:
    """(range in metres, full field of view in radians) of each sensor type, as the simulator models it."""
    return {
        SensorType.IR: (sim.sensors.ir_range, sim.sensors.ir_fov),
        SensorType.ULTRASONIC: (sim.sensors.ultrasonic_range, sim.sensors.ultrasonic_fov),
    }


def _layout(genome: Genome) -> dict[int, tuple[float, float]]:
    """Node id -> (x, y): inputs at x 0, outputs at x 1, hidden by hop distance from the inputs."""
    sources = [n.id for n in genome.nodes if n.type in (NodeType.BIAS, NodeType.INPUT)]
    depth = dict.fromkeys(sources, 0)
    frontier = list(sources)
    while frontier:
        nxt = []
        for lk in genome.links:
            if lk.source in frontier and lk.target not in depth:
                depth[lk.target] = depth[lk.source] + 1
                nxt.append(lk.target)
        frontier = nxt
    hidden = genome.hidden_nodes
    max_depth = max((depth.get(n.id, 1) for n in hidden), default=0)
    columns: dict[float, list[int]] = {}
    for n in genome.nodes:
        if n.type in (NodeType.BIAS, NodeType.INPUT):
            x = 0.0
        elif n.type == NodeType.OUTPUT:
            x = 1.0
        else:
            x = depth.get(n.id, 1) / (max_depth + 1)
        columns.setdefault(x, []).append(n.id)
    pos = {}
    for x, ids in columns.items():
        for i, node_id in enumerate(ids):
            pos[node_id] = (x, 1.0 - (i + 1) / (len(ids) + 1))
    return pos


def _node_label(genome: Genome, node_id: int) -> str:
    node = genome.node(node_id)
    if node.type == NodeType.BIAS:
        return "bias"
    if node.type == NodeType.INPUT:
        if node.payload is None:
            return "bottom"
        kind = "IR" if node.payload.type == SensorType.IR else "US"
        return f"{kind} {math.degrees(node.payload.bearing):.0f}\u00b0"
    if node.type == NodeType.OUTPUT:
        index = genome.output_nodes.index(node)
        if len(genome.output_nodes) == N_OUTPUTS:  # a robot's: its wheel commands, left then right
            return ("left wheel", "right wheel")[index]
        return f"out {index}"
    return ""


def draw_network(ax, genome: Genome) -> None:
    """The network graph: link weights written on the links, disabled links dashed."""
    pos = _layout(genome)
    for lk in genome.links:
        (x0, y0), (x1, y1) = pos[lk.source], pos[lk.target]
        style = "-" if lk.enabled else "--"
        colour = "0.15" if lk.enabled else "0.55"
        width = 0.6 + 1.8 * min(abs(lk.weight), 1.0)
        if lk.source == lk.target:
            ax.add_patch(Circle((x0, y0 + 0.035), 0.03, fill=False, ls=style, ec=colour, lw=width))
            ax.text(x0, y0 + 0.075, f"{lk.weight:.2f}", ha="center", fontsize=6)
            continue
        # Recurrent links (pointing left or straight down a column) bend so they do not hide forward ones.
        bend = 0.0 if x1 > x0 else 0.35
        ax.add_patch(
            FancyArrowPatch(
                (x0, y0),
                (x1, y1),
                arrowstyle="-|>",
                mutation_scale=8,
                shrinkA=9,
                shrinkB=9,
                connectionstyle=f"arc3,rad={bend}",
                ls=style,
                color=colour,
                lw=width,
            )
        )
        # The label sits a third of the way along, where links fanning out of one node are still apart.
        lx, ly = x0 + (x1 - x0) / 3, y0 + (y1 - y0) / 3
        ax.text(
            lx,
            ly,
            f"{lk.weight:.2f}",
            fontsize=6,
            ha="center",
            va="center",
            bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.8},
        )
    for node_id, (x, y) in pos.items():
        node = genome.node(node_id)
        face = {NodeType.BIAS: "0.85", NodeType.INPUT: "white", NodeType.OUTPUT: "white"}.get(
            node.type, "0.7"
        )
        if node.type == NodeType.INPUT and node.payload is not None:
            face = FIELD_COLOURS[node.payload.type]
        ax.add_patch(Circle((x, y), 0.025, fc=face, ec="black", zorder=3))
        label = _node_label(genome, node_id)
        if label:
            ha, dx = ("right", -0.04) if x == 0.0 else ("left", 0.04)
            ax.text(x + dx, y, label, ha=ha, va="center", fontsize=7)
    ax.set_xlim(-0.3, 1.25)
    ax.set_ylim(-0.05, 1.05)
    ax.set_aspect("auto")
    ax.axis("off")


def draw_morphology(
    ax, morphology: Morphology, sim: SimConfig | None = None, max_drawn_range: float = 0.6
) -> None:
    """The robot from above, heading up: each sensor's field from its place on the rim.

    Ranges, fields of view and the body size are the simulator's (``sim``, default ``SimConfig()``).
    """
    sim = sim or SimConfig()
    fields = sensor_fields(sim)
    robot_radius = sim.arena.robot_radius
    for s in morphology.sensors:
        sensor_range, fov = fields[s.type]
        # Bearing 0 is straight ahead (drawn up), positive to the left: screen angle = bearing + 90 deg.
        rim = s.bearing + math.pi / 2
        centre = (robot_radius * math.cos(rim), robot_radius * math.sin(rim))
        heading = math.degrees(rim + s.orientation)
        half = math.degrees(fov) / 2
        style = {"fc": FIELD_COLOURS[s.type], "alpha": 0.3, "ec": FIELD_COLOURS[s.type]}
        reach = min(sensor_range, max_drawn_range)
        outline = field_outline(s.bearing, s.orientation, reach, fov, sim)
        if outline is not None:  # the robot's frame has its heading along x; drawn up, so turned 90 deg
            ax.add_patch(Polygon([(-v, u) for u, v in outline], closed=True, **style))
        else:
            ax.add_patch(Wedge(centre, reach, heading - half, heading + half, **style))
        ax.plot(*centre, "o", color=FIELD_COLOURS[s.type], ms=4, zorder=4)
    ax.add_patch(Circle((0, 0), robot_radius, fc="0.9", ec="black", zorder=3))
    ax.annotate(
        "",
        (0, robot_radius * 0.8),
        (0, -robot_radius * 0.3),
        zorder=5,
        arrowprops={"arrowstyle": "-|>", "color": "black"},
    )
    lim = 1.05 * (robot_radius + max_drawn_range)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(f"{len(morphology.sensors)} sensors + bottom; IR red, ultrasonic blue", fontsize=8)


def draw_individual(
    genome: Genome,
    path: str | Path | None = None,
    sim: SimConfig | None = None,
    title: str | None = None,
) -> Figure:
    """Figure 18 for one genome; written as PNG when ``path`` is given. ``sim`` gives the sensor fields."""
    fig = Figure(figsize=(10, 4.5))
    net_ax, body_ax = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.4, 1]})
    draw_network(net_ax, genome)
    draw_morphology(body_ax, morphology_of(genome), sim)
    fig.suptitle(title or f"genome {genome.id}, fitness {genome.fitness:.3f}", fontsize=10)
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig
