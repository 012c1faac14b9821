#!/bin/bash
# check_unit_mappings.sh CELLMECH SCENE WORK_DIR [--set ...]
#
# The unit mapping only relabels the output (docs/units.md): the same scene run under
# Units/Mapping = mechanical and thermal gives the same simulation, so every *_sim result and every
# dimensionless result is identical, and every SI result "<name>_<unit>" is its *_sim value times
# the SI value of one simulation unit of that quantity, computed here from summary.json's "units"
# independently of the C++ conversions. young_modulus_kPa therefore scales by the ratio of the two
# pressure units (16.71).
set -euo pipefail
cellmech=$1 scene=$2 work=$3
shift 3
rm -rf "$work"
mkdir -p "$work"
for mapping in mechanical thermal; do
  "$cellmech" run "$scene" --threads 1 --quiet --output "$work/$mapping" \
    --set "Units/Mapping=$mapping" "$@" >"$work/$mapping.log" 2>&1 ||
    { echo "FAIL: the $mapping run exited $?"; cat "$work/$mapping.log"; exit 1; }
done
/usr/bin/python3 - "$work/mechanical/summary.json" "$work/thermal/summary.json" <<'PY'
import json, math, sys

mech, therm = (json.load(open(p)) for p in sys.argv[1:3])
fail = []

def factor(units, unit):
    L, E, T = units["length_m"], units["energy_J"], units["time_s"]
    return {"m": L, "um": L * 1e6, "nm": L * 1e9, "um2": (L * 1e6) ** 2, "s": T, "Hz": 1 / T,
            "J": E, "N": E / L, "nN": E / L * 1e9, "pN": E / L * 1e12, "Pa": E / L ** 3,
            "kPa": E / L ** 3 * 1e-3, "N_per_m": E / L ** 2, "um_per_s": L / T * 1e6,
            "Pa_s": E / L ** 3 * T, "nN_um": E * 1e15}[unit]

for s, name in ((mech, "mechanical"), (therm, "thermal")):
    if s["units"]["mapping"] != name:
        fail.append("%s: units.mapping is %r" % (name, s["units"]["mapping"]))
print("thermal length unit %.6g m (%.4f nm), pressure unit %.6g Pa, mechanical %.6g Pa, ratio %.6g"
      % (therm["units"]["length_m"], therm["units"]["length_m"] * 1e9, therm["units"]["pressure_Pa"],
         mech["units"]["pressure_Pa"], therm["units"]["pressure_Pa"] / mech["units"]["pressure_Pa"]))

rm, rt = mech["results"], therm["results"]
if set(rm) != set(rt):
    fail.append("different result keys: %s" % sorted(set(rm) ^ set(rt)))
sims = [k[:-4] for k in rm if k.endswith("_sim")]
paired = set()
for base in sims:
    for key in rm:
        if key.startswith(base + "_") and key != base + "_sim":
            unit = key[len(base) + 1:]
            try:
                factor(mech["units"], unit)
            except KeyError:
                continue
            paired.add(key)
            for s, r in ((mech, rm), (therm, rt)):
                sim, si = r[base + "_sim"], r[key]
                if sim is None or si is None:
                    if (sim is None) != (si is None):
                        fail.append("%s: %s is %r, %s_sim %r" % (s["units"]["mapping"], key, si, base, sim))
                    continue
                want = sim * factor(s["units"], unit)
                if not math.isclose(si, want, rel_tol=1e-12, abs_tol=1e-300):
                    fail.append("%s: %s = %r, %s_sim x unit = %r" % (s["units"]["mapping"], key, si, base, want))
for key in rm:
    if key in paired or key.startswith("coupling_wall_time"):
        continue
    if rm[key] != rt.get(key):
        fail.append("%s differs: %r (mechanical) vs %r (thermal)" % (key, rm[key], rt.get(key)))

E_m, E_t = rm.get("young_modulus_sim"), rt.get("young_modulus_sim")
print("young_modulus_sim %r (mechanical) %r (thermal); young_modulus_kPa %r vs %r, ratio %.6g"
      % (E_m, E_t, rm.get("young_modulus_kPa"), rt.get("young_modulus_kPa"),
         rt["young_modulus_kPa"] / rm["young_modulus_kPa"] if rm.get("young_modulus_kPa") else float("nan")))
if E_m is None or E_m != E_t:
    fail.append("young_modulus_sim differs")
ratio = therm["units"]["pressure_Pa"] / mech["units"]["pressure_Pa"]
if not math.isclose(rt["young_modulus_kPa"] / rm["young_modulus_kPa"], ratio, rel_tol=1e-12):
    fail.append("young_modulus_kPa does not scale by the pressure-unit ratio %r" % ratio)
print("%d *_sim results identical, %d SI results checked against them" % (len(sims), len(paired)))
for f in fail:
    print("FAIL:", f)
sys.exit(1 if fail else 0)
PY
