#!/usr/bin/env bash
# check_mpi_sweep.sh MPIEXEC CELLMECH DRIVER SWEEP_FILES_DIR WORK_DIR
#
# `mpirun -np N cellmech sweep FILE`: the runs of one sweep spread over the ranks of an MPI job.
#  1. A six-run sweep of the DPD fluid (files/dpd_mpi.sweep, the real cellmech) with --jobs 2,
#     under mpirun -np 2 and under mpirun -np 3: the same run folders and the same
#     sweep_results.csv, but for the columns that measure time (wall_seconds, process_seconds,
#     started_s, finished_s, and the case's particle_steps_per_second); one report, by rank 0.
#  2. A re-run under mpirun -np 2 skips every finished run.
#  3. Failure isolation under mpirun -np 2 (files/failure.sweep, the cli_probe test driver): the
#     failing run fails alone, the sweep exits 3, and the re-run repeats only the failed run.
# Prints "[measure]" lines with the wall time of each sweep.
set -euo pipefail

mpiexec=$1 cellmech=$2 driver=$3 files=$4 work_dir=$5
rm -rf "$work_dir"
mkdir -p "$work_dir"
cd "$work_dir"

fail() {
  echo "FAIL: $*"
  for f in stdout*.txt stderr*.txt; do [[ -f $f ]] && { echo "--- $f:"; cat "$f"; }; done
  exit 1
}

mpi() {
  local np=$1
  shift
  "$mpiexec" -np "$np" --oversubscribe "$@"
}

# timed NAME COMMAND...: run, keep stdout/stderr in NAME.{stdout,stderr}.txt, print the wall time.
timed() {
  local name=$1
  shift
  local start end status=0
  start=$(date +%s.%N)
  "$@" >"stdout.$name.txt" 2>"stderr.$name.txt" || status=$?
  end=$(date +%s.%N)
  echo "[measure] $name: $(/usr/bin/python3 -c "print('%.1f' % ($end - $start))") s wall (exit $status)"
  return $status
}

sweep=$files/dpd_mpi.sweep
timed jobs2 "$cellmech" sweep "$sweep" --jobs 2 --threads 1 --output jobs2 || fail "--jobs 2: exit $?"
timed np2 mpi 2 "$cellmech" sweep "$sweep" --threads 1 --output np2 || fail "-np 2: exit $?"
timed np3 mpi 3 "$cellmech" sweep "$sweep" --threads 1 --output np3 || fail "-np 3: exit $?"

/usr/bin/python3 - jobs2 np2 np3 <<'PY' || fail "the sweeps differ"
import csv, os, sys
timing = {"wall_seconds", "process_seconds", "started_s", "finished_s", "particle_steps_per_second"}
def table(folder):
    with open(os.path.join(folder, "sweep_results.csv")) as f:
        reader = csv.DictReader(f)
        return reader.fieldnames, [{k: v for k, v in r.items() if k not in timing} for r in reader]
def layout(folder):
    return sorted(os.path.relpath(os.path.join(d, f), folder)
                  for d, _, files in os.walk(folder) for f in files if not f.endswith(".png"))
reference_header, reference = table(sys.argv[1])
assert len(reference) == 6, len(reference)
assert all(r["status"] == "done" and r["exit_code"] == "0" for r in reference), reference
assert float(reference[0]["pressure"]) > 0
for other in sys.argv[2:]:
    header, rows = table(other)
    assert header == reference_header, (other, header, reference_header)
    for a, b in zip(reference, rows):
        if a != b:
            print("%s: %s" % (other, {k: (a[k], b[k]) for k in a if a[k] != b[k]}))
            sys.exit(1)
    assert layout(other) == layout(sys.argv[1]), (other, layout(other), layout(sys.argv[1]))
PY

for np in 2 3; do
  out=stdout.np$np.txt
  [[ $(grep -c "^6 runs: 6 done, 0 finished earlier, 0 failed$" "$out") -eq 1 ]] ||
    fail "-np $np: not exactly one final report (rank 0 alone reports)"
  [[ $(grep -c '^\[[0-9]/6\] ' "$out") -eq 6 ]] || fail "-np $np: not six run reports"
  [[ ! -s stderr.np$np.txt ]] || fail "-np $np: stderr is not empty"
done
ranks=$(grep -o '\[rank [0-9]\]$' stdout.np3.txt | sort -u | wc -l)
[[ $ranks -ge 2 ]] || fail "-np 3: every run on one rank"
[[ -z $(find np2 np3 -name '*.tmp') ]] || fail "temporary files left behind"
if /usr/bin/python3 -c 'import matplotlib' 2>/dev/null; then
  [[ -s np3/plot_pressure_vs_kbt.png ]] || fail "-np 3: no plot"
fi

# 2. The re-run skips every finished run and leaves their summaries alone.
before=$(stat -c %y np2/kbt_1__seed_2/summary.json)
timed np2_rerun mpi 2 "$cellmech" sweep "$sweep" --threads 1 --output np2 || fail "re-run: exit $?"
grep -q "^6 runs: 0 done, 6 finished earlier, 0 failed$" stdout.np2_rerun.txt || fail "re-run count"
[[ $(stat -c %y np2/kbt_1__seed_2/summary.json) == "$before" ]] || fail "a finished run ran again"

# 3. Failure isolation: fail_5 fails, fail_0 succeeds, exit code 3 on every rank.
status=0
timed failure mpi 2 "$driver" sweep "$files/failure.sweep" --output failure || status=$?
[[ $status -eq 3 ]] || fail "failure sweep: exit $status, expected 3"
grep -q "^cellmech: run failed: sweep: 1 of 2 runs failed" stderr.failure.txt || fail "failure: stderr"
[[ $(grep -c "^cellmech: run failed" stderr.failure.txt) -eq 1 ]] || fail "failure: reported more than once"
grep -q "fail_5: FAILED (exit 3: cellmech: run failed: probe failed at step 5 as requested)" \
  stdout.failure.txt || fail "the failed run is not reported with its reason"
[[ -f failure/fail_0/summary.json && ! -f failure/fail_5/summary.json ]] || fail "summary files"
status=0
mpi 2 "$driver" sweep "$files/failure.sweep" --output failure >stdout.txt 2>stderr.txt || status=$?
[[ $status -eq 3 ]] || fail "failure re-run: exit $status, expected 3"
grep -q "fail_0: finished earlier, skipped" stdout.txt || fail "failure re-run: fail_0 not skipped"
echo "ok"
