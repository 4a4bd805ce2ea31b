#!/usr/bin/env python3
"""Error budget of a fitted hand model (docs/results.md, "Error budget of the calibration").

For every subject of a study made by bench/eval/study.sh, the fitted model of METHOD is copied
with one group of its parameters replaced by the simulator's truth.yaml, and `handkin eval` runs
the estimator with each copy on the subject's flexion and pinch recordings. The fingertip error
that remains when a group is replaced by its true value shows how much that group costs.

Usage: python3 bench/eval/error_budget.py STUDY_DIR [--method functional] [--out DIR]
       [--handkin build/apps/handkin] [--jobs N]
Prints a Markdown table (median over subjects) and writes DIR/budget.csv.
"""
import argparse
import copy
import csv
import os
import statistics
import subprocess
import sys

import yaml

from eval_models import run_eval, write_model

GROUPS = {
    "nothing (fitted model)": [],
    "q_neutral": ["neutral"],
    "hand q_seg_imu": ["hand"],
    "segment q_seg_imu": ["qseg"],
    "joint centres": ["centres"],
    "p_seg_imu": ["pimu"],
    "intrinsics": ["intr"],
    "all rotations": ["neutral", "hand", "qseg"],
    "rotations and geometry": ["neutral", "hand", "qseg", "centres", "pimu"],
    "everything (= truth.yaml)": ["neutral", "hand", "qseg", "centres", "pimu", "intr"],
}
FINGERS = ["thumb", "index", "middle", "ring", "little"]


def with_truth(fit, truth, groups):
    m = copy.deepcopy(fit)
    if "hand" in groups:
        m["hand"]["q_seg_imu"] = truth["hand"]["q_seg_imu"]
    if "intr" in groups:
        m.pop("intrinsics", None)
        if "intrinsics" in truth:
            m["intrinsics"] = truth["intrinsics"]
    for f, fd in m["fingers"].items():
        td = truth["fingers"][f]
        if "neutral" in groups:
            for j in fd["joints"]:
                fd["joints"][j]["q_neutral"] = td["joints"][j]["q_neutral"]
        if "centres" in groups:
            fd["root_centre_mm"] = td["root_centre_mm"]
        for s in fd["segments"]:
            if "centres" in groups:
                fd["segments"][s]["next_centre_mm"] = td["segments"][s]["next_centre_mm"]
            if "qseg" in groups:
                fd["segments"][s]["q_seg_imu"] = td["segments"][s]["q_seg_imu"]
            if "pimu" in groups:
                fd["segments"][s]["p_seg_imu_mm"] = td["segments"][s]["p_seg_imu_mm"]
    # The uncertainty and fit blocks describe the fitted values; drop them from the copies.
    m.pop("uncertainty", None)
    m.pop("fit", None)
    return m


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study")
    ap.add_argument("--method", default="functional")
    ap.add_argument("--out", default=None)
    ap.add_argument("--handkin", default="build/apps/handkin")
    ap.add_argument("--jobs", default=str(os.cpu_count() or 1))
    a = ap.parse_args()
    study = os.path.abspath(a.study)
    out = os.path.abspath(a.out or os.path.join(study, f"error_budget_{a.method}"))
    os.makedirs(os.path.join(out, "models"), exist_ok=True)
    rec_root = os.path.join(study, "recordings")
    subjects = sorted(d for d in os.listdir(rec_root) if os.path.isdir(os.path.join(rec_root, d)))
    entries = []
    for s in subjects:
        fitted = os.path.join(study, "eval", "models", f"{s}-{a.method}.yaml")
        truth = os.path.join(rec_root, s, "calibration", "truth.yaml")
        if not (os.path.exists(fitted) and os.path.exists(truth)):
            print(f"error_budget: {s}: no {fitted} or {truth}; skipped", file=sys.stderr)
            continue
        fit = yaml.safe_load(open(fitted))
        tru = yaml.safe_load(open(truth))
        for gi, (label, groups) in enumerate(GROUPS.items()):
            p = os.path.join(out, "models", f"{s}-g{gi}.yaml")
            write_model(p, with_truth(fit, tru, groups))
            recs = [os.path.join(rec_root, s, r) for r in ("flexion", "pinch")
                    if os.path.isdir(os.path.join(rec_root, s, r))]
            entries.append({"name": f"{s}-g{gi}", "subject": s, "method": "model", "model": p,
                            "recordings": recs})
    if not entries:
        sys.exit("error_budget: no fitted models found")
    vals = {}
    for r in run_eval(a.handkin, entries, out, a.jobs):
        gi = int(r["entry"].rsplit("-g", 1)[1])
        if r["protocol"] == "flexion" and r["metric"].endswith("_tip_rms_norm_mm"):
            vals.setdefault((gi, r["metric"].split("_")[0]), []).append(float(r["value"]))
        elif r["protocol"] == "pinch" and r["metric"] == "pinch_contact_rms_mm":
            vals.setdefault((gi, "pinch"), []).append(float(r["value"]))
    cols = FINGERS + ["pinch"]
    with open(os.path.join(out, "budget.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["replaced_by_truth"] + cols + ["subjects"])
        print(f"| truth put in for ({a.method} fit) | " +
              " | ".join(f"{c} tip (flexion)" for c in FINGERS) + " | pinch contact |")
        print("|---|" + "--:|" * len(cols))
        for gi, label in enumerate(GROUPS):
            med = [statistics.median(vals[(gi, c)]) if (gi, c) in vals else float("nan")
                   for c in cols]
            n = len(vals.get((gi, "index"), []))
            w.writerow([label] + [f"{v:.2f}" for v in med] + [n])
            print(f"| {label} | " + " | ".join(f"{v:.1f}" for v in med) + " |")
    print(f"(median over {len(subjects)} subjects, mm; {out}/budget.csv)")


if __name__ == "__main__":
    main()
