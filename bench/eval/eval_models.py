"""Shared by error_budget.py and target_budget.py: run `handkin eval` on a list of model
entries and read back its results."""
import csv
import os
import subprocess
import sys

import yaml


def write_model(path, model):
    with open(path, "w") as fh:
        yaml.safe_dump(model, fh, default_flow_style=None, sort_keys=False)


def run_eval(handkin, entries, out, jobs):
    """Writes OUT/manifest.yaml with `entries` (handkin-eval/1), runs `handkin eval` into
    OUT/eval and returns the rows of its results.csv as dicts."""
    manifest = os.path.join(out, "manifest.yaml")
    with open(manifest, "w") as fh:
        yaml.safe_dump({"format": "handkin-eval/1", "entries": entries}, fh, sort_keys=False)
    r = subprocess.run([handkin, "eval", "--manifest", manifest, "--out",
                        os.path.join(out, "eval"), "--no-report", "--progress", "none", "--jobs",
                        jobs], check=False)
    results = os.path.join(out, "eval", "results.csv")
    if not os.path.exists(results):
        sys.exit(f"{handkin} eval --manifest {manifest} wrote no {results} (exit {r.returncode})")
    with open(results) as fh:
        return list(csv.DictReader(fh))
