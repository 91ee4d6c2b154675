"""Local worker processes for the dispatcher: one pipe each, started with spawn or forkserver.

A worker ignores SIGINT (Ctrl-C reaches the whole process group; the parent alone decides how to stop)
and exits by itself when its pipe closes, so a parent that dies leaves no worker behind for long. A busy
worker is stopped with SIGTERM, on which it exits through Python, so that its semaphores are released
(a SIGKILL leaves them to the resource tracker's "leaked semaphore" warning); SIGKILL only if it hangs.
"""

from __future__ import annotations

import multiprocessing as mp
import signal
import sys
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any

from .dispatch import Outcome

#: Seconds a worker gets to exit after being asked (or killed) before the next step.
JOIN_TIMEOUT = 5.0


def _exit(signum, frame) -> None:
    sys.exit(0)


def _serve(conn: Connection, function: Callable[[Any], Any]) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _exit)
    conn.send(("ready", None))
    while True:
        try:
            message = conn.recv()
        except (EOFError, OSError):
            return
        if message is None:
            return
        try:
            reply = ("done", function(message))
        except Exception:
            reply = ("error", traceback.format_exc())
        try:
            conn.send(reply)
        except (BrokenPipeError, OSError):
            return


@dataclass(eq=False)
class LocalWorker:
    process: Any  # multiprocessing Process (its class depends on the start method)
    conn: Connection
    dead: bool = False
    ready: bool = False  # it got through start-up (importing the parent's main module, unpickling)

    @property
    def pid(self) -> int:
        return self.process.pid


class ProcessGroup:
    """Workers that each run ``function`` on the units they are given."""

    def __init__(
        self, function: Callable[[Any], Any], start_method: str = "forkserver", preload: Sequence[str] = ()
    ) -> None:
        self.function = function
        self._ctx = mp.get_context(start_method)
        if start_method == "forkserver" and preload:
            # Imported once in the fork server, so a new or replacement worker starts in milliseconds.
            self._ctx.set_forkserver_preload(list(preload))

    def start(self) -> LocalWorker:
        parent, child = self._ctx.Pipe()
        process = self._ctx.Process(
            target=_serve, args=(child, self.function), daemon=True, name="neatm-evaluator"
        )
        process.start()
        child.close()
        return LocalWorker(process, parent)

    def submit(self, worker: LocalWorker, index: int, unit: Any) -> None:
        try:
            worker.conn.send(unit)
        except (BrokenPipeError, OSError):
            worker.dead = True

    def wait(self, busy: Sequence[LocalWorker]) -> list[Outcome]:
        outcomes: list[Outcome] = [(w, "died", self._death(w)) for w in busy if w.dead]
        if outcomes:
            return outcomes
        ready = set(wait([w.conn for w in busy] + [w.process.sentinel for w in busy]))
        for w in busy:
            if w.conn not in ready and w.process.sentinel not in ready:
                continue
            try:
                # A reply sent just before dying still counts; a worker that died mid-unit has none.
                kind, payload = w.conn.recv() if w.conn.poll() else (None, None)
            except (EOFError, OSError):
                kind = None
            if kind == "ready":
                w.ready = True
            else:
                outcomes.append((w, kind, payload) if kind else (w, "died", self._death(w)))
        return outcomes if outcomes else self.wait(busy)

    @staticmethod
    def _death(worker: LocalWorker) -> str:
        worker.process.join(JOIN_TIMEOUT)
        message = f"worker pid {worker.pid} exited with code {worker.process.exitcode}"
        if not worker.ready:
            message += (
                " before it started: see its traceback above; a script that starts an evaluator must "
                "guard its main code with `if __name__ == '__main__':`"
            )
        return message

    def stop(self, worker: LocalWorker, force: bool) -> None:
        if not force:
            try:
                worker.conn.send(None)
            except (BrokenPipeError, OSError):
                pass
        elif worker.process.is_alive():
            worker.process.terminate()
        worker.process.join(JOIN_TIMEOUT)
        if worker.process.is_alive():
            worker.process.kill()
            worker.process.join(JOIN_TIMEOUT)
        worker.conn.close()
        worker.process.close()

    def close(self) -> None:
        pass
