"""The collective foraging world: physics, sensors, pickup heuristic, fitness, morphologies."""

from .morphology import KHEPERA, MINIMAL, Morphology, MorphologyError, Sensor, SensorType, get_morphology

__all__ = ["KHEPERA", "MINIMAL", "Morphology", "MorphologyError", "Sensor", "SensorType", "get_morphology"]
