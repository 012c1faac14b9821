#!/usr/bin/python3
"""Log-sensitivities d ln(obs) / d ln(p) of a case's observables to the bulk parameters, from the
one-at-a-time bulk sweeps (docs/bulk.md, section 4).

Each SWEEP_DIR is the output folder of one `cellmech sweep` of a bulk_<parameter>*.sweep file: one
bulk parameter p varied (three values around the default), optionally Integrator/Seed. For each
observable the script fits

    ln obs = a_seed + s ln p

over the folder's finished runs (one intercept per seed, so that a seed's offset, shared by the
runs of that seed, does not enter the slope s). Two uncertainties of s are printed, "s +- SE
(bound)":

- SE, the least-squares standard error from the fit's residuals (n - seeds - 1 degrees of
  freedom). Runs of one seed share the network and the thermal history, so their difference is
  much less noisy than two independent runs; the residuals measure that noise.
- bound: the same slope's standard error if every run had independent noise as large as the
  scatter between seeds at the default (the runs at the middle value of every folder, each folder
  with other seeds, give the standard deviation sigma of ln obs): sigma / sqrt(S_xx), S_xx the sum
  over the runs of (ln p - mean of ln p for its seed)^2. It holds even where the seeds'
  correlation does not.

Usage:
  bulk_sensitivity.py --observables young_modulus_kPa,max_force_nN --figure OUT.png
                      --title TITLE [--centre tau_1=0.1] SWEEP_DIR [SWEEP_DIR ...]
Prints a Markdown table (one row per parameter, one column per observable: s +- SE (bound)), the
default's mean +- SE of each observable, and draws each seed's obs / obs(same seed at the default)
against p / p_default, log-log, one panel per observable, with the fitted slopes (dashed).
"""

import argparse
import csv
import math
import os
import statistics

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

SEED = "Integrator/Seed"
SHORT = {
    "Continuum/Material/Long-term shear modulus": "G_inf",
    "Continuum/Material/Branch shear moduli": "G_1",
    "Continuum/Material/Branch relaxation times": "tau_1",
    "Continuum/Material/Poisson ratio": "nu",
}


def number(text):
    try:
        value = float(text)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def read_sweep(folder):
    with open(os.path.join(folder, "sweep_results.csv")) as f:
        rows = [r for r in csv.DictReader(f) if r["status"] in ("done", "reused")]
    parameters = [p for p in SHORT if p in rows[0]]
    if len(parameters) != 1:
        raise SystemExit("%s: expected one varied bulk parameter, found %s" % (folder, parameters))
    return parameters[0], rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--observables", required=True)
    parser.add_argument("--figure", required=True)
    parser.add_argument("--title", default="")
    parser.add_argument("--centre", action="append", default=[],
                        help="SHORT=VALUE: the default of a parameter whose sweep does not have it "
                             "in the middle (tau_1=0.1 for x1, x2, x4)")
    parser.add_argument("folders", nargs="+")
    args = parser.parse_args()
    observables = args.observables.split(",")

    sweeps = [read_sweep(folder) for folder in args.folders]
    # The default: the middle value of each parameter; its runs over all folders are independent
    # seeds.
    middles = {}
    for parameter, rows in sweeps:
        values = sorted({number(r[parameter]) for r in rows})
        middles[parameter] = values[len(values) // 2]
    for item in args.centre:
        short, value = item.split("=")
        full = [p for p, name in SHORT.items() if name == short]
        if not full:
            raise SystemExit("--centre: unknown parameter %s" % short)
        middles[full[0]] = float(value)
    default = {o: [] for o in observables}
    # Folders may share their centre runs (the same scene copied into each, as the full-size
    # bulk_*.sweep files do): a run counts once, known by its seed and its observables.
    seen = set()
    for parameter, rows in sweeps:
        for r in rows:
            if number(r[parameter]) == middles[parameter]:
                key = (r.get("Integrator/Seed"),) + tuple(r.get(o) for o in observables)
                if key in seen:
                    continue
                seen.add(key)
                for o in observables:
                    if number(r.get(o)) is not None and number(r[o]) > 0:
                        default[o].append(number(r[o]))

    print("default (x1 runs of every folder, independent seeds; a shared run counts once):")
    sigma = {}
    for o in observables:
        v = default[o]
        if len(v) >= 2:
            sigma[o] = statistics.stdev([math.log(x) for x in v])
            print("  %s: %.4g +- %.2g (mean +- SE of %d runs; sd of ln %.3f)"
                  % (o, statistics.mean(v), statistics.stdev(v) / math.sqrt(len(v)), len(v),
                     sigma[o]))
        else:
            print("  %s: %d runs with a value" % (o, len(v)))

    fig, axes = plt.subplots(1, len(observables), figsize=(4.2 * len(observables), 4), squeeze=False)
    table = {}
    for parameter, rows in sweeps:
        name = SHORT[parameter]
        mid = middles[parameter]
        for k, o in enumerate(observables):
            points = [(math.log(number(r[parameter]) / mid), math.log(number(r[o])), r.get(SEED, ""))
                      for r in rows if number(r.get(o)) is not None and number(r[o]) > 0]
            seeds = sorted({s for _, _, s in points})
            mean_x = {s: statistics.mean(x for x, _, t in points if t == s) for s in seeds}
            mean_y = {s: statistics.mean(y for _, y, t in points if t == s) for s in seeds}
            sxx = sum((x - mean_x[s]) ** 2 for x, _, s in points)
            sxy = sum((x - mean_x[s]) * (y - mean_y[s]) for x, y, s in points)
            dof = len(points) - len(seeds) - 1
            if sxx > 0 and o in sigma and dof > 0:
                slope = sxy / sxx
                residual = sum((y - mean_y[s] - slope * (x - mean_x[s])) ** 2 for x, y, s in points)
                table[(name, o)] = "%+.3f +- %.3f (%.2f)" % (
                    slope, math.sqrt(residual / dof / sxx), sigma[o] / math.sqrt(sxx))
            else:
                slope = None
                table[(name, o)] = "n/a (%d runs with a value)" % len(points)
            # Each seed's runs relative to its own run at the default: the seed's offset drops out.
            colour = None
            for s in seeds:
                own = sorted((x, y) for x, y, t in points if t == s)
                base = [y for x, y in own if x == 0]
                if not base:
                    continue
                line = axes[0][k].plot([math.exp(x) for x, _ in own],
                                       [math.exp(y - base[0]) for _, y in own], "o-",
                                       color=colour, alpha=0.7,
                                       label="%s: s = %s" % (name, table[(name, o)])
                                       if colour is None else None)
                colour = line[0].get_color()
            if slope is not None and colour is not None:
                grid = [math.exp(min(x for x, _, _ in points)), math.exp(max(x for x, _, _ in points))]
                axes[0][k].plot(grid, [g ** slope for g in grid], "--", color=colour)
    for k, o in enumerate(observables):
        ax = axes[0][k]
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("p / p_default")
        ax.set_ylabel("%s / its seed's value at the default" % o)
        ax.legend(fontsize=7)
    if args.title:
        fig.suptitle(args.title)
    fig.tight_layout()
    fig.savefig(args.figure, dpi=120)

    print()
    print("| p | " + " | ".join("d ln %s / d ln p" % o for o in observables) + " |")
    print("|---|" + "---|" * len(observables))
    for parameter, _ in sweeps:
        name = SHORT[parameter]
        print("| %s | " % name + " | ".join(table[(name, o)] for o in observables) + " |")


if __name__ == "__main__":
    main()
