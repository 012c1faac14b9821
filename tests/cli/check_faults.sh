#!/usr/bin/env bash
# check_faults.sh SCENARIO DRIVER SCENE_DIR WORK_DIR [SCENE]
#
# Faults during a run (docs/reliability.md): the run fails with exit code 3 and one line on stderr
# naming what failed and where, no summary.json, no temporary file left, every file that is in the
# output folder complete, and no NaN in any of them. SCENARIOs:
#   disk_full_limit  the file-size limit (ulimit -f, as a full disk: writes fail with EFBIG)
#   disk_full_tmpfs  a real 16 KiB tmpfs in a private mount namespace (unshare -m; needs
#                    CAP_SYS_ADMIN; exit 77 = skipped where the namespace cannot be made)
#   folder_removed   the output folder removed during the run (the probe's Testing parameter)
#   hdf5_limit       the real dpd_fluid case writing its HDF5 checkpoint under a file-size limit
#   unstable_step    the real dpd_fluid case with a time step far past its stable limit: the
#                    particle and step named, last_good_state.h5 saved with finite values
#   fe_no_convergence  the real continuum_indentation case with one linear-solver iteration: exit 3,
#                      the last good state saved
set -euo pipefail

scenario=$1 driver=$2 scenes=$3 work_dir=$4 scene=${5:-}
rm -rf "$work_dir"
mkdir -p "$work_dir"
cd "$work_dir"

fail() {
  echo "FAIL ($scenario): $*"
  for f in stdout.txt stderr.txt; do [[ -f $f ]] && { echo "--- $f:"; cat "$f"; }; done
  exit 1
}

# expect_run_failure OUTPUT_DIR REGEX: exit 3, one stderr line matching REGEX, nothing half-written.
expect_run_failure() {
  local output=$1 regex=$2
  [[ $status -eq 3 ]] || fail "exit code $status, expected 3"
  local lines
  lines=$(wc -l <stderr.txt)
  [[ $lines -eq 1 ]] || fail "stderr has $lines lines, expected exactly 1"
  grep -Eq -- "$regex" stderr.txt || fail "stderr does not match: $regex"
  if [[ -d $output ]]; then
    [[ ! -e $output/summary.json ]] || fail "summary.json written by a failed run"
    [[ -z $(find "$output" -name '*.tmp') ]] || fail "temporary files left: $(find "$output" -name '*.tmp')"
    ! grep -rilw -e nan -e inf --include='*.csv' --include='*.json' "$output" ||
      fail "NaN or inf in a result file"
    for h5 in "$output"/*.h5; do
      [[ -e $h5 ]] || continue
      /usr/bin/python3 - "$h5" <<'PY' || fail "non-finite values in $h5"
import sys, h5py, numpy as np
bad = []
def visit(name, item):
    if isinstance(item, h5py.Dataset) and item.dtype.kind == "f" and not np.all(np.isfinite(item[()])):
        bad.append(name)
h5py.File(sys.argv[1], "r").visititems(visit)
sys.exit(1 if bad else 0)
PY
    done
  fi
  echo "ok: $(cat stderr.txt)"
}

# A long probe run: 1000 rows of probe.csv, about 30 kB.
long_probe=(run "$scenes/good.prm" --set Probe/Steps=1000 --quiet)

status=0
case $scenario in
  disk_full_limit)
    # SIGXFSZ ignored, as a full disk sends no signal: the write itself fails.
    (trap '' XFSZ; ulimit -f 8; exec "$driver" "${long_probe[@]}" --output out) \
      >stdout.txt 2>stderr.txt || status=$?
    expect_run_failure out "^cellmech: run failed: cannot write out/probe\.csv\.tmp: File too large$"
    [[ ! -e out/probe.csv ]] || fail "an incomplete probe.csv"
    ;;
  disk_full_tmpfs)
    mkdir small
    if ! unshare -m true 2>/dev/null; then
      echo "skipped: no private mount namespace here (unshare -m needs CAP_SYS_ADMIN)"
      exit 77
    fi
    unshare -m bash -c 'mount -t tmpfs -o size=16k tmpfs small && exec "$@"' mount_and_run \
      "$driver" "${long_probe[@]}" --output small/out >stdout.txt 2>stderr.txt || status=$?
    # The namespace (and the tmpfs with it) is gone; the message is what is left to check.
    expect_run_failure small/out "^cellmech: run failed: cannot write small/out/probe\.csv\.tmp: No space left on device$"
    ;;
  folder_removed)
    "$driver" "${long_probe[@]}" --set "Testing/Remove output at step=500" --output out \
      >stdout.txt 2>stderr.txt || status=$?
    expect_run_failure out "^cellmech: run failed: cannot (rename out/probe\.csv\.tmp to out/probe\.csv|read back out/probe\.csv\.tmp for a checkpoint): No such file or directory$"
    [[ ! -e out ]] || fail "the removed output folder came back"
    ;;
  hdf5_limit)
    # The dpd_fluid case's final checkpoint (about 40 kB) under a 24 kB limit; its CSV files fit.
    (trap '' XFSZ; ulimit -f 24; exec "$driver" run "$scene" --set "Output/Checkpoint=true" \
      --set "DPD fluid/Production steps=200" --set "Shear/Enabled=false" --quiet --output out) \
      >stdout.txt 2>stderr.txt || status=$?
    expect_run_failure out "^cellmech: run failed: .*out/checkpoint(\.h5\.tmp(\.tmp)?|/[a-z0-9_]+\.h5\.tmp): cannot write"
    [[ ! -e out/checkpoint.h5 ]] || fail "an incomplete checkpoint.h5"
    ;;
  unstable_step)
    "$driver" run "$scene" --set "Integrator/Time step=0.2" --quiet --output out \
      >stdout.txt 2>stderr.txt || status=$?
    expect_run_failure out "^cellmech: run failed: instability: unstable time step: particle [0-9]+ \(fluid\) moved .* at step [0-9]+, .*; last good state \(step [0-9]+\) saved to out/last_good_state\.h5$"
    [[ -f out/last_good_state.h5 ]] || fail "no last_good_state.h5"
    ;;
  fe_no_convergence)
    "$driver" run "$scene" --set "Continuum/Linear solver/Maximum iterations=1" --quiet \
      --output out >stdout.txt 2>stderr.txt || status=$?
    expect_run_failure out "^cellmech: run failed: continuum: the cg-amg linear solve did not converge: 1 iterations, residual [0-9.e+-]+ > [0-9.e+-]+ \(Continuum/Linear solver/Maximum iterations, Relative tolerance, or Solver = direct\), advancing from t = 0 to [0-9.e+-]+; last good state \(t = 0\) saved to out/last_good_state.h5$"
    [[ -z $(find out -name '*.csv') ]] || fail "a CSV file from the failed run"
    [[ -f out/last_good_state.h5 ]] || fail "no last good state"
    [[ -z $(find out -name '*.tmp') ]] || fail "a temporary file left"
    ;;
  *)
    fail "unknown scenario"
    ;;
esac
