#!/bin/bash
# check_rest_shape_auto.sh CELLMECH SCENE MICROINJECTION_SCENE WORK_DIR [MPIEXEC]
#
# Coupling/Rest shape = auto on the small coupled scene: the first run makes the rest shape (the
# scene's particles-only relaxation without noise, into the cache), and it is exactly the state
# that the command it records makes by hand; a second run on two threads reads it from the cache
# and gives the same E; a run with another probe speed (not part of the key) reads it too, one
# with another network makes its own; of two runs of a new cell started together one makes it
# and the other waits for it; a stop while it is made resumes to the same state and E;
# Relaxation/Only ends a run after its relaxation; the coupled microinjection makes its own from
# its free relaxation. Bad input: Relaxation/Only with Model = continuum, an empty cache name
# (exit 2, one line each). With MPIEXEC: under `MPIEXEC -np 2` rank 0 makes the shape once and
# the E is the serial one within the solver's round-off. Prints "[measure]" lines. About two
# minutes.
set -euo pipefail
cellmech=$1 scene=$2 microinjection=$3 out=$4 mpiexec=${5:-}
rm -rf "$out"
mkdir -p "$out"
cache=$out/cache
auto=(--set "Coupling/Rest shape=auto" --set "Coupling/Rest shape steps=2000"
  --set "Coupling/Rest shape cache=$cache")
fail() {
  echo "FAIL: $*"
  exit 1
}
headline() { grep -o 'rest shape (Coupling/Rest shape = auto): .*' "$1" || true; }
result() {
  /usr/bin/python3 -c "import json,sys; print(repr(json.load(open(sys.argv[1]))['results'][sys.argv[2]]))" "$1/summary.json" "$2"
}

"$cellmech" run "$scene" "${auto[@]}" --threads 1 --output "$out/first" >"$out/first.log"
headline "$out/first.log" | grep -q 'made now' || fail "the first run did not make the rest shape"
entries=("$cache"/*/relaxed_state.h5)
[ ${#entries[@]} -eq 1 ] || fail "expected one cache entry, found ${#entries[@]}"
entry=$(dirname "${entries[0]}")
[ -f "$entry/summary.json" ] && [ -f "$entry/command.txt" ] || fail "$entry lacks summary.json or command.txt"
[ ! -e "$entry/force_indentation.csv" ] || fail "the relaxation alone wrote a force curve"

# The recorded command, by hand, into another folder: the same state, bit for bit.
eval "set -- $(cat "$entry/command.txt")"
shift 2 # "cellmech run"
"$cellmech" run "$@" --threads 1 --quiet --output "$out/by_hand" >/dev/null
/usr/bin/python3 - "$entry/relaxed_state.h5" "$out/by_hand/relaxed_state.h5" <<'PY'
import sys
import h5py, numpy
a, b = (h5py.File(p, "r") for p in sys.argv[1:3])
for name in ["x", "y", "z", "vx", "vy", "vz", "species"]:
    if not numpy.array_equal(a[name][:], b[name][:]):
        sys.exit("FAIL: the cached state and the recorded command's differ in " + name)
print("[measure] cached rest shape = the recorded command's state (%d particles, bit for bit)" % len(a["x"]))
PY

"$cellmech" run "$scene" "${auto[@]}" --threads 2 --output "$out/second" >"$out/second.log"
headline "$out/second.log" | grep -q 'from the cache' || fail "the second run did not read the cache"
e1=$(result "$out/first" young_modulus_kPa) e2=$(result "$out/second" young_modulus_kPa)
[ "$e1" = "$e2" ] || fail "E differs: $e1 (made) against $e2 (from the cache, 2 threads)"
[ "$(result "$out/second" rest_shape_seconds)" = "0.0" ] || fail "rest_shape_seconds of a cached run is not 0"
echo "[measure] E $e1 kPa made, $e2 kPa from the cache on 2 threads"

"$cellmech" run "$scene" "${auto[@]}" --set Probe/Speed=0.2 --set Relaxation/Only=true \
  --threads 1 --output "$out/speed" >"$out/speed.log"
headline "$out/speed.log" | grep -q 'from the cache' || fail "another probe speed made a new rest shape"
[ -f "$out/speed/relaxed_state.h5" ] && [ ! -e "$out/speed/force_indentation.csv" ] ||
  fail "Relaxation/Only: no relaxed_state.h5, or a force curve"

"$cellmech" run "$scene" "${auto[@]}" --set Cytoskeleton/Seed=2 --set Relaxation/Only=true \
  --threads 1 --output "$out/network2" >"$out/network2.log"
headline "$out/network2.log" | grep -q 'made now' || fail "another network did not get its own rest shape"

# Two runs of a third network at once: the lock lets one make it, the other waits and reads it.
for run in a b; do
  "$cellmech" run "$scene" "${auto[@]}" --set Cytoskeleton/Seed=3 --set Relaxation/Only=true \
    --threads 1 --output "$out/together_$run" >"$out/together_$run.log" &
done
wait
made=$(cat "$out"/together_?.log | grep -c 'made now' || true)
cached=$(cat "$out"/together_?.log | grep -c 'from the cache' || true)
[ "$made" -eq 1 ] && [ "$cached" -eq 1 ] || fail "two runs together: $made made it, $cached read it"
[ "$(ls -d "$cache"/*/ | wc -l)" -eq 3 ] || fail "expected three cache entries"
echo "[measure] cache entries: $(ls -d "$cache"/*/ | xargs -n1 basename | tr '\n' ' ')"

