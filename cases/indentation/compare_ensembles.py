#!/usr/bin/python3
"""Force-depth curves of two seed ensembles of one indentation scene (e.g. Model=particles against
Model=coupled): binned means with standard errors over the seeds, and the bins where the two
differ by more than two combined standard errors.

    compare_ensembles.py OUT.png --a LABEL RUN... [--b LABEL RUN...] [--curve LABEL RUN]
                         [--bin 0.05] [--max-depth 1]

RUN: a run's output folder (force_indentation.csv). Prints one line per bin and a summary. Without
--b it draws and prints the one ensemble's binned means. --curve adds one deterministic run (a
Model=continuum run, which has no thermal noise) as a line, binned the same way, and counts the
bins where it lies within two standard errors of each ensemble's mean."""
import argparse
import csv
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def curve(folder):
    with open(os.path.join(folder, "force_indentation.csv")) as f:
        rows = list(csv.DictReader(f))
    return [(float(r["depth_um"]), float(r["force_nN"])) for r in rows]


def bin_means(run, width, n):
    """One run's mean force in each of n depth bins of the given width (None where empty)."""
    sums, counts = [0.0] * n, [0] * n
    for d, f in curve(run):
        k = int(d / width)
        if 0 <= k < n:
            sums[k] += f
            counts[k] += 1
    return [s / c if c else None for s, c in zip(sums, counts)]


def binned(runs, width, top):
    n = int(round(top / width))
    per_run = [bin_means(run, width, n) for run in runs]
    stats = []
    for k in range(n):
        values = [r[k] for r in per_run if r[k] is not None]
        if len(values) < 2:
            stats.append(None)
            continue
        m = sum(values) / len(values)
        var = sum((v - m) ** 2 for v in values) / (len(values) - 1)
        stats.append((m, math.sqrt(var / len(values)), len(values)))
    return stats


def main():
    p = argparse.ArgumentParser()
    p.add_argument("png")
    p.add_argument("--a", nargs="+", required=True)
    p.add_argument("--b", nargs="+", default=None)
    p.add_argument("--curve", nargs=2, default=None, metavar=("LABEL", "RUN"))
    p.add_argument("--bin", type=float, default=0.05)
    p.add_argument("--max-depth", type=float, default=1.0)
    args = p.parse_args()
    label_a, runs_a = args.a[0], args.a[1:]
    label_b, runs_b = (args.b[0], args.b[1:]) if args.b else (None, [])
    a = binned(runs_a, args.bin, args.max_depth)
    b = binned(runs_b, args.bin, args.max_depth) if args.b else [None] * len(a)
    if not args.b:
        for k, sa in enumerate(a):
            if sa is not None:
                print(f"depth {(k + 0.5) * args.bin:.3f} um: {label_a} {sa[0]:.4f} +- {sa[1]:.4f} nN ({sa[2]} runs)")
    within = compared = 0
    xs, fig = [], plt.figure(figsize=(6, 4))
    for k, (sa, sb) in enumerate(zip(a, b)):
        if sa is None or sb is None:
            continue
        d = (k + 0.5) * args.bin
        se = math.hypot(sa[1], sb[1])
        ok = abs(sa[0] - sb[0]) <= 2 * se
        compared += 1
        within += ok
        xs.append(d)
        print(f"depth {d:.3f} um: {label_a} {sa[0]:.4f} +- {sa[1]:.4f} nN ({sa[2]} runs), "
              f"{label_b} {sb[0]:.4f} +- {sb[1]:.4f} nN ({sb[2]} runs), "
              f"{'within' if ok else 'OUTSIDE'} 2 SE")
    for stats, label in ((a, label_a), (b, label_b)) if args.b else ((a, label_a),):
        pts = [((k + 0.5) * args.bin, s) for k, s in enumerate(stats) if s is not None]
        plt.errorbar([x for x, _ in pts], [s[0] for _, s in pts], yerr=[s[1] for _, s in pts],
                     marker="o", ms=3, capsize=2, label=f"{label} ({len(runs_a if label == label_a else runs_b)} seeds)")
    if args.curve:
        label_c, run_c = args.curve
        c = bin_means(run_c, args.bin, len(a))
        for stats, label in ((a, label_a), (b, label_b)) if args.b else ((a, label_a),):
            near = total = 0
            for k, (sc, se) in enumerate(zip(c, stats)):
                if sc is None or se is None:
                    continue
                total += 1
                near += abs(sc - se[0]) <= 2 * se[1]
            print(f"{label_c}: {near} of {total} depth bins within 2 standard errors of {label}")
        pts = [((k + 0.5) * args.bin, v) for k, v in enumerate(c) if v is not None]
        plt.plot([x for x, _ in pts], [v for _, v in pts], "k-", lw=1.2, label=f"{label_c} (deterministic)")
    plt.xlabel("depth [um]")
    plt.ylabel("probe force [nN]")
    plt.legend()
    plt.tight_layout()
    plt.savefig(args.png, dpi=120)
    if args.b:
        print(f"{within} of {compared} depth bins within 2 combined standard errors")


if __name__ == "__main__":
    main()
