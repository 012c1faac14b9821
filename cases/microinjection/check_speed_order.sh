#!/bin/bash
# Figure 6: at 5x the injection speed the cell deforms less by the time the membrane ruptures
# (a smaller proportion of large strain, high_strain_fraction = share of |E_yy| above the
# threshold in the section). Runs SCENE at SPEED and at 5 x SPEED; both runs must rupture (a bond
# over the threshold or a puncture).  Usage: check_speed_order.sh CELLMECH SCENE OUT SPEED
set -euo pipefail
cellmech=$1
scene=$2
out=$3
speed=$4
fast=$(/usr/bin/python3 -c "print(5 * float('$speed'))")
rm -rf "$out"
mkdir -p "$out"
"$cellmech" run "$scene" --threads 1 --set "Injection pipette/Speed=$speed" --output "$out/x1" --quiet
"$cellmech" run "$scene" --threads 1 --set "Injection pipette/Speed=$fast" --output "$out/x5" --quiet
/usr/bin/python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
r = {k: json.load(open(f"{out}/{k}/summary.json"))["results"] for k in ("x1", "x5")}
for k in r:
    how = "bond" if r[k]["rupture_by_bond"] else ("puncture" if r[k]["rupture_by_penetration"] else "none")
    print(f"{k}: rupture {how}, depth {r[k]['rupture_depth_um']:.3g} um, "
          f"high_strain_fraction {r[k]['high_strain_fraction']:.4g}, p95 {r[k]['strain_p95']:.4g}")
ok = all(r[k]["ruptured"] == 1 for k in r) and r["x5"]["high_strain_fraction"] < r["x1"]["high_strain_fraction"]
sys.exit(0 if ok else 1)
PY
