"""Equation 4: NEAT's compatibility distance plus the sensor position differences (report s. 3.2.3).

    delta = delta_n + c4 * B + c5 * O

delta_n is equation 3 (``neat_distance``). The report calls B and O "vectors of differences" of the
sensor bearings and orientations, normalised to [-1, 1] first, without saying which sensors are compared
or how a vector becomes a number. neatm's reading, chosen to mirror how equation 3 treats weights:

- Matching sensors are input nodes with the same node id in both genomes (the same ancestral sensor:
  ids come from the run-wide innovation table, as link innovations do). The bottom sensor has no
  position and is left out. Sensors only one genome has already count in delta_n through their links.
- Normalising divides bearings by pi and orientations by pi/2. The bearing difference is taken around
  the circle (a wrapped difference), so two sensors either side of the back of the robot are close, as
  the bearing-wrapping mutation treats them; it is in [0, 1]. The orientation difference is in [0, 2].
- B and O are the mean absolute differences over matching sensors (as equation 3's W is the mean
  absolute weight difference over matching links); 0 when no sensor matches.

The report's runs did it differently (facts sheet (f), "Equation 4"): unwrapped bearing differences
(in [0, 2]) and the bottom sensor counted as a matched pair; ``MorphConfig.wrap_bearing_difference`` and
``MorphConfig.count_bottom_sensor`` select that.
"""

from __future__ import annotations

import math

from neatm.neat.config import NEATConfig
from neatm.neat.genome import Genome
from neatm.neat.speciation import neat_distance
from neatm.sim.morphology import Sensor

from .config import MorphConfig
from .operators import wrap_bearing


def sensor_differences(
    a: Genome, b: Genome, wrap: bool = True, count_bottom: bool = False
) -> tuple[float, float]:
    """(B, O): mean normalised |bearing| and |orientation| differences of matching sensors.

    ``wrap``: bearing differences around the circle; ``count_bottom``: the bottom sensors (input 0 of
    both) are one more matched pair, with no difference.
    """
    sensors_b = {n.id: n.payload for n in b.input_nodes if isinstance(n.payload, Sensor)}
    db = do = 0.0
    matched = 0
    for node in a.input_nodes:
        other = sensors_b.get(node.id)
        if other is None or not isinstance(node.payload, Sensor):
            continue
        diff = node.payload.bearing - other.bearing
        db += abs(wrap_bearing(diff) if wrap else diff) / math.pi
        do += abs(node.payload.orientation - other.orientation) / (math.pi / 2)
        matched += 1
    matched += count_bottom
    if matched == 0:
        return 0.0, 0.0
    return db / matched, do / matched


class SensorDistance:
    """``distance(a, b)`` for the Population: equation 4 with the configs' c1-c3 and c4, c5."""

    def __init__(self, neat_config: NEATConfig, morph_config: MorphConfig) -> None:
        self.neat_config = neat_config
        self.c4, self.c5 = morph_config.c4, morph_config.c5
        self.wrap, self.count_bottom = morph_config.wrap_bearing_difference, morph_config.count_bottom_sensor

    def __call__(self, a: Genome, b: Genome) -> float:
        delta_n = neat_distance(a, b, self.neat_config)
        if math.isinf(delta_n):  # incompatible by equation 3's rule already
            return delta_n
        bearing, orientation = sensor_differences(a, b, self.wrap, self.count_bottom)
        return delta_n + self.c4 * bearing + self.c5 * orientation
