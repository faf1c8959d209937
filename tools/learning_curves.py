#!/usr/bin/python3
"""Learning curves of several methods over seeds: validation success and reward per step against
environment steps, from each run's train.csv, as a Markdown table and a plot (Debian's matplotlib).

  /usr/bin/python3 tools/learning_curves.py NAME=RUN_DIR[,RUN_DIR...] ... [--out FILE] [--rows N]

Each NAME is a method, its run directories its seeds (as in compare_runs.py). A curve has a point
where every seed of the method validated (train.eval_every; the same cadence in every seed); the
table shows the mean over seeds with the per-seed values in brackets at N evenly spaced points
(default 8) and at the end, and the best point of each method. FILE (.svg or .png, default
curves.svg) draws the mean with the range over seeds as a band. Validation is on the held-out
split the runs validate on (train.validation_split), so these are the numbers checkpoints are
chosen by, not test results.
"""
import argparse
import csv
import math
import os
import sys


class InputError(Exception):
    pass


def read_validations(run):
    """{transitions: (success %, reward per step)} of the rows of run/train.csv that validated."""
    path = os.path.join(run, "train.csv")
    if not os.path.exists(path):
        raise InputError(f"{path}: missing (`dextrack train` or `dextrack flywheel` writes it)")
    with open(path) as f:
        rows = list(csv.DictReader(f))
    need = ["transitions", "val_success", "val_reward"]
    if not rows or any(k not in rows[0] for k in need):
        raise InputError(f"{path}: expected the columns {', '.join(need)}")
    out = {}
    for number, row in enumerate(rows, 2):
        try:
            x, success, reward = int(float(row["transitions"])), float(row["val_success"]), float(row["val_reward"])
        except (TypeError, ValueError):
            raise InputError(f"{path}:{number}: transitions, val_success or val_reward is not a number")
        if not math.isnan(success):
            out[x] = (success, reward)
    if not out:
        raise InputError(f"{path}: no row validated (train.validation_split empty?)")
    return out


def method_curve(name, runs):
    """(transitions, [[success per seed]], [[reward per seed]]) at the points every seed validated."""
    seeds = [read_validations(r) for r in runs]
    common = sorted(set.intersection(*(set(s) for s in seeds)))
    if not common:
        raise InputError(f"{name}: its runs never validated at the same number of transitions "
                         "(give them the same train.eval_every and horizon)")
    success = [[s[x][0] for s in seeds] for x in common]
    reward = [[s[x][1] for s in seeds] for x in common]
    return common, success, reward


def cell(values, digits=1):
    mean = sum(values) / len(values)
    if len(values) == 1:
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f} [" + ", ".join(f"{v:.{digits}f}" for v in values) + "]"


def table(methods, rows):
    """Markdown: one row per chosen point, one column per method (success %, reward per step)."""
    points = sorted(set.union(*(set(c[0]) for _, c in methods)))
    step = max(1, len(points) // rows)
    chosen = points[step - 1::step]
    if points[-1] not in chosen:
        chosen.append(points[-1])
    head = "| transitions | " + " | ".join(f"{n}: val success (%) | {n}: val reward/step" for n, _ in methods) + " |"
    lines = [head, "|" + "---|" * (1 + 2 * len(methods))]
    for x in chosen:
        cells = []
        for _, (xs, success, reward) in methods:
            if x in xs:
                i = xs.index(x)
                cells += [cell(success[i]), cell(reward[i], 3)]
            else:
                cells += ["–", "–"]
        lines.append(f"| {x} | " + " | ".join(cells) + " |")
    lines.append("")
    for name, (xs, success, _) in methods:
        means = [sum(v) / len(v) for v in success]
        best = max(range(len(xs)), key=lambda i: means[i])
        lines.append(f"{name}: best mean validation success {means[best]:.1f} % at {xs[best]} transitions "
                     f"({len(success[0])} seed{'s' if len(success[0]) > 1 else ''}); at the end {means[-1]:.1f} %")
    return "\n".join(lines)


def plot(methods, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    for name, (xs, success, reward) in methods:
        for ax, values in zip(axes, (success, reward)):
            mean = [sum(v) / len(v) for v in values]
            line, = ax.plot(xs, mean, label=f"{name} ({len(values[0])} seeds)" if len(values[0]) > 1 else name)
            if len(values[0]) > 1:
                ax.fill_between(xs, [min(v) for v in values], [max(v) for v in values], color=line.get_color(), alpha=0.2)
    for ax, title in zip(axes, ["validation success (%), mean and range over seeds", "validation reward per step"]):
        ax.set_title(title)
        ax.set_xlabel("environment steps (transitions)")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("methods", nargs="+", metavar="NAME=RUN_DIR[,RUN_DIR...]")
    ap.add_argument("--out", default="curves.svg")
    ap.add_argument("--rows", type=int, default=8)
    args = ap.parse_args(argv)
    if not args.out.endswith((".svg", ".png")):
        raise InputError(f"--out {args.out}: give a .svg or .png file")
    methods = []
    for arg in args.methods:
        name, sep, dirs = arg.partition("=")
        runs = [d for d in dirs.split(",") if d]
        if not sep or not name or not runs:
            raise InputError(f"'{arg}': expected NAME=RUN_DIR[,RUN_DIR...]")
        methods.append((name, method_curve(name, runs)))
    print(table(methods, max(1, args.rows)))
    plot(methods, args.out)
    print(f"\nwrote {args.out}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except InputError as e:
        print(f"learning_curves: {e}", file=sys.stderr)
        sys.exit(2)
