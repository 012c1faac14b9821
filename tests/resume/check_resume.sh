#!/usr/bin/env bash
# check_resume.sh MODE CELLMECH SCENE WORK_DIR [--set ...]...
#
# A run interrupted and resumed with `cellmech run SCENE --resume DIR` leaves the files of the
# uninterrupted run: every CSV byte for byte, summary.json but its wall times (wall_seconds,
# timers). WORK_DIR/reference holds the uninterrupted run (MODE reference writes it; the other
# modes run it first if it is not there). MODE:
#   reference  the uninterrupted run only.
#   stop       the stop flag raised after a random step (CELLMECH_TEST_STOP_AT_STEP, as SIGINT
#              would; the step is printed, CELLMECH_RESUME_STEP picks it): exit 130 and the
#              one-line message naming the command that continues the run.
#   sigterm    a real SIGTERM to the running program once its first checkpoint exists: exit 143.
#   kill       SIGKILL in the middle of a checkpoint write, at each of its three stages (state
#              files written; run file written; new manifest written, not renamed): the last
#              complete checkpoint continues the run.
#   changed    a resume with a changed physics parameter (CELLMECH_RESUME_CHANGE, default
#              Integrator/Seed=12345) is refused: exit 2 naming it, the checkpoint untouched;
#              the same scene then resumes.
# The range `stop` draws from (steps of the whole run) is CELLMECH_RESUME_RANGE ("LO HI";
# default "10 400"). CELLMECH_RESUME_REFERENCE_FROM=DIR takes the uninterrupted run from DIR (a
# regression test's run of the same scene with the same arguments) instead of running it.
set -euo pipefail

mode=$1 cellmech=$2 scene=$3 work=$4
shift 4
args=("$@")
here=$(cd "$(dirname "$0")" && pwd)
reference=$work/reference

fail() {
  echo "FAIL (resume $mode): $*"
  for f in "$work"/$mode.*.txt; do [[ -f $f ]] && { echo "--- $f:"; tail -5 "$f"; }; done
  exit 1
}

export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1} OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
mkdir -p "$work"

run_reference() {
  rm -rf "$reference"
  # A regression test that runs the same scene with the same arguments has made it already.
  if [[ -n ${CELLMECH_RESUME_REFERENCE_FROM:-} ]]; then
    [[ -f $CELLMECH_RESUME_REFERENCE_FROM/summary.json ]] ||
      fail "no finished run in $CELLMECH_RESUME_REFERENCE_FROM"
    cp -r "$CELLMECH_RESUME_REFERENCE_FROM" "$reference"
    return
  fi
  "$cellmech" run "$scene" "${args[@]}" --output "$reference" --quiet \
    >"$work/reference.stdout.txt" 2>"$work/reference.stderr.txt" ||
    fail "the uninterrupted run failed (exit $?)"
  [[ ! -e $reference/checkpoint ]] || fail "a finished run left its checkpoint folder"
}

compare() {
  /usr/bin/python3 "$here/compare_runs.py" "$reference" "$1" || fail "resumed run differs"
}

# resume DIR: continue the run in DIR; it must finish.
resume() {
  "$cellmech" run "$scene" "${args[@]}" --resume "$1" --quiet \
    >"$work/$mode.resume.stdout.txt" 2>"$work/$mode.resume.stderr.txt" ||
    fail "the resumed run failed (exit $?)"
}

if [[ $mode == reference ]]; then
  run_reference
  exit 0
fi
[[ -f $reference/summary.json ]] || run_reference

