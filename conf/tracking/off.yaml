# No MLflow: checkpoints and artifacts are still written to the run's output folder.
enabled: false
