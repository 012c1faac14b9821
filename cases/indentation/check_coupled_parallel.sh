#!/bin/bash
# check_coupled_parallel.sh MODE CELLMECH SCENE SERIAL_DIR WORK_DIR [MPIEXEC]
#
# The coupled scene run once more in parallel, against the serial run in SERIAL_DIR (one rank,
# --threads 1; the regression test's output):
#   threads  --threads 2: the particle kernels on two OpenMP threads sum their forces in fixed
#            point and draw counter-based noise, so every result (wall times aside) and every
#            CSV must be bit-identical.
#   mpi2     mpirun -np 2: the finite elements distributed, the particles replicated on both
#            ranks (the run stops if their states differ between the ranks). Rank 0 alone writes
#            the files and prints the results. The results differ from the serial run only
#            through the solver's round-off (another AMG hierarchy on two partitions, CG
#            stopped at its tolerance): measured 2.0e-6 relative at most (stiffness_stderr),
#            1.3e-7 on max_force and E, so 1e-4 here; counts must be equal.
set -euo pipefail
mode=$1 cellmech=$2 scene=$3 serial=$4 work=$5
rm -rf "$work"
case $mode in
  threads)
    out=$("$cellmech" run "$scene" --output "$work" --quiet --threads 2)
    ;;
  mpi2)
    out=$("$6" -np 2 --oversubscribe "$cellmech" run "$scene" --output "$work" --quiet --threads 1)
    ;;
  *)
    echo "unknown mode $mode" >&2
    exit 2
    ;;
esac
echo "$out"
[ "$(grep -c '^Results: ' <<<"$out")" = 1 ] || { echo "FAIL: 'Results:' printed $(grep -c '^Results: ' <<<"$out") times"; exit 1; }
/usr/bin/python3 - "$mode" "$serial" "$work" <<'PY'
import json, pathlib, sys
mode, serial, work = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
failures = []
files = lambda d: sorted(p.name for p in d.iterdir())
if files(serial) != files(work):
    failures.append(f"files differ: serial {files(serial)}, {mode} {files(work)}")
for csv in sorted(p.name for p in serial.glob("*.csv")):
    a, b = (serial / csv).read_text(), (work / csv).read_text()
    header = a.splitlines()[0]
    if b.splitlines().count(header) != 1:
        failures.append(f"{csv}: header written {b.splitlines().count(header)} times")
    if mode == "threads" and a != b:
        failures.append(f"{csv} differs")
ra = json.load(open(serial / "summary.json"))["results"]
rb = json.load(open(work / "summary.json"))["results"]
if sorted(ra) != sorted(rb):
    failures.append(f"result keys differ: {sorted(set(ra) ^ set(rb))}")
worst = (0.0, "")
for key in sorted(set(ra) & set(rb)):
    a, b = ra[key], rb[key]
    if "wall_time" in key:
        continue
    if mode == "threads" or not isinstance(a, float) or not isinstance(b, float) or a.is_integer():
        if a != b:
            failures.append(f"{key}: serial {a!r}, {mode} {b!r}")
        continue
    rel = abs(a - b) / max(abs(a), abs(b), 1e-300)
    worst = max(worst, (rel, key))
    if rel > 1e-4:
        failures.append(f"{key}: serial {a!r}, {mode} {b!r} (relative {rel:.2e})")
if mode == "mpi2":
    print(f"largest relative difference to the serial run: {worst[0]:.2e} ({worst[1]})")
for f in failures:
    print("FAIL:", f)
print(f"{mode}: {'identical' if mode == 'threads' else 'equal within 1e-4'} to the serial run"
      if not failures else f"{mode}: {len(failures)} differences")
sys.exit(1 if failures else 0)
PY
