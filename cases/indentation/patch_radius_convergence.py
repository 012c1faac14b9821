#!/usr/bin/python3
"""E of coupled runs against the patch radius R_P, as mean and standard error over the seeds of
each radius, against a particles-only ensemble of the same scene (issue 17: the coupled error
should shrink as R_P grows).

    patch_radius_convergence.py OUT.png SWEEP_DIR --reference RUN... [--observable young_modulus_kPa]
    patch_radius_convergence.py OUT.png SWEEP_DIR --paired REFERENCE_SWEEP_DIR [--observable ...]

SWEEP_DIR: the output of `cellmech sweep cases/indentation/sweeps/patch_radius.sweep`
(sweep_results.csv). RUN: particles-only output folders (summary.json). Prints one line per
radius: the seeds' values, mean +- SE, and the difference to the reference in per cent and in
combined standard errors. Runs without the observable (a failed fit) are left out and counted.

--paired (the noise-free sweeps, patch_radius_noise_free.sweep against particles_noise_free.sweep):
each coupled run is compared with the particles-only run of the same network (--pair-by, default
Cytoskeleton/Seed).
Per radius it prints, per seed, the relative error of the observable and the relative L2 error
of the force-depth curve over depths 0 to --curve-depth (interpolated onto the particles-only
run's depths), then the mean and standard error of both over the seeds. A second figure,
OUT_curves.png, shows the force-depth curves, a panel per network."""
import argparse
import csv
import json
import math
import os

import matplotlib
import numpy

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


def read_sweep(directory, observable, pair_by):
    """(radius or None, seed) -> (observable, run folder) of a sweep's finished runs."""
    runs = {}
    with open(os.path.join(directory, "sweep_results.csv")) as f:
        for row in csv.DictReader(f):
            radius = number(row.get("Coupling/Patch radius"))
            seed = int(float(row[pair_by]))
            runs[(radius, seed)] = (number(row.get(observable)),
                                    os.path.join(directory, row["run"]))
    return runs


def force_depth(run):
    depth, force = [], []
    with open(os.path.join(run, "force_indentation.csv")) as f:
        for row in csv.DictReader(f):
            depth.append(float(row["depth_um"]))
            force.append(float(row["force_nN"]))
    return depth, force


def curve_error(run, reference_run, max_depth):
    """Relative L2 difference of two force-depth curves on the reference's depths in
    [0, max_depth]; None where either curve does not reach max_depth."""
    depth, force = force_depth(run)
    ref_depth, ref_force = force_depth(reference_run)
    if not depth or not ref_depth or depth[-1] < max_depth or ref_depth[-1] < max_depth:
        return None
    ref_depth, ref_force = numpy.array(ref_depth), numpy.array(ref_force)
    inside = ref_depth <= max_depth
    difference = numpy.interp(ref_depth[inside], depth, force) - ref_force[inside]
    return math.sqrt(numpy.sum(difference ** 2) / numpy.sum(ref_force[inside] ** 2))


def paired(args):
    coupled = read_sweep(args.sweep, args.observable, args.pair_by)
    reference = {seed: value for (_, seed), value in
                 read_sweep(args.paired, args.observable, args.pair_by).items()}
    radii, means, errors, curve_means, curve_errors = [], [], [], [], []
    for radius in sorted({r for r, _ in coupled}):
        relative, curves, lines = [], [], []
        for (r, seed), (value, run) in sorted(coupled.items()):
            if r != radius or seed not in reference or value is None or reference[seed][0] is None:
                continue
            ref_value, ref_run = reference[seed]
            relative.append((value - ref_value) / ref_value)
            curve = curve_error(run, ref_run, args.curve_depth)
            if curve is not None:
                curves.append(curve)
            lines.append("%s %d: %.3f against %.3f (%+.1f %%), curve %s" %
                         (args.pair_by, seed, value, ref_value, 100 * relative[-1],
                          "%.3f" % curve if curve is not None else "-"))
        if not relative:
            continue
        m, se = mean_se(relative)
        mc, sec = mean_se(curves) if curves else (float("nan"), float("nan"))
        mean_abs = sum(abs(v) for v in relative) / len(relative)
        print("R_P = %g: %s" % (radius, "; ".join(lines)))
        print("  %s error %+.1f +- %.1f %% (mean |error| %.1f %%), force-depth L2 error "
              "(0-%.2f um) %.3f +- %.3f, %d networks" %
              (args.observable, 100 * m, 100 * se, 100 * mean_abs, args.curve_depth, mc, sec,
               len(relative)))
        radii.append(radius)
        means.append(100 * m)
        errors.append(100 * se if math.isfinite(se) else 0.0)
        curve_means.append(100 * mc)
        curve_errors.append(100 * sec if math.isfinite(sec) else 0.0)

    fig, ax = plt.subplots(figsize=(5, 3.6))
    ax.axhline(0, color="0.4", lw=1)
    ax.errorbar(radii, means, yerr=errors, fmt="o-", capsize=4,
                label="%s: coupled - particles (mean +- SE)" % args.observable)
    ax.errorbar(radii, curve_means, yerr=curve_errors, fmt="s--", capsize=4,
                label="force-depth curve, relative L2 (0-%.2g um)" % args.curve_depth)
    ax.set_xlabel("patch radius R_P")
    ax.set_ylabel("error against particles-only, same network (%)")
    ax.set_title("no thermal noise, %d networks (%s)" % (len(set(s for _, s in coupled)),
                                                       args.pair_by), fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.output, dpi=150)

    # The curves behind the numbers: one panel per network, particles-only and every radius.
    seeds = sorted(reference)
    fig, axes = plt.subplots(1, len(seeds), figsize=(4 * len(seeds), 3.4), squeeze=False)
    for ax, seed in zip(axes[0], seeds):
        depth, force = force_depth(reference[seed][1])
        ax.plot(depth, force, color="k", lw=2, label="particles-only")
        for (radius, s), (_, run) in sorted(coupled.items()):
            if s == seed:
                depth, force = force_depth(run)
                ax.plot(depth, force, lw=1, label="coupled, R_P = %g" % radius)
        ax.set_xlim(0, args.curve_depth)
        ax.set_title("%s = %d" % (args.pair_by, seed), fontsize=9)
        ax.set_xlabel("depth (um)")
        ax.set_ylabel("force (nN)")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    stem, extension = os.path.splitext(args.output)
    fig.savefig(stem + "_curves" + extension, dpi=150)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("output")
    parser.add_argument("sweep")
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--reference", nargs="+")
    group.add_argument("--paired")
    parser.add_argument("--observable", default="young_modulus_kPa")
    parser.add_argument("--curve-depth", type=float, default=0.8)
    parser.add_argument("--pair-by", default="Cytoskeleton/Seed",
                        help="--paired: the sweep column that names the network")
    args = parser.parse_args()
    if args.paired:
        paired(args)
        return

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
