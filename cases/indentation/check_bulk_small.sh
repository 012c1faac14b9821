#!/bin/bash
# check_bulk_small.sh CELLMECH SWEEP_FILE WORK_DIR
#
# The bulk sweep for tests (sweeps/bulk_small.sweep: the small coupled indentation at G_inf x0.5,
# x1, x2 of the default bulk): every run finishes, sweep_results.csv has the columns of a bulk
# sweep (the varied G_inf, E and its standard error, the peak force), and E at G_inf x0.5 and x2
# agree within their combined standard error: on this scene the particles under the probe carry
# the load: E changed by less than 2 % over the factor 4 in G_inf at seeds 1 and 2, and here
# (seed 3) by 15 % (19.65, 23.06, 23.14 kPa), against fit errors of 14 to 33 %; measured
# |E(x2) - E(x0.5)| 3.49 kPa against a combined error of 5.51 kPa (docs/bulk.md, section 4).
# Prints "[measure]" lines with each run's E and peak force.
set -euo pipefail
cellmech=$1 sweep=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
"$cellmech" sweep "$sweep" --jobs 1 --threads 1 --output "$out/sweep"
/usr/bin/python3 - "$out/sweep/sweep_results.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
g = "Continuum/Material/Long-term shear modulus"
needed = ["run", "status", "exit_code", g, "young_modulus_kPa", "young_modulus_stderr_kPa",
          "max_force_nN", "coupling_windows"]
missing = [c for c in needed if c not in rows[0]]
if missing:
    sys.exit("FAIL: sweep_results.csv lacks the columns %s" % missing)
if len(rows) != 3 or any(r["status"] != "done" or r["exit_code"] != "0" for r in rows):
    sys.exit("FAIL: not every run finished: %s" % [(r["run"], r["status"]) for r in rows])
rows.sort(key=lambda r: float(r[g]))
for r in rows:
    print("[measure] G_inf %s: E %s +- %s kPa, max force %s nN" % (
        r[g], r["young_modulus_kPa"], r["young_modulus_stderr_kPa"], r["max_force_nN"]))
low, high = rows[0], rows[-1]
difference = abs(float(high["young_modulus_kPa"]) - float(low["young_modulus_kPa"]))
combined = (float(low["young_modulus_stderr_kPa"]) ** 2 + float(high["young_modulus_stderr_kPa"]) ** 2) ** 0.5
print("[measure] |E(x2) - E(x0.5)| = %.3g kPa, combined standard error %.3g kPa" % (difference, combined))
if not difference < combined:
    sys.exit("FAIL: E depends on G_inf beyond the fit's error")
PY
