# MLflow: uri null means MLFLOW_TRACKING_URI if set, else the embedded sqlite:///mlflow.db (+ ./mlruns).
enabled: true
uri: null
experiment_name: neatm
