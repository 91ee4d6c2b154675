"""Running units of work on a set of replaceable workers, surviving workers that die.

The scheduling, retry and clean-up logic lives here once; a ``WorkerGroup`` (local processes in
``processes.py``, Ray actors in ``ray_backend.py``) only knows how to start, feed, wait on and stop its
kind of worker. Each unit runs whole on one worker, so where it runs never changes what it returns.
"""

from __future__ import annotations

from collections import Counter, deque
from collections.abc import Callable, Generator, Sequence
from typing import Any, Literal, Protocol

Outcome = tuple[Any, Literal["done", "error", "died"], Any]


class WorkerError(RuntimeError):
    """A unit of work kept killing its workers: the generation cannot be evaluated."""


class UnitError(RuntimeError):
    """A unit of work raised an exception inside a worker (a bug, not a fault: it is not retried)."""


class WorkerGroup(Protocol):
    def start(self) -> Any:
        """Start one worker and return its handle."""

    def submit(self, worker: Any, index: int, unit: Any) -> None:
        """Give ``worker`` unit ``index``; a worker found dead shows up as "died" in ``wait``."""

    def wait(self, busy: Sequence[Any]) -> list[Outcome]:
        """Block until at least one busy worker has an outcome: (worker, kind, result | message)."""

    def stop(self, worker: Any, force: bool) -> None:
        """Stop a worker: politely (finish, then exit) or at once."""

    def close(self) -> None:
        """Release what the group itself holds (after all its workers are stopped)."""


class Dispatcher:
    """A persistent set of ``n_workers`` workers from ``group``, started on first use."""

    def __init__(self, group: WorkerGroup, n_workers: int, max_retries: int) -> None:
        if n_workers < 1:
            raise ValueError(f"n_workers must be >= 1, got {n_workers}")
        self.group = group
        self.n_workers = n_workers
        self.max_retries = max_retries
        self.replaced = 0  # workers replaced after dying, over the dispatcher's life
        self._idle: list[Any] = []
        self._busy: dict[Any, int] = {}

    @property
    def workers(self) -> list[Any]:
        return self._idle + list(self._busy)

    @property
    def busy(self) -> list[Any]:
        """Workers holding a unit right now."""
        return list(self._busy)

    def map_unordered(
        self, units: Sequence[Any], on_start: Callable[[], None] | None = None
    ) -> Generator[tuple[int, Any]]:
        """Yield (index, result) for every unit as it finishes.

        A unit whose worker dies is put back at the front of the queue on a fresh worker, up to
        ``max_retries`` times. On any exception (or when the caller stops iterating) every worker is
        stopped at once, since busy ones hold stale work; the next call starts fresh ones.
        """
        if self._busy:  # an earlier map was abandoned mid-way: its workers hold stale units
            self.stop(force=True)
        deaths: Counter[int] = Counter()
        queue = deque(range(len(units)))
        try:
            while len(self.workers) < self.n_workers:
                self._idle.append(self.group.start())
            if on_start is not None:
                on_start()
            while queue or self._busy:
                while queue and self._idle:
                    worker, index = self._idle.pop(), queue.popleft()
                    self._busy[worker] = index
                    self.group.submit(worker, index, units[index])
                for worker, kind, payload in self.group.wait(list(self._busy)):
                    index = self._busy.pop(worker)
                    if kind == "done":
                        self._idle.append(worker)
                        yield index, payload
                    elif kind == "error":
                        self._idle.append(worker)
                        raise UnitError(f"unit of work {index} failed in a worker:\n{payload}")
                    else:
                        self.group.stop(worker, force=True)
                        deaths[index] += 1
                        if deaths[index] > self.max_retries:
                            raise WorkerError(
                                f"unit of work {index} killed its worker {deaths[index]} times "
                                f"(last: {payload}); giving up after max_retries={self.max_retries}"
                            )
                        self.replaced += 1
                        self._idle.append(self.group.start())
                        queue.appendleft(index)
        except BaseException:
            self.stop(force=True)
            raise

    def stop(self, force: bool = False) -> None:
        """Stop every worker (the dispatcher stays usable: the next map starts new ones)."""
        workers, self._idle, self._busy = self.workers, [], {}
        for worker in workers:
            self.group.stop(worker, force=force)

    def close(self) -> None:
        self.stop()
        self.group.close()
