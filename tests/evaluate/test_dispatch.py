"""The dispatcher on local worker processes: results, persistence, dead workers, errors, Ctrl-C."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import psutil
import pytest

from neatm.evaluate.dispatch import Dispatcher, UnitError, WorkerError
from neatm.evaluate.processes import JOIN_TIMEOUT, ProcessGroup

from ._evaluate_helpers import always_die, die_once, fail, sleep, square

#: What make_evaluator preloads: workers fork from a server that has torch imported already.
PRELOAD = ["neatm.evaluate.rollout"]


def _dispatcher(function, workers=2, retries=2) -> Dispatcher:
    return Dispatcher(ProcessGroup(function, "forkserver", PRELOAD), workers, retries)


def _alive(pids: list[int]) -> list[int]:
    return [p for p in pids if psutil.pid_exists(p) and psutil.Process(p).status() != psutil.STATUS_ZOMBIE]


def test_results_in_any_order_and_workers_persist():
    d = _dispatcher(square)
    try:
        assert dict(d.map_unordered(list(range(7)))) == {i: i * i for i in range(7)}
        pids = sorted(w.pid for w in d.workers)
        assert len(pids) == 2
        assert dict(d.map_unordered([3])) == {0: 9}
        assert sorted(w.pid for w in d.workers) == pids  # the same processes serve the next call
    finally:
        d.close()
    assert _alive(pids) == []


def test_killed_worker_is_replaced_and_its_unit_rerun(tmp_path: Path):
    d = _dispatcher(die_once)
    try:
        units = [(str(tmp_path / "marker"), i) for i in range(5)]
        assert dict(d.map_unordered(units)) == {i: i * i for i in range(5)}
        assert d.replaced == 1
        assert len(d.workers) == 2
    finally:
        d.close()


def test_unit_that_always_kills_its_worker_fails_with_a_clear_error():
    d = _dispatcher(always_die, workers=1, retries=2)
    try:
        with pytest.raises(WorkerError, match=r"unit of work 0 killed its worker 3 times.*max_retries=2"):
            list(d.map_unordered([1]))
        assert d.workers == []  # stopped; the next call would start fresh ones
    finally:
        d.close()


def test_exception_in_a_unit_is_reported_with_its_traceback():
    d = _dispatcher(fail, workers=1)
    try:
        with pytest.raises(UnitError, match=r"(?s)unit of work 0 failed.*ValueError: bad unit 5"):
            list(d.map_unordered([5]))
        assert dict(d.map_unordered([])) == {}
    finally:
        d.close()


def test_ctrl_c_stops_cleanly_with_no_orphan_workers(tmp_path: Path):
    script = tmp_path / "ctrl_c.py"
    script.write_text(
        textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(Path(__file__).parent)!r})
        from _evaluate_helpers import sleep
        from neatm.evaluate.dispatch import Dispatcher
        from neatm.evaluate.processes import JOIN_TIMEOUT, ProcessGroup

        d = Dispatcher(ProcessGroup(sleep, "forkserver"), 2, 2)
        pids = lambda: print(" ".join(str(w.pid) for w in d.workers), flush=True)
        try:
            for _ in d.map_unordered([30.0] * 4, on_start=pids):
                pass
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            raise
    """)
    )
    # A terminal's Ctrl-C reaches the whole foreground process group: do the same.
    proc = subprocess.Popen(
        [sys.executable, str(script)], stdout=subprocess.PIPE, text=True, start_new_session=True
    )
    try:
        pids = [int(p) for p in proc.stdout.readline().split()]
        assert len(pids) == 2
        time.sleep(0.5)  # the workers are inside their 30 s units
        os.killpg(proc.pid, signal.SIGINT)
        rest, _ = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert "interrupted" in rest
    assert proc.returncode != 0
    deadline = time.monotonic() + 5
    while _alive(pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _alive(pids) == []


def test_abandoned_map_stops_its_workers_and_the_next_map_is_clean():
    d = _dispatcher(square)
    try:
        results = d.map_unordered(list(range(6)))
        next(results)
        results.close()  # what closing() does when the evaluator fails mid-generation
        assert d.workers == []
        assert dict(d.map_unordered([2, 3])) == {0: 4, 1: 9}
    finally:
        d.close()


def test_a_busy_worker_stopped_at_once_exits_through_python():
    """A stop mid-unit (Ctrl-C, SIGTERM, a failed generation) sends SIGTERM: the worker exits through
    Python, so its libraries' semaphores are released instead of left to the resource tracker's
    "leaked semaphore" warning (a SIGKILL, what it got before, is only for one that hangs)."""
    group = ProcessGroup(sleep, "forkserver", PRELOAD)
    worker = group.start()
    group.submit(worker, 0, 30.0)
    deadline = time.monotonic() + 60
    while not worker.conn.poll(0.1) and time.monotonic() < deadline:  # its "ready": it is in the unit
        pass
    time.sleep(0.5)
    process, started = worker.process, time.monotonic()
    process.close = lambda: None  # stop() closes the process object: keep its exit code readable
    group.stop(worker, force=True)
    assert process.exitcode == 0 and time.monotonic() - started < JOIN_TIMEOUT  # not -SIGKILL
