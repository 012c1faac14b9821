#!/usr/bin/python3
"""E of coupled runs against the patch radius R_P, as mean and standard error over the seeds of
each radius, against a particles-only ensemble of the same scene (issue 17: the coupled error
should shrink as R_P grows).

    patch_radius_convergence.py OUT.png SWEEP_DIR --reference RUN... [--observable young_modulus_kPa]

SWEEP_DIR: the output of `cellmech sweep cases/indentation/sweeps/patch_radius.sweep`
(sweep_results.csv). RUN: particles-only output folders (summary.json). Prints one line per
radius: the seeds' values, mean +- SE, and the difference to the reference in per cent and in
combined standard errors. Runs without the observable (a failed fit) are left out and counted."""
import argparse
import csv
import json
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def number(text):
    try:
        value = float(text)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def mean_se(values):
    n = len(values)
    m = sum(values) / n
    if n < 2:
        return m, float("nan")
    return m, math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1) / n)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("output")
    parser.add_argument("sweep")
    parser.add_argument("--reference", nargs="+", required=True)
    parser.add_argument("--observable", default="young_modulus_kPa")
    args = parser.parse_args()

    reference = []
    for run in args.reference:
        with open(os.path.join(run, "summary.json")) as f:
            value = number(json.load(f)["results"].get(args.observable))
        if value is not None:
            reference.append(value)
    if len(reference) < 2:
        raise SystemExit("patch_radius_convergence.py: fewer than two reference runs have " +
                         args.observable)
    ref_mean, ref_se = mean_se(reference)

    by_radius = {}
    with open(os.path.join(args.sweep, "sweep_results.csv")) as f:
        for row in csv.DictReader(f):
            radius = float(row["Coupling/Patch radius"])
            by_radius.setdefault(radius, []).append(number(row.get(args.observable)))

    print("reference: %s = %.3f +- %.3f (%d runs)" % (args.observable, ref_mean, ref_se,
                                                      len(reference)))
    radii, means, errors = [], [], []
    for radius in sorted(by_radius):
        values = [v for v in by_radius[radius] if v is not None]
        m, se = mean_se(values)
        combined = math.hypot(se, ref_se)
        print("R_P = %g: %s; %.3f +- %.3f (%d runs, %d without a value); %+.1f %% of the "
              "reference, %.1f combined standard errors" %
              (radius, ", ".join("%.2f" % v for v in values), m, se, len(values),
               len(by_radius[radius]) - len(values), 100 * (m - ref_mean) / ref_mean,
               abs(m - ref_mean) / combined))
        radii.append(radius)
        means.append(m)
        errors.append(se)

    fig, ax = plt.subplots(figsize=(5, 3.6))
    ax.axhspan(ref_mean - 2 * ref_se, ref_mean + 2 * ref_se, color="0.85",
               label="particles-only, mean +- 2 SE (%d runs)" % len(reference))
    ax.axhline(ref_mean, color="0.4", lw=1)
    ax.errorbar(radii, means, yerr=[2 * e for e in errors], fmt="o-", capsize=4,
                label="coupled, mean +- 2 SE")
    ax.set_xlabel("patch radius R_P")
    ax.set_ylabel(args.observable)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.output, dpi=150)


if __name__ == "__main__":
    main()
