import math

import pytest
from PIL import Image

from neatm.morph.draw import draw_individual
from neatm.neat.genome import LinkGene, NodeGene, NodeType
from neatm.sim.config import SimConfig
from neatm.sim.morphology import KHEPERA

from .morph_helpers import genome_with


def test_figure_18_is_written_as_png_with_both_panels(tmp_path):
    g = genome_with(KHEPERA, n_hidden=1)
    hidden = g.hidden_nodes[0].id
    g.links += [LinkGene(100, 3, hidden, -0.7), LinkGene(101, hidden, 8, 0.4, enabled=False)]
    g.links.append(LinkGene(102, 9, 9, 0.2))  # a self-loop on output 1
    g.nodes.append(NodeGene(50, NodeType.HIDDEN, 50))  # an unlinked hidden node still gets a place
    path = tmp_path / "individual.png"
    fig = draw_individual(g, path, title="test")
    net, body = fig.axes
    # Every link is drawn, and each carries its weight; the disabled one is dashed.
    labels = {t.get_text() for t in net.texts}
    assert {"0.50", "-0.70", "0.40", "0.20", "bottom", "IR 40\u00b0", "US -90\u00b0"} <= labels
    styles = [p.get_linestyle() for p in net.patches if hasattr(p, "get_connectionstyle")]
    assert len(styles) == len(g.links) - 1 and sum(s != "-" for s in styles) == 1
    # Six fields on the body: three IR (red), three ultrasonic (blue).
    wedges = [p for p in body.patches if type(p).__name__ == "Wedge"]
    assert len(wedges) == 6
    reds = [w for w in wedges if w.get_facecolor()[0] > w.get_facecolor()[2]]
    assert len(reds) == 3
    image = Image.open(path)
    assert image.format == "PNG" and image.size[0] > image.size[1] > 300


def test_fields_come_from_the_simulator_config():
    g = genome_with(KHEPERA)
    sim = SimConfig().replace(
        sensors={"ir_range": 0.1, "ir_fov": math.radians(20), "ultrasonic_range": 0.3, "ultrasonic_fov": 1.0}
    )
    fig = draw_individual(g, sim=sim)
    wedges = [p for p in fig.axes[1].patches if type(p).__name__ == "Wedge"]
    assert sorted(round(w.r, 3) for w in wedges) == [0.1] * 3 + [0.3] * 3
    ir = next(w for w in wedges if w.r == 0.1)
    assert abs(ir.theta2 - ir.theta1) == pytest.approx(20)
