#!/usr/bin/env bash
# check_mpi_output.sh MPIEXEC CELLMECH SCENE WORK_DIR
#
# A continuum case under `mpirun -np 2`: rank 0 alone writes the files and prints the results, so
# the CSV has exactly one header line, summary.json is valid and holds the case's result, and the
# "Results:" line is printed once.
set -euo pipefail
mpiexec=$1
cellmech=$2
scene=$3
work=$4
rm -rf "$work"
out=$("$mpiexec" -np 2 --oversubscribe "$cellmech" run "$scene" --output "$work" --quiet)
echo "$out"
[ "$(grep -c '^Results: ' <<<"$out")" = 1 ] || { echo "FAIL: 'Results:' printed $(grep -c '^Results: ' <<<"$out") times"; exit 1; }
[ "$(grep -c '^time_s,' "$work/aspiration.csv")" = 1 ] || { echo "FAIL: aspiration.csv header repeated"; exit 1; }
/usr/bin/python3 - "$work/summary.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))["results"]
ratio = r["theret_ratio"]
print(f"theret_ratio = {ratio}")
sys.exit(0 if 0.9 <= ratio <= 1.1 else 1)
PY