case $mode in
  stop)
    read -r lo hi <<<"${CELLMECH_RESUME_RANGE:-10 400}"
    step=${CELLMECH_RESUME_STEP:-$((lo + RANDOM % (hi - lo + 1)))}
    echo "stopping at step $step (CELLMECH_RESUME_STEP=$step repeats this)"
    out=$work/stop
    rm -rf "$out"
    set +e
    CELLMECH_TEST_STOP_AT_STEP=$step "$cellmech" run "$scene" "${args[@]}" --output "$out" \
      --quiet >"$work/stop.first.stdout.txt" 2>"$work/stop.first.stderr.txt"
    code=$?
    set -e
    [[ $code -eq 130 ]] || fail "exit $code after the stop at step $step, expected 130"
    [[ $(wc -l <"$work/stop.first.stderr.txt") -eq 1 ]] || fail "not one line on stderr"
    # At that step; a coupled run stops at the end of the window it is in.
    grep -Eq "^cellmech: SIGINT: interrupted at step [0-9]+ \(.*\); checkpoint in .*; continue with: cellmech run .* --resume $out\$" \
      "$work/stop.first.stderr.txt" || fail "message: $(cat "$work/stop.first.stderr.txt")"
    [[ ! -e $out/summary.json ]] || fail "an interrupted run wrote summary.json"
    stopped=$(sed -E 's/.*interrupted at step ([0-9]+).*/\1/' "$work/stop.first.stderr.txt")
    [[ $stopped -ge $step ]] || fail "stopped at step $stopped, before step $step"
    echo "stopped at step $stopped ($(sed -E 's/.*\((.*)\); checkpoint.*/\1/' "$work/stop.first.stderr.txt"))"
    resume "$out"
    compare "$out"
    ;;
  sigterm)
    out=$work/sigterm
    rm -rf "$out"
    # Checkpoints every 20 steps, so that the signal falls inside a phase.
    "$cellmech" run "$scene" "${args[@]}" --set "Output/Checkpoint interval=20" --output "$out" \
      --quiet >"$work/sigterm.first.stdout.txt" 2>"$work/sigterm.first.stderr.txt" &
    pid=$!
    for _ in $(seq 600); do
      grep -q "^current" "$out/checkpoint/manifest" 2>/dev/null && break
      kill -0 $pid 2>/dev/null || break
      sleep 0.1
    done
    kill -TERM $pid 2>/dev/null || fail "the run ended before the signal"
    set +e
    wait $pid
    code=$?
    set -e
    [[ $code -eq 143 ]] || fail "exit $code after SIGTERM, expected 143"
    grep -Eq "^cellmech: SIGTERM: interrupted at step [0-9]+ .*; continue with: cellmech run .* --resume $out\$" \
      "$work/sigterm.first.stderr.txt" || fail "message: $(cat "$work/sigterm.first.stderr.txt")"
    # The resume may change Output parameters (the interval back to its default).
    resume "$out"
    compare "$out"
    ;;
  kill)
    for stage in 1 2 3; do
      out=$work/kill_$stage
      rm -rf "$out"
      set +e
      CELLMECH_TEST_KILL_IN_CHECKPOINT=3:$stage "$cellmech" run "$scene" "${args[@]}" \
        --set "Output/Checkpoint interval=50" --output "$out" --quiet \
        >"$work/kill.first_$stage.stdout.txt" 2>"$work/kill.first_$stage.stderr.txt"
      code=$?
      set -e
      [[ $code -eq 137 ]] || fail "stage $stage: exit $code, expected 137 (SIGKILL)"
      resume "$out"
      compare "$out"
      echo "killed in the 3rd checkpoint write after stage $stage: resumed identically"
    done
    ;;
  changed)
    change=${CELLMECH_RESUME_CHANGE:-Integrator/Seed=12345}
    change_path=${change%%=*} change_value=${change#*=}
    out=$work/changed
    rm -rf "$out"
    set +e
    CELLMECH_TEST_STOP_AT_STEP=30 "$cellmech" run "$scene" "${args[@]}" --output "$out" --quiet \
      >/dev/null 2>"$work/changed.first.stderr.txt"
    code=$?
    "$cellmech" run "$scene" "${args[@]}" --set "$change_path=$change_value" --resume "$out" \
      --quiet >/dev/null 2>"$work/changed.resume.stderr.txt"
    refused=$?
    set -e
    [[ $code -eq 130 ]] || fail "exit $code after the stop, expected 130"
    [[ $refused -eq 2 ]] || fail "a resume with another seed: exit $refused, expected 2"
    grep -Eq "^cellmech: error: .*: $change_path: --resume: the scene changed since the checkpoint \(was '[^']*', now '$change_value'\)" \
      "$work/changed.resume.stderr.txt" || fail "message: $(cat "$work/changed.resume.stderr.txt")"
    [[ -f $out/checkpoint/manifest ]] || fail "the refused resume touched the checkpoint"
    resume "$out"
    compare "$out"
    ;;
  *)
    fail "unknown mode"
    ;;
esac
echo "resume $mode: the resumed run's files are those of the uninterrupted run"
