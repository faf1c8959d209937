#!/usr/bin/env python3
"""Tabulate metrics.json of several runs (methods x seeds) per split, as a Markdown table.

    compare_runs.py [--by-category] NAME=RUN_DIR[,RUN_DIR...] ...

Each NAME is a method; its run directories are its seeds. Per split: the paper's five metrics
(medians over the split's sequences, then averaged over seeds) and both success rates as the mean
over seeds with the per-seed values in brackets; "ended" counts the sequences that ended early
(terminated, fell, diverged: each a failure), summed over seeds. Under every split: the static-object
floor (the object left at its first pose, the hand on the reference) of the first run, from its
metrics.json, which every method must clear.

--by-category adds a second table: per object category (an object's id without its trailing _NN, so
hammer_03 is a hammer), over every evaluated sequence, each method's success at both thresholds
(mean over seeds, the per-seed counts in brackets). A split's rate can hide that a method solves
whole categories and none of others.
"""
import collections
import json
import re
import sys


class InputError(Exception):
    pass


def load(run_dir):
    path = f"{run_dir}/metrics.json"
    try:
        with open(path) as f:
            metrics = json.load(f)
    except FileNotFoundError:
        raise InputError(f"{path}: missing (`dextrack eval` writes it; run it on that run's config first)")
    except json.JSONDecodeError as e:
        raise InputError(f"{path}: not JSON ({e})")
    if "splits" not in metrics:
        raise InputError(f"{path}: no 'splits' (not an evaluation's metrics)")
    return metrics


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 2
    methods = []
    args = argv[1:]
    by_category = "--by-category" in args
    args = [a for a in args if a != "--by-category"]
    if not args:
        print(__doc__)
        return 2
    for arg in args:
        name, _, dirs = arg.partition("=")
        if not dirs:
            print(f"error: expected NAME=RUN_DIR[,RUN_DIR...], got '{arg}'", file=sys.stderr)
            return 2
        try:
            methods.append((name, [load(d) for d in dirs.split(",")]))
        except InputError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
    splits = list(methods[0][1][0]["splits"].keys())
    for name, runs in methods:
        for run in runs:
            missing = [s for s in splits if s not in run["splits"]]
            if missing:
                print(f"error: {name}: a run has no split {', '.join(missing)} (evaluated on other splits than the first run)",
                      file=sys.stderr)
                return 2
    print("| split | method | seeds | ended | R_err | T_err (cm) | E_wrist | E_finger | succ 10cm-20deg-0.8 (%) | succ 10cm-40deg-1.2 (%) |")
    print("|---|---|---|---|---|---|---|---|---|---|")

    def row(split, name, rows):
        mean = lambda key: sum(r[key] for r in rows) / len(rows)
        ended = sum(sum(r.get("ended_early", {}).values()) for r in rows)

        def success(i):
            values = [r["success_percent"][i] for r in rows]
            text = f"{sum(values) / len(values):.1f}"
            return text + (" [" + ", ".join(f"{v:.1f}" for v in values) + "]" if len(values) > 1 else "")
        print(f"| {split} | {name} | {len(rows)} | {ended} | {mean('R_err_rad'):.4f} | {mean('T_err_cm'):.2f} | "
              f"{mean('E_wrist'):.4f} | {mean('E_finger'):.4f} | {success(0)} | {success(1)} |")

    for split in splits:
        for name, runs in methods:
            row(split, name, [r["splits"][split] for r in runs])
        floor = methods[0][1][0].get("floor", {}).get(split)
        if floor is not None:
            row(split, "floor (static object)", [floor])
    if by_category:
        print_by_category(methods)
    return 0


def category(object_id):
    return re.sub(r"_\d+$", "", object_id)


def print_by_category(methods):
    counts = collections.Counter()  # sequences per category, in the first run
    for q in methods[0][1][0].get("sequences", []):
        counts[category(q["object"])] += 1
    print()
    print("| category | sequences | " + " | ".join(f"{name}: succ 10cm-20deg-0.8 / 10cm-40deg-1.2 (%)" for name, _ in methods) + " |")
    print("|---|---|" + "---|" * len(methods))
    for cat in sorted(counts):
        cells = []
        for _, runs in methods:
            per_seed = []
            for run in runs:
                qs = [q for q in run.get("sequences", []) if category(q["object"]) == cat]
                per_seed.append((sum(q["success"][0] for q in qs), sum(q["success"][1] for q in qs), len(qs)))
            strict = sum(100 * a / n for a, _, n in per_seed if n) / len(per_seed)
            loose = sum(100 * b / n for _, b, n in per_seed if n) / len(per_seed)
            seeds = " [" + ", ".join(str(a) for a, _, _ in per_seed) + "]" if len(per_seed) > 1 else ""
            cells.append(f"{strict:.1f}{seeds} / {loose:.1f}")
        print(f"| {cat} | {counts[cat]} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    sys.exit(main(sys.argv))
