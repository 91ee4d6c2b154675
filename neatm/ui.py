"""``python -m neatm.ui``: the MLflow UI on a training store, opened where a researcher expects it.

Starts ``mlflow ui`` on the store the trainer writes (``--store``, else ``MLFLOW_TRACKING_URI``, else
``sqlite:///mlflow.db`` in this folder) and prints the address of the study's runs table: MLflow 3.18
opens a fresh browser on its GenAI view otherwise, with no fitness column. Ctrl-C stops the server.

MLflow's job runner (GenAI jobs; 8 huey consumers that poll while idle, about a quarter of a core) stays
off unless ``--jobs`` is given: the UI only reads the runs, and the cores belong to the runs it watches
(``MLFLOW_SERVER_ENABLE_JOB_EXECUTION=false`` for the server; an explicit value in the environment wins).

Examples:
  python -m neatm.ui
  python -m neatm.ui --store sqlite:////data/neatm/mlflow.db --experiment neatm --port 5001
  python -m neatm.ui --jobs     # with MLflow's job runner (GenAI jobs)
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Mapping

from mlflow.tracking import MlflowClient

from neatm.track import DEFAULT_EXPERIMENT, TrackingConfig, store_exists, tracking_uri, ui_url
from neatm.track.store import UI_HOST, UI_PORT, ensure_experiment

#: MLflow's switch for the server's job runner (mlflow.environment_variables).
JOB_EXECUTION = "MLFLOW_SERVER_ENABLE_JOB_EXECUTION"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m neatm.ui", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--store", help="MLflow store (default: $MLFLOW_TRACKING_URI, else sqlite:///mlflow.db)"
    )
    parser.add_argument("--experiment", default=DEFAULT_EXPERIMENT, help="MLflow experiment (default: neatm)")
    parser.add_argument("--host", default=UI_HOST, help=f"address to serve on (default: {UI_HOST})")
    parser.add_argument("--port", type=int, default=UI_PORT, help=f"port (default: {UI_PORT})")
    parser.add_argument(
        "--jobs", action="store_true", help="start MLflow's job runner too (off: it polls while idle)"
    )
    args = parser.parse_args(argv)
    uri = tracking_uri(TrackingConfig(uri=args.store))
    if uri.startswith(("http://", "https://")):
        parser.error(f"{uri} is a tracking server: its UI is already there")
    if not store_exists(uri):
        parser.error(f"no MLflow store at {uri}: run a training first, or give --store")
    client = MlflowClient(uri)
    # The study's experiment gets the UI's tags here too (a store written before neatm set them).
    found = client.get_experiment_by_name(args.experiment)
    exp_id = ensure_experiment(client, args.experiment) if found is not None else None
    if exp_id is None:
        print(f"neatm.ui: no experiment {args.experiment!r} in {uri} yet; showing all", file=sys.stderr)
    url = ui_url(f"http://{args.host}:{args.port}", exp_id)
    print(f"neatm.ui: MLflow UI for {uri}: open {url}", flush=True)
    command = [sys.executable, "-m", "mlflow", "ui", "--backend-store-uri", uri]
    command += ["--host", args.host, "--port", str(args.port)]
    os.execve(sys.executable, command, server_environment(os.environ, args.jobs))


def server_environment(environment: Mapping[str, str], jobs: bool) -> dict[str, str]:
    """The MLflow server's environment: job execution off unless asked for (``--jobs``) or set already."""
    out = dict(environment)
    if jobs:
        out[JOB_EXECUTION] = "true"
    else:
        out.setdefault(JOB_EXECUTION, "false")
    return out


if __name__ == "__main__":
    main()
