#!/usr/bin/python3
"""Which variant of a `cellmech study` to pick for a relative error of 1 %, 5 % and 20 %.

Usage: study_recommendations.py STUDY_DIR [OBSERVABLE ...]

Reads STUDY_DIR/pareto.csv. For a scalar observable a variant's relative error is
|mean - reference_mean| / |reference_mean| (whatever the study's error kind); for a curve it is
the study's relative L2 error. A variant qualifies for a target eps when that error is at most
eps; its cost at eps is its CPU seconds per run times the samples that bring its relative
standard error to eps, N = ceil(n (se / |mean| / eps)^2) (at least 1; a deterministic variant
needs one run). The cheapest qualifying variant is printed per target; "none" when no variant is
accurate enough. The reference itself is left out for the observables it is the reference of
(error 0 by construction).
"""
import csv
import json
import math
import sys


def number(text):
    try:
        value = float(text)
        return value if math.isfinite(value) else None
    except (TypeError, ValueError):
        return None


folder = sys.argv[1]
rows = list(csv.DictReader(open(folder + "/pareto.csv")))
reference = json.load(open(folder + "/pareto_plot.json"))["reference"]
wanted = sys.argv[2:] or list(dict.fromkeys(r["observable"] for r in rows))
print("| observable | target | variant | its error | runs (seeds or run lengths) | CPU s |")
print("|---|---|---|---|---|---|")
for name in wanted:
    for target in (0.01, 0.05, 0.2):
        best = None
        for r in rows:
            if r["observable"] != name or (r["variant"] == reference and number(r["error"]) == 0):
                continue
            cpu, n = number(r["cpu_s"]), int(r["n"] or 0)
            mean, se, ref = number(r["mean"]), number(r["se"]), number(r["reference_mean"])
            if r["error_kind"] == "relative L2":
                error, samples = number(r["error"]), 1
            else:
                if mean is None or ref in (None, 0) or se is None or mean == 0:
                    continue
                error = abs(mean - ref) / abs(ref)
                samples = max(1, math.ceil(n * (se / abs(mean) / target) ** 2 * (1 - 1e-12)))
            if error is None or cpu is None or error > target:
                continue
            cost = cpu * samples
            if best is None or cost < best[0]:
                best = (cost, r["variant"], error, samples)
        if best:
            print("| %s | %g %% | %s | %.3g %% | %d | %.3g |"
                  % (name, 100 * target, best[1], 100 * best[2], best[3], best[0]))
        else:
            print("| %s | %g %% | none | | | |" % (name, 100 * target))
