#!/usr/bin/env bash
# check_study.sh DRIVER STUDY_FILES_DIR WORK_DIR
#
# `cellmech study` with the test-only cli_probe case (tiny.study): every run in its folder, the
# reference's runs first, pareto.csv with the errors and sample counts worked out by hand, the
# plot, and a re-run that reuses every run and writes the same pareto.csv.
#
# The probe's work is A R (N + 1) / (2 N) for N ramp steps, amplitude A and radius R = 2.5. Mean
# amplitude 1.2 (seeds 1 and 1.4), its standard error 0.2: relative 1/6, so 2 (1/6 / 0.05)^2 = 22.2
# -> 23 seeds for 5 %. Relative error of the work against N = 40: (N + 1) / (2 N) / 0.5125 - 1 =
# 0.0732 (N = 10), 0.0244 (N = 20). Peak force A: error 0 standard errors. The curves A t
# against the mean 1.2 t: relative L2 errors 1/6 and 1/6.
set -euo pipefail

driver=$1 files=$2 work_dir=$3
rm -rf "$work_dir"
mkdir -p "$work_dir"
cd "$work_dir"

fail() {
  echo "FAIL: $*"
  for f in stdout.txt stderr.txt; do [[ -f $f ]] && { echo "--- $f:"; cat "$f"; }; done
  exit 1
}

pareto_check() {
  /usr/bin/python3 - "$1" <<'PY' || fail "pareto.csv: $1"
import csv, sys
rows = list(csv.DictReader(open("out/pareto.csv")))
row = {(r["variant"], r["observable"]): r for r in rows}
def near(a, b, tol=1e-9):
    return abs(float(a) - b) <= tol * max(1.0, abs(b))
sys.exit(0 if eval(sys.argv[1]) else 1)
PY
}

"$driver" study "$files/tiny.study" --threads 1 --output out >stdout.txt 2>stderr.txt ||
  fail "exit code $?"
for run in reference__amplitude_1 reference__amplitude_1.4 steps_10__amplitude_1.4 steps_20__amplitude_1; do
  [[ -f out/$run/summary.json ]] || fail "no out/$run/summary.json"
  [[ -f out/$run/sweep_process.json ]] || fail "no out/$run/sweep_process.json"
done
grep -q "^6 runs: 6 done, 0 finished earlier, 0 failed$" stdout.txt || fail "run count"
grep -q "^Pareto front of work_nN_um (relative error, cost cpu):$" stdout.txt || fail "front report"
[[ -f out/sweep_results.csv ]] || fail "no sweep_results.csv"
/usr/bin/python3 -c 'import csv,sys; rows = list(csv.DictReader(open("out/sweep_results.csv"))); sys.exit(0 if rows[0]["run"] == "reference__amplitude_1" and list(rows[0])[7:9] == ["Probe/Steps", "Probe/Loading/Amplitude"] else 1)' ||
  fail "sweep_results.csv: the reference's runs first, the seed a column"

pareto_check 'list(rows[0])[:3] == ["variant", "Probe/Steps", "observable"] and list(rows[0])[-4:] == ["seeds_for_5pct", "time_to_solution_s", "cost_s", "on_front"]'
pareto_check 'len(rows) == 9 and [r["variant"] for r in rows[:3]] == ["reference", "steps_10", "steps_20"]'
pareto_check 'all(r["n"] == "2" for r in rows)'
pareto_check 'near(row["steps_10", "work_nN_um"]["error"], 0.55 / 0.5125 - 1) and near(row["steps_20", "work_nN_um"]["error"], 0.525 / 0.5125 - 1)'
pareto_check 'near(row["reference", "work_nN_um"]["reference_mean"], 1.2 * 2.5 * 0.5125) and near(row["steps_10", "work_nN_um"]["se"], 0.2 * 2.5 * 0.55)'
pareto_check 'all(r["seeds_for_5pct"] == "23" for r in rows if r["observable"] != "probe.csv: force_nN vs time")'
pareto_check 'near(row["steps_20", "peak_force_nN"]["error"], 0) and near(row["steps_20", "peak_force_nN"]["reference_se"], 0.2)'
pareto_check 'near(row["steps_10", "probe.csv: force_nN vs time"]["error"], 1 / 6) and row["steps_10", "probe.csv: force_nN vs time"]["seeds_for_5pct"] == ""'
pareto_check 'all(float(r["cpu_s"]) > 0 and float(r["wall_s"]) > 0 and r["cost_s"] == r["cpu_s"] for r in rows)'
pareto_check 'all(near(r["time_to_solution_s"], 23 * float(r["cpu_s"])) for r in rows if r["seeds_for_5pct"])'
pareto_check 'all(r["on_front"] == "0" for r in rows if r["variant"] == "reference") and all(sum(r["on_front"] == "1" for r in rows if r["observable"] == o) >= 1 for o in ("work_nN_um", "probe.csv: force_nN vs time"))'
[[ -f out/plot_pareto.py && -f out/pareto_plot.json ]] || fail "no plot script or spec"
if /usr/bin/python3 -c 'import matplotlib' 2>/dev/null; then
  [[ -s out/pareto.png ]] || fail "no pareto.png"
fi
[[ -z $(find out -name '*.tmp') ]] || fail "temporary files left behind"

# A re-run reuses every run, with the CPU seconds they were measured with: the same pareto.csv.
cp out/pareto.csv first_pareto.csv
"$driver" study "$files/tiny.study" --output out >stdout.txt 2>stderr.txt || fail "re-run: exit code $?"
grep -q "^6 runs: 0 done, 6 finished earlier, 0 failed$" stdout.txt || fail "re-run: count"
cmp first_pareto.csv out/pareto.csv || fail "re-run: pareto.csv differs"
echo "ok"
