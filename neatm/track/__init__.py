"""MLflow tracking of training runs and the pictures it stores."""

from .config import DEFAULT_EXPERIMENT, DEFAULT_TRACKING_URI, TrackingConfig, tracking_uri
from .metrics import GENERATION_METRICS, episode_summary, generation_metrics, mean_leader_distance
from .mlflow_tracker import MlflowTracker, flatten
from .plots import fitness_curve
from .store import PrepareStore, prepare_store, store_exists, ui_hint, ui_url

__all__ = [
    "DEFAULT_EXPERIMENT",
    "DEFAULT_TRACKING_URI",
    "GENERATION_METRICS",
    "MlflowTracker",
    "PrepareStore",
    "TrackingConfig",
    "fitness_curve",
    "flatten",
    "episode_summary",
    "generation_metrics",
    "mean_leader_distance",
    "prepare_store",
    "store_exists",
    "ui_hint",
    "ui_url",
    "tracking_uri",
]
