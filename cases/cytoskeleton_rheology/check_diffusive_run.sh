#!/usr/bin/env bash
# check_diffusive_run.sh CELLMECH SCENE WORK_DIR
#
# The diffusive polymerization through the case (tiny scene, short phase and rheology): the run
# succeeds, polymerization.csv has its columns and one row per check, and summary.json's
# polymerization_* and network_* results agree with its last row; a step limit that is too short
# is reported as not reached.
set -euo pipefail
cellmech=$1 scene=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
short=(--threads 1 --quiet --set Network/Polymerization=diffusive
       --set Relaxation/Steps=200 --set Rheology/Frequencies=4 --set Rheology/Cycles=3
       --set 'Rheology/Discarded cycles=1' --set 'Rheology/Ramp cycles=1'
       --set 'Diffusive polymerization/Check interval=500')

check() { # DIR MAX_STEPS EXPECTED_END(or 'any')
  /usr/bin/python3 - "$@" <<'PY'
import csv, json, sys
d, max_steps, expected = sys.argv[1], int(sys.argv[2]), sys.argv[3]
r = json.load(open(d + "/summary.json"))["results"]
rows = list(csv.DictReader(open(d + "/polymerization.csv")))
cols = ["step", "time", "crosslinks", "dangling_acps", "free_acps", "largest_cluster_fraction",
        "crosslinks_per_filament", "temperature"]
def fail(why):
    print("FAIL:", d, why); print(json.dumps(r, indent=1)); sys.exit(1)
if list(rows[0].keys()) != cols: fail("columns %s" % list(rows[0].keys()))
steps = [int(float(x["step"])) for x in rows]
if steps[0] != 0 or steps[-1] != int(r["polymerization_steps"]): fail("steps %s" % steps[-3:])
if any(b - a != 500 for a, b in zip(steps, steps[1:-1])): fail("check interval")
if int(r["polymerization_steps"]) > max_steps: fail("beyond the step limit")
last = rows[-1]
if int(float(last["crosslinks"])) != int(r["network_crosslinks"]): fail("cross-links")
if float(last["largest_cluster_fraction"]) != r["network_largest_cluster_fraction"]: fail("cluster")
if int(float(last["dangling_acps"])) != int(r["polymerization_dangling_acps"]): fail("dangling")
if r["polymerization_end"] not in ("target", "plateau", "step limit"): fail("end")
if (r["polymerization_end"] == "target") != (r["polymerization_target_reached"] == 1): fail("flag")
if expected != "any" and r["polymerization_end"] != expected: fail("expected " + expected)
if r["polymerization_end"] == "step limit" and "NOT reached" not in r["polymerization_criterion"]:
    fail("criterion")
if int(r["polymerization_binding_events"]) < int(r["network_crosslinks"]): fail("bindings")
print("ok:", d, r["polymerization_end"], r["polymerization_steps"], "steps,",
      r["network_crosslinks"], "cross-links, largest cluster", r["network_largest_cluster_fraction"])
PY
}

"$cellmech" run "$scene" "${short[@]}" --output "$work/limit" \
  --set 'Diffusive polymerization/Max steps=3000'
check "$work/limit" 3000 "step limit"
"$cellmech" run "$scene" "${short[@]}" --output "$work/target" \
  --set 'Diffusive polymerization/Max steps=60000' \
  --set 'Diffusive polymerization/One cross-link per filament pair=true' \
  --set 'Diffusive polymerization/Target cluster fraction=0.3'
check "$work/target" 60000 target
