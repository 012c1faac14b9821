#!/usr/bin/env bash
# check_sweep.sh SCENARIO DRIVER SWEEP_FILES_DIR WORK_DIR
#
# `cellmech sweep` with the test-only cli_probe case: runs in their own folders, several at a
# time, failures reported without stopping the others, finished runs skipped on a re-run, and the
# gathered sweep_results.csv. CSV and JSON are checked with Debian's python3 (standard library).
set -euo pipefail

scenario=$1 driver=$2 files=$3 work_dir=$4
rm -rf "$work_dir"
mkdir -p "$work_dir"
cd "$work_dir"

fail() {
  echo "FAIL ($scenario): $*"
  for f in stdout.txt stderr.txt; do [[ -f $f ]] && { echo "--- $f:"; cat "$f"; }; done
  exit 1
}

# csv_check FILE PYTHON_EXPRESSION: true with `rows` = the CSV's rows as dicts, `header` its header.
csv_check() {
  /usr/bin/python3 - "$1" "$2" <<'PY' || fail "$1: $2"
import csv, sys
reader = csv.DictReader(open(sys.argv[1]))
rows = list(reader)
header = reader.fieldnames
by_run = {r["run"]: r for r in rows}
sys.exit(0 if eval(sys.argv[2]) else 1)
PY
}

