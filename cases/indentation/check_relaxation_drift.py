#!/usr/bin/python3
"""The relaxation reports how fast the cell's height still changes when the probe comes: without
thermal noise the small cell is still settling after its 1000 relaxation steps (about 0.3 of the
probe's speed, a slope the residuals resolve to +-0.05), and the run says so in its headlines;
with noise (the regression run of indentation_small.prm) the slope of four checks is within its
thermal error and no warning is given.

    check_relaxation_drift.py CELLMECH SCENE OUTPUT THERMAL_SUMMARY"""
import json
import subprocess
import sys

WARNING = "the cell's height still changes at"


def main():
    cellmech, scene, output, thermal_summary = sys.argv[1:5]
    run = subprocess.run(
        [cellmech, "run", scene, "--threads", "1", "--quiet", "--output", output,
         "--set", "Pair DPD/Thermal noise=false",
         "--set", "Cytoskeleton/ACP kinetics/Enabled=false",
         "--set", "Cytoskeleton/Link kinetics/Enabled=false"],
        capture_output=True, text=True)
    if run.returncode != 0:
        print(run.stdout + run.stderr)
        sys.exit(1)
    with open(output + "/summary.json") as f:
        cold = json.load(f)["results"]
    with open(thermal_summary) as f:
        warm = json.load(f)["results"]
    cold_ratio = cold["relaxation_drift_over_probe_speed"]
    cold_error = cold["relaxation_height_drift_error_sim"] / cold["relaxation_height_drift_sim"]
    warm_ratio = warm["relaxation_drift_over_probe_speed"]
    warm_slope, warm_error = (warm["relaxation_height_drift_sim"],
                              warm["relaxation_height_drift_error_sim"])
    print("without noise: drift %.3g of the probe's speed (relative error %.2g), warned: %s" %
          (cold_ratio, abs(cold_error), WARNING in run.stdout))
    print("with noise: drift %.3g of the probe's speed, slope %.3g +- %.3g" %
          (warm_ratio, warm_slope, warm_error))
    ok = (cold_ratio > 0.1 and abs(cold_error) < 1 / 3 and WARNING in run.stdout and
          abs(warm_slope) < 3 * warm_error)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
