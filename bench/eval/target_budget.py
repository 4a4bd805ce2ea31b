#!/usr/bin/env python3
"""What the calibration's targets allow end to end (docs/results.md, "The calibration targets
end to end").

The calibration issue asks for q_seg_imu errors of 1 deg median, proximal and medial lengths of
1 mm, fingertip lengths of 2 mm, MCP/CMC centres of 2 mm and p_seg_imu of 2 mm, and, with the
fitted model, fingertip errors within 20 % of those with truth.yaml. This script asks whether
the two agree: for every subject of a study made by bench/eval/study.sh it copies truth.yaml
with random errors whose median is K times each target (one group at a time, then all of them
together), and `handkin eval` runs the estimator with each copy on the subject's flexion and
circles recordings. q_neutral and the intrinsics stay true, so the figures are a lower bound
of what a fit that meets the targets would give.

The errors: a rotation vector per IMU with independent normal components (a 3-D normal's norm
has median 1.538 sd); a length change along next_centre_mm (|normal| has median 0.6745 sd); a
root centre and p_seg_imu shift per axis like the rotations (the middle MCP's z stays 0: it
defines H's y, SPEC §2). Draws are seeded by subject and draw number: the same command gives
the same table.

One more row asks what the calibration gives from ideal sensors: the subject's calibration is
simulated again with `--no-noise` (no sensor errors and no soft-tissue motion; the subject, its
mounting and its joints the same), `handkin fit` fits it, and truth.yaml's intrinsics replace the
fitted ones (an ideal chip has none to fit, the subject's glove has them).

Usage: python3 bench/eval/target_budget.py STUDY_DIR [--draws 2] [--scales 1,0.5,0.25]
       [--out DIR] [--handkin build/apps/handkin] [--jobs N]
Prints a Markdown table (mean over subjects and draws, mm) and writes DIR/target_budget.csv.
"""
import argparse
import copy
import csv
import math
import os
import random
import subprocess
import sys

import yaml

from eval_models import run_eval, write_model

FINGERS = ["thumb", "index", "middle", "ring", "little"]
# Issue targets (median): rotations in degrees, lengths and positions in mm.
TARGETS = {"hand": 1.0, "qseg": 1.0, "length": 1.0, "tip": 2.0, "centres": 2.0, "pimu": 2.0}
LABELS = {
    "hand": "hand q_seg_imu (1 deg)",
    "qseg": "segment q_seg_imu (1 deg)",
    "length": "proximal/medial lengths (1 mm)",
    "tip": "fingertip lengths (2 mm)",
    "centres": "MCP/CMC centres (2 mm)",
    "pimu": "p_seg_imu (2 mm)",
}
NORM3_MEDIAN = 1.5382  # median of the norm of a standard 3-D normal
ABS_MEDIAN = 0.6745    # median of |x| for a standard normal


def qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return [w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2]


def rotation(rng, median_deg):
    v = [rng.gauss(0.0, median_deg / NORM3_MEDIAN * math.pi / 180.0) for _ in range(3)]
    a = math.sqrt(sum(x * x for x in v))
    if a == 0.0:
        return [1.0, 0.0, 0.0, 0.0]
    return [math.cos(a / 2)] + [x / a * math.sin(a / 2) for x in v]


def shift(rng, median_mm):
    return [rng.gauss(0.0, median_mm / NORM3_MEDIAN) for _ in range(3)]


def perturbed(truth, groups, scale, rng):
    """truth.yaml with errors of scale x the targets in `groups`. Every draw is made whatever
    the groups, so that a group's errors are the same alone and together."""
    m = copy.deepcopy(truth)
    t = {g: scale * v for g, v in TARGETS.items()}
    dq = rotation(rng, t["hand"])
    if "hand" in groups:
        m["hand"]["q_seg_imu"] = qmul(m["hand"]["q_seg_imu"], dq)
    for f in FINGERS:
        fd = m["fingers"].get(f)
        if fd is None:
            continue
        d = shift(rng, t["centres"])
        if f == "middle":
            d[2] = 0.0
        if "centres" in groups:
            fd["root_centre_mm"] = [a + b for a, b in zip(fd["root_centre_mm"], d)]
        for k, s in enumerate(fd["segments"].values()):
            dq = rotation(rng, t["qseg"])
            dp = shift(rng, t["pimu"])
            dl = rng.gauss(0.0, (t["length"] if k < 2 else t["tip"]) / ABS_MEDIAN)
            if "qseg" in groups:
                s["q_seg_imu"] = qmul(s["q_seg_imu"], dq)
            if "pimu" in groups:
                s["p_seg_imu_mm"] = [a + b for a, b in zip(s["p_seg_imu_mm"], dp)]
            if (k < 2 and "length" in groups) or (k == 2 and "tip" in groups):
                n = s["next_centre_mm"]
                L = math.sqrt(sum(x * x for x in n))
                s["next_centre_mm"] = [x * (L + dl) / L for x in n]
    return m


