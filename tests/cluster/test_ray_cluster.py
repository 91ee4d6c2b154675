"""A training run joins a Ray cluster that is already running, as on a cluster's head node.

The test starts the cluster itself (``ray start --head`` on 127.0.0.1, 2 CPUs, its own temp folder and
ports, so that it neither finds nor disturbs another Ray on this machine) and always stops it: every
process of it is in the test's own process group.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time

import pytest

from neatm.train import train

from ..train.helpers import train_config, without_timing
from .cluster_helpers import TINY, environment, neatm_train

pytestmark = [pytest.mark.slow, pytest.mark.ray]
pytest.importorskip("ray")

# Seed 0 collects something at this scale in world=report (30 Hz physics), so the equality below is not
# between two runs that scored nothing.
RUN = ["+experiment=exp1", "method=neatm", "seed=0", *TINY, "replay.enabled=false"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(group: int) -> None:
    """The whole process group of the cluster: politely, then for sure."""
    for sig, wait in ((signal.SIGTERM, 10.0), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(group, sig)
        except ProcessLookupError:
            return
        deadline = time.monotonic() + wait
        while time.monotonic() < deadline:
            try:
                os.killpg(group, 0)
            except ProcessLookupError:
                return
            time.sleep(0.2)


@pytest.fixture
def ray_cluster():
    """``RAY_ADDRESS`` of a one-node cluster started with ``ray start --head``; stopped afterwards."""
    temp = tempfile.mkdtemp(prefix="neatm-ray-", dir="/tmp")  # short: Ray's socket paths live in it
    port = _free_port()
    head = subprocess.Popen(
        [
            shutil.which("ray") or "ray",
            "start",
            "--head",
            "--block",
            "--node-ip-address=127.0.0.1",
            f"--port={port}",
            "--num-cpus=2",
            f"--temp-dir={temp}",
            "--include-dashboard=false",
            "--disable-usage-stats",
            f"--ray-client-server-port={_free_port()}",
            f"--dashboard-agent-listen-port={_free_port()}",
        ],
        env=environment(),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,  # its own process group: every process of the cluster, to stop
    )
    address = f"127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 120
        while True:
            assert head.poll() is None, head.stdout.read()
            status = subprocess.run(
                ["ray", "status", f"--address={address}"], capture_output=True, text=True, env=environment()
            )
            if status.returncode == 0 and "2.0 CPU" in status.stdout:
                break
            assert time.monotonic() < deadline, status.stdout + status.stderr
            time.sleep(1)
        yield address
    finally:
        _stop(head.pid)
        head.wait(timeout=30)
        shutil.rmtree(temp, ignore_errors=True)


def test_a_run_joins_a_running_cluster_and_scores_as_serial(tmp_path, ray_cluster):
    # `auto` finds the cluster as on its head node; RAY_ADDRESS pins it to this one.
    out = neatm_train(
        *RUN,
        "evaluator=ray",
        "evaluator.ray_address=auto",
        "tracking=off",
        "hydra.run.dir=on-ray",
        cwd=tmp_path,
        env=environment(RAY_ADDRESS=ray_cluster),
    )
    assert "Connecting to existing Ray cluster" in out
    on_ray = json.loads((tmp_path / "on-ray" / "checkpoint.json").read_text())

    serial = json.loads(
        train(
            train_config(*RUN, "evaluator=serial", "tracking=off"), tmp_path / "serial"
        ).checkpoint.read_text()
    )
    assert without_timing(on_ray["history"]) == without_timing(serial["history"])
    assert on_ray["population"] == serial["population"]
    assert serial["best_fitness"] > 0
