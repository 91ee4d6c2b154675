"""Ray actors for the dispatcher: the same units of work, on this machine or across a cluster.

Needs the optional `ray` extra (``pip install 'neatm[ray]'``). ``address`` joins an existing cluster
(``"auto"`` or ``"ray://head:10001"``); None starts a local Ray that ``close()`` shuts down again.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from .dispatch import Outcome

try:
    import ray
except ImportError as e:  # pragma: no cover - depends on the installed extras
    raise ImportError("the ray backend needs Ray: pip install 'neatm[ray]'") from e


class _Runner:
    """One actor: runs the function on each unit it is given, one at a time."""

    def __init__(self, function: Callable[[Any], Any]) -> None:
        self.function = function

    def run(self, unit: Any) -> Any:
        return self.function(unit)


@dataclass(eq=False)
class RayWorker:
    actor: Any
    ref: Any = None  # the ObjectRef of the unit in flight


class RayGroup:
    def __init__(self, function: Callable[[Any], Any], address: str | None = None) -> None:
        self.function = function
        self._owns_ray = not ray.is_initialized()
        if self._owns_ray:
            ray.init(address=address, include_dashboard=False, log_to_driver=False)
        # One core per actor: a unit runs single-threaded; no automatic restart, the dispatcher replaces.
        self._actor = ray.remote(num_cpus=1, max_restarts=0)(_Runner)

    def cluster_cores(self) -> int:
        """CPUs of the whole Ray cluster: one actor each when ``workers`` is 0."""
        return max(1, int(ray.cluster_resources().get("CPU", 1)))

    def start(self) -> RayWorker:
        return RayWorker(self._actor.remote(self.function))

    def submit(self, worker: RayWorker, index: int, unit: Any) -> None:
        worker.ref = worker.actor.run.remote(unit)

    def wait(self, busy: Sequence[RayWorker]) -> list[Outcome]:
        ready, _ = ray.wait([w.ref for w in busy], num_returns=1)
        outcomes: list[Outcome] = []
        for worker in busy:
            if worker.ref not in ready:
                continue
            try:
                outcomes.append((worker, "done", ray.get(worker.ref)))
            except ray.exceptions.RayTaskError as e:
                outcomes.append((worker, "error", str(e)))
            except ray.exceptions.RayError as e:  # the actor or its node died
                outcomes.append((worker, "died", f"{type(e).__name__}: {e}"))
            worker.ref = None
        return outcomes

    def stop(self, worker: RayWorker, force: bool) -> None:
        ray.kill(worker.actor)

    def close(self) -> None:
        if self._owns_ray and ray.is_initialized():
            ray.shutdown()
