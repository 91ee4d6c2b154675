"""The collective foraging world: physics, sensors, pickup heuristic, fitness, morphologies.

Names load on first use (PEP 562), so that importing ``neatm.sim.config`` (configs, Hydra's schema)
loads neither pymunk nor numba.
"""

import importlib

#: Each public name and the module that defines it.
_WHERE = {
    **dict.fromkeys(("EXPERIMENTS", "SimConfig", "TaskConfig", "task_for"), ".config"),
    "EpisodeResult": ".episode",
    **dict.fromkeys(
        (
            "KHEPERA",
            "KHEPERA_ORIGINAL",
            "MINIMAL",
            "Morphology",
            "MorphologyError",
            "Sensor",
            "SensorType",
            "get_morphology",
        ),
        ".morphology",
    ),
    **dict.fromkeys(
        ("COLLECTED", "PUSHED_OUT", "UNCOLLECTED", "Scenario", "Snapshot", "WorldBatch"), ".world"
    ),
}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(_WHERE[name], __name__), name)


def __dir__() -> list[str]:
    return __all__
