#!/usr/bin/python3
"""Plots of dextrack runs as files (SVG, or PNG with --png), with Debian's matplotlib:
training curves from train.csv (reward, success, losses against environment steps) and per-split
metric bars from metrics.json (both success rates and T_err), one bar per run when several runs
(methods) are given. The run report (report.html) draws the same data in the browser.

  /usr/bin/python3 tools/plot_run.py RUN_DIR [RUN_DIR ...] [--out DIR] [--png]

Writes DIR/training.svg (for the runs with a train.csv) and DIR/splits.svg (for the runs with a
metrics.json); DIR defaults to <first RUN_DIR>/plots.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def fail(message):
    print(f"plot_run: {message}", file=sys.stderr)
    sys.exit(2)


def read_training(run):
    path = os.path.join(run, "train.csv")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        rows = list(csv.DictReader(f))
    need = ["transitions", "mean_reward", "episode_success", "val_success", "policy_loss", "value_loss",
            "imitation_loss"]
    if rows and any(k not in rows[0] for k in need):
        fail(f"{path}: expected the columns {', '.join(need)}")
    columns = {k: [] for k in need}
    for number, row in enumerate(rows, 2):
        for k in need:
            try:
                columns[k].append(float(row[k]))
            except (TypeError, ValueError):
                fail(f"{path}:{number}: {k} = {row[k]!r} is not a number")
    return columns


def read_metrics(run):
    path = os.path.join(run, "metrics.json")
    if not os.path.exists(path):
        return None
    try:
        with open(path) as f:
            m = json.load(f)
    except json.JSONDecodeError as e:
        fail(f"{path}: not valid JSON ({e})")
    if "splits" not in m:
        fail(f"{path}: no 'splits'")
    return m


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out")
    ap.add_argument("--png", action="store_true")
    args = ap.parse_args()
    for run in args.runs:
        if not os.path.isdir(run):
            fail(f"{run}: no such run directory")
    out = args.out or os.path.join(args.runs[0], "plots")
    os.makedirs(out, exist_ok=True)
    ext = "png" if args.png else "svg"
    written = []

    training = [(run, read_training(run)) for run in args.runs]
    training = [(r, t) for r, t in training if t]
    if training:
        fig, axes = plt.subplots(1, 3, figsize=(15, 4))
        for run, t in training:
            label = os.path.basename(os.path.normpath(run))
            x = t["transitions"]
            axes[0].plot(x, t["mean_reward"], label=label)
            axes[1].plot(x, t["episode_success"], label=f"{label}: training episodes")
            val = [(xi, v) for xi, v in zip(x, t["val_success"]) if not math.isnan(v)]
            if val:
                axes[1].plot(*zip(*val), marker="o", label=f"{label}: validation")
            for k in ("policy_loss", "value_loss", "imitation_loss"):
                axes[2].plot(x, t[k], label=f"{label}: {k.replace('_loss', '')}")
        for ax, title in zip(axes, ["mean reward per step", "success (%)", "losses"]):
            ax.set_title(title)
            ax.set_xlabel("environment steps (transitions)")
            ax.legend(fontsize=7)
        fig.tight_layout()
        path = os.path.join(out, f"training.{ext}")
        fig.savefig(path)
        written.append(path)

    metrics = [(run, read_metrics(run)) for run in args.runs]
    metrics = [(r, m) for r, m in metrics if m]
    if metrics:
        splits = list(metrics[0][1]["splits"].keys())
        thresholds = metrics[0][1].get("success_thresholds", [])
        panels = [(f"success {t} (%)", lambda s, k=k: s["success_percent"][k]) for k, t in enumerate(thresholds)]
        panels.append(("T_err (cm, median)", lambda s: s["T_err_cm"]))
        fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 4))
        width = 0.8 / len(metrics)
        for i, (run, m) in enumerate(metrics):
            label = f"{os.path.basename(os.path.normpath(run))} ({m.get('controller', '?')})"
            for ax, (title, value) in zip(axes, panels):
                ax.bar([j + i * width for j in range(len(splits))],
                       [value(m["splits"][s]) if s in m["splits"] else 0 for s in splits], width, label=label)
        for ax, (title, _) in zip(axes, panels):
            ax.set_title(title)
            ax.set_xticks([j + 0.4 - width / 2 for j in range(len(splits))], splits)
            ax.legend(fontsize=7)
        fig.tight_layout()
        path = os.path.join(out, f"splits.{ext}")
        fig.savefig(path)
        written.append(path)
    if not written:
        fail("nothing to plot: no train.csv or metrics.json in " + ", ".join(args.runs))
    for p in written:
        print(f"wrote {p}")


if __name__ == "__main__":
    main()