# Stopped while it makes the rest shape (the stop flag after 700 of its steps, as SIGINT would):
# exit 130 naming the making's checkpoint; --resume continues the making there, and the state and
# E are those made without a stop.
stop_cache=(--set "Coupling/Rest shape cache=$out/cache_stop")
status=0
CELLMECH_TEST_STOP_AT_STEP=700 "$cellmech" run "$scene" "${auto[@]}" "${stop_cache[@]}" --threads 1 \
  --quiet --output "$out/stopped" >/dev/null 2>"$out/stopped.err" || status=$?
[ "$status" -eq 130 ] || fail "a stop while making the rest shape: exit $status, expected 130"
grep -q 'making the rest shape; its checkpoint' "$out/stopped.err" ||
  fail "the stop's message does not name the making: $(cat "$out/stopped.err")"
"$cellmech" run "$scene" "${auto[@]}" "${stop_cache[@]}" --threads 1 --quiet \
  --resume "$out/stopped" >/dev/null || fail "the resumed run failed"
/usr/bin/python3 - "$entry/relaxed_state.h5" "$out/cache_stop/$(basename "$entry")/relaxed_state.h5" <<'PY'
import sys
import h5py, numpy
a, b = (h5py.File(p, "r") for p in sys.argv[1:3])
for name in ["x", "y", "z", "vx", "vy", "vz"]:
    if not numpy.array_equal(a[name][:], b[name][:]):
        sys.exit("FAIL: the rest shape made with a stop and a resume differs in " + name)
PY
e3=$(result "$out/stopped" young_modulus_kPa)
[ "$e3" = "$e1" ] || fail "E after a stop while making the rest shape: $e3, without: $e1"
echo "[measure] stopped while making the rest shape, resumed: the same state and E $e3 kPa"

# The coupled microinjection takes its rest shape from the free relaxation before the suction.
"$cellmech" run "$microinjection" "${auto[@]}" --set Relaxation/Only=true --threads 1 \
  --output "$out/microinjection" >"$out/microinjection.log"
headline "$out/microinjection.log" | grep -q 'made now' || fail "microinjection did not make its rest shape"
[ -f "$out/microinjection/relaxed_state.h5" ] && [ ! -e "$out/microinjection/injection.csv" ] ||
  fail "microinjection Relaxation/Only: no relaxed_state.h5, or an injection"
[ "$(ls -d "$cache"/*/ | wc -l)" -eq 4 ] || fail "expected four cache entries"

refused() { # NAME COMMAND...: exit 2 and one line on stderr
  local name=$1 status=0
  shift
  "$@" >"$out/$name.out" 2>"$out/$name.err" || status=$?
  [ "$status" -eq 2 ] || fail "$name: exit $status, expected 2"
  [ "$(wc -l <"$out/$name.err")" -eq 1 ] || fail "$name: not one line: $(cat "$out/$name.err")"
  echo "[measure] $name: $(cat "$out/$name.err")"
}
refused continuum_relaxation_only "$cellmech" run "$scene" --set Model=continuum \
  --set Relaxation/Only=true --output "$out/refused"
refused empty_cache "$cellmech" run "$scene" --set "Coupling/Rest shape=auto" \
  --set "Coupling/Rest shape cache=" --output "$out/refused"

if [ -n "$mpiexec" ]; then
  OMP_NUM_THREADS=1 "$mpiexec" -np 2 "$cellmech" run "$scene" "${auto[@]}" \
    --set "Coupling/Rest shape cache=$out/cache_mpi" --output "$out/mpi" >"$out/mpi.log" 2>&1 ||
    fail "the run under $mpiexec -np 2 failed: $(tail -3 "$out/mpi.log")"
  [ "$(grep -c 'made now' "$out/mpi.log")" -eq 1 ] || fail "under mpirun: not one 'made now'"
  [ "$(ls -d "$out"/cache_mpi/*/ | wc -l)" -eq 1 ] || fail "under mpirun: not one cache entry"
  e_mpi=$(result "$out/mpi" young_modulus_kPa)
  /usr/bin/python3 -c "import sys; a, b = map(float, sys.argv[1:]); sys.exit(0 if abs(a - b) <= 1e-5 * abs(b) else 1)" \
    "$e_mpi" "$e1" || fail "E under mpirun -np 2 $e_mpi, serially $e1"
  echo "[measure] mpirun -np 2: made once, E $e_mpi kPa (serial $e1)"
fi
