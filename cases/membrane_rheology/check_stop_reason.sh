#!/usr/bin/env bash
# check_stop_reason.sh CELLMECH SCENE WORK_DIR
#
# A plugin's stop request ends the run with its reason in summary.json and the state saved: the
# small membrane scene with a rupture threshold of 1.05 l0 (thermal bonds exceed it within a few
# steps) and Rupture/Stop at rupture.
set -euo pipefail
cellmech=$1 scene=$2 work=$3
rm -rf "$work"
"$cellmech" run "$scene" --quiet --output "$work" \
  --set 'Membrane/Rupture threshold=1.05' --set 'Rupture/Stop at rupture=true' >/dev/null
/usr/bin/python3 - "$work/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
reason = s["stop_reason"]
assert reason and reason.startswith("membrane rupture: membrane ruptured: bond "), reason
assert 0 < s["steps"] < 3000, s["steps"]
assert s["results"]["broken_bonds"] >= 1, s["results"]
print("stop after", s["steps"], "steps:", reason)
PY
[[ -s $work/stop_state.h5 ]] || { echo "FAIL: no stop_state.h5"; exit 1; }
