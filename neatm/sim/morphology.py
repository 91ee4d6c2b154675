"""Robot morphologies as data: which sensors a robot carries and where.

A robot's observation vector has ``1 + len(sensors)`` columns: column 0 is the bottom (target-area)
sensor, which every robot has and which has no position; columns 1.. are the positioned sensors in
list order. Angles are radians: bearing around the rim in [-pi, pi] (0 = straight ahead, positive to the
left), orientation off the radial direction in [-pi/2, pi/2].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any

from neatm.jsonio import check_header, read_json, write_json

FORMAT = "neatm.morphology"
VERSION = 1


class MorphologyError(ValueError):
    """A morphology (or its file) is malformed."""


class SensorType(StrEnum):
    IR = "ir"
    ULTRASONIC = "ultrasonic"


@dataclass(frozen=True, slots=True)
class Sensor:
    type: SensorType
    bearing: float
    orientation: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.type, SensorType):
            try:
                object.__setattr__(self, "type", SensorType(self.type))
            except ValueError:
                raise MorphologyError(
                    f"unknown sensor type {self.type!r}; expected one of {[t.value for t in SensorType]}"
                ) from None
        for name, bound in (("bearing", math.pi), ("orientation", math.pi / 2)):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value):
                raise MorphologyError(f"sensor {name} must be a finite number, got {value!r}")
            if abs(value) > bound + 1e-9:
                raise MorphologyError(f"sensor {name} {value} is outside [-{bound:.6f}, {bound:.6f}]")
            object.__setattr__(self, name, float(value))

    def to_dict(self) -> dict[str, Any]:
        return {"type": self.type.value, "bearing": self.bearing, "orientation": self.orientation}


@dataclass(frozen=True, slots=True)
class Morphology:
    sensors: tuple[Sensor, ...]
    name: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "sensors", tuple(self.sensors))
        for s in self.sensors:
            if not isinstance(s, Sensor):
                raise MorphologyError(f"morphology sensors must be Sensor objects, got {s!r}")

    @property
    def n_inputs(self) -> int:
        """Observation columns: the bottom sensor plus one per positioned sensor."""
        return 1 + len(self.sensors)

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "version": VERSION,
            "name": self.name,
            "sensors": [s.to_dict() for s in self.sensors],
        }

    @classmethod
    def from_dict(cls, data: Any, source: str = "morphology") -> Morphology:
        check_header(data, FORMAT, VERSION, source, MorphologyError)
        sensors = data.get("sensors")
        if not isinstance(sensors, list):
            raise MorphologyError(f"{source}: 'sensors' must be a list")
        parsed = []
        for i, s in enumerate(sensors):
            if not isinstance(s, dict) or set(s) != {"type", "bearing", "orientation"}:
                raise MorphologyError(
                    f"{source}: sensor {i} must have exactly the keys type, bearing, orientation; got {s!r}"
                )
            try:
                parsed.append(Sensor(s["type"], s["bearing"], s["orientation"]))
            except MorphologyError as e:
                raise MorphologyError(f"{source}: sensor {i}: {e}") from None
        return cls(tuple(parsed), name=str(data.get("name", "")))

    def save(self, path: str | Path) -> None:
        write_json(path, self.to_dict(), indent=2)

    @classmethod
    def load(cls, path: str | Path) -> Morphology:
        return cls.from_dict(read_json(path, MorphologyError), source=str(path))


def _deg(d: float) -> float:
    return math.radians(d)


#: The report's Khepera III control morphology (section 4.2.4, figure 14c): IR at +-40 and 180 degrees,
#: ultrasonic at 0 and +-90 degrees, all facing outward, plus the bottom sensor: 7 sensors.
KHEPERA = Morphology(
    (
        Sensor(SensorType.IR, _deg(40)),
        Sensor(SensorType.IR, _deg(-40)),
        Sensor(SensorType.IR, math.pi),
        Sensor(SensorType.ULTRASONIC, 0.0),
        Sensor(SensorType.ULTRASONIC, _deg(90)),
        Sensor(SensorType.ULTRASONIC, _deg(-90)),
    ),
    name="khepera",
)

#: The Khepera morphology the original code ran (facts sheet (c), "Khepera morphology": its
#: KheperaIIIMorphology at the report's commit): IR at +-40 degrees, ultrasonic at 0 and +-90, all facing
#: outward, plus the bottom sensor: 6 inputs in the order [bottom, IR +40, IR -40, US 0, US +90, US -90].
#: The 180-degree IR that the report lists was never switched on in any commit.
KHEPERA_ORIGINAL = Morphology(
    tuple(s for s in KHEPERA.sensors if s.bearing != math.pi),
    name="khepera-original",
)

#: NEAT-M's starting morphology. The report says only "identical and minimal" (section 3.2); neatm's
#: documented choice: the bottom sensor plus one IR and one ultrasonic sensor facing forward.
MINIMAL = Morphology(
    (Sensor(SensorType.IR, 0.0), Sensor(SensorType.ULTRASONIC, 0.0)),
    name="minimal",
)

NAMED = {m.name: m for m in (KHEPERA, KHEPERA_ORIGINAL, MINIMAL)}


def get_morphology(name_or_path: str | Path) -> Morphology:
    """A named morphology (``khepera``, ``khepera-original``, ``minimal``) or one loaded from a JSON file."""
    if isinstance(name_or_path, str) and name_or_path in NAMED:
        return NAMED[name_or_path]
    path = Path(name_or_path)
    if path.suffix == ".json" or path.exists():
        return Morphology.load(path)
    raise MorphologyError(
        f"unknown morphology {name_or_path!r}: use one of {sorted(NAMED)} or the path of a JSON file"
    )