def ideal_fit(handkin, truth, calibration_dir, out):
    """The model `handkin fit` makes from the subject's calibration simulated with ideal sensors,
    with truth.yaml's intrinsics; None (and a warning) where the recording does not say how it
    was simulated."""
    meta = yaml.safe_load(open(os.path.join(calibration_dir, "recording.yaml")))
    words = str(meta.get("description", "")).split()
    if "--seed" not in words:
        print(f"target_budget: {calibration_dir}: no simulator seed; no ideal fit",
              file=sys.stderr)
        return None
    seed = words[words.index("--seed") + 1]
    rec = os.path.join(out, "calibration")
    os.makedirs(out, exist_ok=True)
    fitted = os.path.join(out, "fit.yaml")
    for cmd in ([handkin, "simulate", "--protocol", "calibration", "--seed", seed, "--side",
                 str(meta.get("side", "left")), "--no-noise", "--out", rec],
                [handkin, "fit", "--out", fitted, rec]):
        r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            print(f"target_budget: {' '.join(cmd)} failed ({r.returncode}): "
                  f"{r.stderr.strip()}; no ideal fit", file=sys.stderr)
            return None
    m = yaml.safe_load(open(fitted))
    for key in ("intrinsics", "imu_noise"):
        m.pop(key, None)
        if key in truth:
            m[key] = truth[key]
    m.pop("uncertainty", None)
    m.pop("fit", None)
    p = os.path.join(out, "model.yaml")
    write_model(p, m)
    return p


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("study")
    ap.add_argument("--draws", type=int, default=2)
    ap.add_argument("--scales", default="1,0.5,0.25")
    ap.add_argument("--out", default=None)
    ap.add_argument("--handkin", default="build/apps/handkin")
    ap.add_argument("--jobs", default=str(os.cpu_count() or 1))
    a = ap.parse_args()
    study = os.path.abspath(a.study)
    out = os.path.abspath(a.out or os.path.join(study, "target_budget"))
    os.makedirs(os.path.join(out, "models"), exist_ok=True)
    rec_root = os.path.join(study, "recordings")
    subjects = sorted(d for d in os.listdir(rec_root) if os.path.isdir(os.path.join(rec_root, d)))
    scales = [float(s) for s in a.scales.split(",")]
    rows = [("truth.yaml", [], 0.0)]
    rows += [(f"{LABELS[g]} alone", [g], 1.0) for g in TARGETS]
    rows += [(f"all at {s:g} x the targets", list(TARGETS), s) for s in scales]
    rows += [("fit from an ideal-sensor calibration (true intrinsics)", None, 0.0)]
    entries = []
    for si, s in enumerate(subjects):
        truth_path = os.path.join(rec_root, s, "calibration", "truth.yaml")
        recs = [os.path.join(rec_root, s, r) for r in ("flexion", "circles")
                if os.path.isdir(os.path.join(rec_root, s, r))]
        if not (os.path.exists(truth_path) and recs):
            print(f"target_budget: {s}: no truth.yaml or recordings; skipped", file=sys.stderr)
            continue
        truth = yaml.safe_load(open(truth_path))
        for ri, (label, groups, scale) in enumerate(rows):
            if groups is None:
                p = ideal_fit(a.handkin, truth, os.path.join(rec_root, s, "calibration"),
                              os.path.join(out, "ideal", s))
                if p:
                    entries.append({"name": f"{s}-r{ri}-d0", "subject": s, "method": "model",
                                    "model": p, "recordings": recs})
                continue
            for d in range(a.draws if groups else 1):
                rng = random.Random(1000 * (si + 1) + d)
                name = f"{s}-r{ri}-d{d}"
                p = os.path.join(out, "models", f"{name}.yaml")
                write_model(p, perturbed(truth, groups, scale, rng))
                entries.append({"name": name, "subject": s, "method": "model", "model": p,
                                "recordings": recs})
    if not entries:
        sys.exit("target_budget: no subjects with truth.yaml found")
    vals = {}
    for r in run_eval(a.handkin, entries, out, a.jobs):
        ri = int(r["entry"].rsplit("-r", 1)[1].split("-d")[0])
        if r["metric"].endswith("_tip_rms_norm_mm"):
            key = (ri, r["protocol"], r["metric"].split("_")[0])
            vals.setdefault(key, []).append(float(r["value"]))
    cols = [("flexion", f) for f in FINGERS] + [("circles", "index")]
    with open(os.path.join(out, "target_budget.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["model"] + [f"{p}_{f}_tip_mm" for p, f in cols] + ["trials"])
        print("| model | " + " | ".join(f"{f} (flexion)" for f in FINGERS) +
              " | index (circles) |")
        print("|---|" + "--:|" * len(cols))
        for ri, (label, _, _) in enumerate(rows):
            mean = [sum(v) / len(v) if (v := vals.get((ri, p, f))) else float("nan")
                    for p, f in cols]
            n = len(vals.get((ri, "flexion", "index"), []))
            w.writerow([label] + [f"{v:.2f}" for v in mean] + [n])
            print(f"| {label} | " + " | ".join(f"{v:.2f}" for v in mean) + " |")
    print(f"(mean over {len(subjects)} subjects x {a.draws} draws, one per subject for truth.yaml "
          f"and the ideal fit; fingertip RMS norm in mm; {out}/target_budget.csv)")


if __name__ == "__main__":
    main()