case $scenario in
  product)
    # Four runs, two at a time; values reach the runs (work = 0.55 A R for 10 ramp steps).
    "$driver" sweep "$files/product.sweep" --jobs 2 --threads 1 --output out \
      >stdout.txt 2>stderr.txt || fail "exit code $?"
    for run in radius_1__amp_1 radius_1__amp_3 radius_2.5__amp_1 radius_2.5__amp_3; do
      [[ -f out/$run/summary.json ]] || fail "no out/$run/summary.json"
      [[ -f out/$run/probe.csv ]] || fail "no out/$run/probe.csv"
      [[ -f out/$run/run.log ]] || fail "no out/$run/run.log"
    done
    csv_check out/sweep_results.csv 'header[:9] == ["run", "status", "exit_code", "wall_seconds", "process_seconds", "started_s", "finished_s", "Probe/Radius", "Probe/Loading/Amplitude"]'
    csv_check out/sweep_results.csv '[r["run"] for r in rows] == ["radius_1__amp_1", "radius_1__amp_3", "radius_2.5__amp_1", "radius_2.5__amp_3"]'
    csv_check out/sweep_results.csv 'all(r["status"] == "done" and r["exit_code"] == "0" for r in rows)'
    csv_check out/sweep_results.csv 'all(abs(float(r["work_nN_um"]) - 0.55 * float(r["Probe/Radius"]) * float(r["Probe/Loading/Amplitude"])) < 1e-12 for r in rows)'
    csv_check out/sweep_results.csv 'all(float(r["process_seconds"]) >= float(r["wall_seconds"]) > 0 and r["mode"] == "ramp" for r in rows)'
    # Two at a time: the first two runs were started together, before either had finished, and
    # never more than two ran at once.
    csv_check out/sweep_results.csv 'max(float(rows[0]["started_s"]), float(rows[1]["started_s"])) < min(float(rows[0]["finished_s"]), float(rows[1]["finished_s"]))'
    csv_check out/sweep_results.csv 'all(sum(float(o["started_s"]) <= float(r["started_s"]) < float(o["finished_s"]) for o in rows) <= 2 for r in rows)'
    # The fixed `set` reached every run.
    /usr/bin/python3 -c 'import json,sys; sys.exit(0 if json.load(open("out/radius_1__amp_3/summary.json"))["scene"]["Probe"]["Steps"] == 10 else 1)' ||
      fail "Probe/Steps = 10 did not reach the run"
    grep -q "^4 runs: 4 done, 0 finished earlier, 0 failed$" stdout.txt || fail "no run count"
    [[ -f out/plot_sweep.py && -f out/sweep_plots.json ]] || fail "no plot script or spec"
    if /usr/bin/python3 -c 'import matplotlib' 2>/dev/null; then
      [[ -s out/plot_work_nN_um_vs_radius.png ]] || fail "no overlaid result plot"
      [[ -s out/curve_force_nN_vs_time.png ]] || fail "no overlaid curve plot"
    fi
    [[ -z $(find out -name '*.tmp') ]] || fail "temporary files left behind"
    ;;
  zip)
    "$driver" sweep "$files/zip.sweep" --output out >stdout.txt 2>stderr.txt || fail "exit code $?"
    csv_check out/sweep_results.csv '[r["run"] for r in rows] == ["radius_1__amplitude_3", "radius_2__amplitude_4", "radius_2__amplitude_5"]'
    csv_check out/sweep_results.csv 'abs(float(by_run["radius_2__amplitude_4"]["peak_force_nN"]) - 4) < 1e-12'
    csv_check out/sweep_results.csv 'abs(float(by_run["radius_2__amplitude_5"]["peak_force_nN"]) - 5) < 1e-12'
    ;;
  failure_and_rerun)
    # One run fails: the other still runs, the sweep exits 3 with one line on stderr naming it.
    status=0
    "$driver" sweep "$files/failure.sweep" --jobs 2 --output out >stdout.txt 2>stderr.txt || status=$?
    [[ $status -eq 3 ]] || fail "exit code $status, expected 3"
    [[ $(wc -l <stderr.txt) -eq 1 ]] || fail "stderr is not one line"
    grep -q "^cellmech: run failed: sweep: 1 of 2 runs failed" stderr.txt || fail "stderr"
    grep -q "fail_5: FAILED (exit 3: cellmech: run failed: probe failed at step 5 as requested)" stdout.txt ||
      fail "the failed run is not reported with its reason"
    csv_check out/sweep_results.csv 'by_run["fail_0"]["status"] == "done" and by_run["fail_5"]["status"] == "failed"'
    csv_check out/sweep_results.csv 'by_run["fail_5"]["exit_code"] == "3" and by_run["fail_5"]["work_nN_um"] == ""'
    [[ -f out/fail_0/summary.json && ! -f out/fail_5/summary.json ]] || fail "summary files"
    grep -q "probe failed at step 5" out/fail_5/run.log || fail "the failed run's log"

    # A re-run skips the finished run (its summary.json is untouched) and tries the failed again.
    before=$(stat -c %y out/fail_0/summary.json)
    status=0
    "$driver" sweep "$files/failure.sweep" --output out >stdout.txt 2>stderr.txt || status=$?
    [[ $status -eq 3 ]] || fail "re-run: exit code $status, expected 3"
    [[ $(stat -c %y out/fail_0/summary.json) == "$before" ]] || fail "the finished run ran again"
    grep -q "fail_0: finished earlier, skipped" stdout.txt || fail "no skip reported"
    grep -q "^2 runs: 0 done, 1 finished earlier, 1 failed$" stdout.txt || fail "re-run count"
    csv_check out/sweep_results.csv 'by_run["fail_0"]["status"] == "reused" and float(by_run["fail_0"]["work_nN_um"]) > 0'
    csv_check out/sweep_results.csv 'by_run["fail_0"]["process_seconds"] == "" and float(by_run["fail_0"]["wall_seconds"]) > 0'

    # A damaged summary.json is a failed run, moved aside, and the next re-run repeats the run.
    echo '{"results": ' >out/fail_0/summary.json
    status=0
    "$driver" sweep "$files/failure.sweep" --output out >stdout.txt 2>stderr.txt || status=$?
    [[ $status -eq 3 ]] || fail "damaged: exit code $status, expected 3"
    grep -q "^fail_0: FAILED (sweep: cannot read .*summary.json" stdout.txt || fail "damaged summary not reported"
    grep -q "^cellmech: run failed: sweep: 2 of 2 runs failed" stderr.txt || fail "damaged: stderr"
    [[ -f out/fail_0/summary.json.damaged && ! -f out/fail_0/summary.json ]] || fail "not moved aside"
    status=0
    "$driver" sweep "$files/failure.sweep" --output out >stdout.txt 2>stderr.txt || status=$?
    [[ $status -eq 3 ]] || fail "after damage: exit code $status, expected 3"
    csv_check out/sweep_results.csv 'by_run["fail_0"]["status"] == "done"'
    ;;
  resume)
    # The uninterrupted sweep, to compare with.
    "$driver" sweep "$files/resume.sweep" --output reference >stdout.txt 2>stderr.txt ||
      fail "reference: exit code $?"
    # Every run stopped at its step 13 (as SIGINT would): both fail with exit 130, are not
    # retried, and keep their checkpoints.
    status=0
    CELLMECH_TEST_STOP_AT_STEP=13 "$driver" sweep "$files/resume.sweep" --output out \
      >stdout.txt 2>stderr.txt || status=$?
    [[ $status -eq 3 ]] || fail "interrupted: exit code $status, expected 3"
    grep -q "radius_1: FAILED (exit 130: cellmech: SIGINT: interrupted at step 13" stdout.txt ||
      fail "the interrupted run is not reported"
    ! grep -q "retried" stdout.txt || fail "an interrupted run was retried"
    [[ -f out/radius_1/checkpoint/manifest && -f out/radius_2/checkpoint/manifest ]] ||
      fail "no checkpoints left"
    # The re-run resumes both; their files are the uninterrupted runs'.
    "$driver" sweep "$files/resume.sweep" --output out >stdout.txt 2>stderr.txt ||
      fail "resumed: exit code $?"
    grep -q "^radius_1: resumed from its checkpoint" stdout.txt || fail "no resume reported"
    grep -q "^2 runs: 2 done, 0 finished earlier, 0 failed$" stdout.txt || fail "resumed: count"
    for run in radius_1 radius_2; do
      cmp reference/$run/probe.csv out/$run/probe.csv || fail "$run: probe.csv differs"
      [[ ! -e out/$run/checkpoint ]] || fail "$run: the finished run kept its checkpoint"
    done
    # A run killed in its second checkpoint write (exit 137) is retried once, from its first
    # checkpoint, and finishes.
    status=0
    CELLMECH_TEST_KILL_IN_CHECKPOINT=2:2 "$driver" sweep "$files/resume.sweep" --output killed \
      >stdout.txt 2>stderr.txt || status=$?
    [[ $status -eq 0 ]] || fail "killed: exit code $status, expected 0 after the retry"
    grep -q "^radius_1: failed (exit 137), retried; resumed from its checkpoint" stdout.txt ||
      fail "the retry is not reported"
    for run in radius_1 radius_2; do
      cmp reference/$run/probe.csv killed/$run/probe.csv || fail "$run: retried probe.csv differs"
    done
    ;;
  *)
    fail "unknown scenario"
    ;;
esac
echo "ok ($scenario)"
