#!/usr/bin/python3
"""The largest stable time step of each model (docs/accuracy.md, "Stability").

Each model is one of the project's small scenes, run by `cellmech run` with short protocols
(PROBES below) at `Integrator/Time step = dt`. A run at dt is **stable** when

  1. cellmech exits 0 (no InstabilityError: no particle moved more than a quarter of the smallest
     cutoff in one step, no bond reached its maximum length, ...),
  2. every result that is finite at the default dt is finite at dt, and
  3. where the scene reports a temperature (fluid, membrane), it lies within 10 % of kBT = 1.

Exit 3 (a run failure) or a violated condition is unstable; any other exit (bad input, a bug)
stops the script. The map starts from the default dt (which must be stable), doubles it up to
the first unstable dt (at most 64 x the default), then bisects geometrically until the largest
stable and the smallest unstable dt are within 5 % of each other.

Usage:
  stability_map.py [--cellmech build/cellmech] [--output results/stability_map] [MODEL ...]
      the map of the given models (default: all); stability_map.csv and stability_map.md in
      the output folder, the table also on stdout.
  stability_map.py --check MODEL --factor 2 [--cellmech ...] [--output ...]
      one run at factor x the default dt; exit 0 if it is stable by conditions 1 and 3 (then the
      limit is at least factor x the default), 1 if not, with the reason.
"""

import argparse
import csv
import json
import math
import pathlib
import shutil
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent

# model -> (scene, default dt, --set overrides that keep the run short, temperature result)
PROBES = {
    "fluid": ("tests/regression/dpd_fluid_small.prm", 0.01,
              ["Shear/Enabled=false", "DPD fluid/Equilibration steps=1000",
               "DPD fluid/Production steps=2000"], "temperature"),
    "membrane": ("cases/membrane_rheology/membrane_rheology_small.prm", 0.005, [],
                 "membrane_temperature"),
    "network": ("cases/cytoskeleton_rheology/tiny.prm", 5e-4,
                ["Relaxation/Steps=1000", "Rheology/Frequencies=4", "Rheology/Cycles=4",
                 "Rheology/Discarded cycles=2"], None),
    "cell": ("cases/indentation/indentation_small.prm", 5e-4,
             ["Probe/Speed=1", "Probe/Max depth=0.8"], None),
    "coupled": ("cases/indentation/indentation_coupled_small.prm", 5e-4, [], None),
}
TEMPERATURE_TOLERANCE = 0.10
RESOLUTION = 1.05
MAX_FACTOR = 64


def run(cellmech, model, dt, folder):
    """One probe run: (stable, reason, summary results or None)."""
    scene, _, overrides, temperature_key = PROBES[model]
    shutil.rmtree(folder, ignore_errors=True)
    command = [cellmech, "run", str(ROOT / scene), "--quiet", "--threads", "1",
               "--output", str(folder), "--set", f"Integrator/Time step={dt!r}"]
    for entry in overrides:
        command += ["--set", entry]
    done = subprocess.run(command, capture_output=True, text=True)
    message = done.stderr.strip().splitlines()[-1] if done.stderr.strip() else ""
    if done.returncode == 3:
        return False, message, None
    if done.returncode != 0:
        sys.exit(f"stability_map: {model} at dt {dt}: exit {done.returncode}: {message}")
    results = json.load(open(folder / "summary.json"))["results"]
    if temperature_key is not None:
        t = results.get(temperature_key)
        if t is None or abs(t - 1.0) > TEMPERATURE_TOLERANCE:
            return False, f"{temperature_key} = {t} (more than 10 % from kBT = 1)", results
    return True, "", results


def newly_non_finite(results, reference):
    """Numeric results finite in `reference` but null in `results`."""
    return [k for k, v in reference.items()
            if isinstance(v, (int, float)) and k in results and results[k] is None]


def probe(cellmech, model, dt, folder, reference):
    stable, reason, results = run(cellmech, model, dt, folder)
    if stable and reference is not None:
        lost = newly_non_finite(results, reference)
        if lost:
            stable, reason = False, "non-finite results: " + ", ".join(lost)
    return stable, reason


def stability_map(cellmech, model, output):
    _, default_dt, _, _ = PROBES[model]
    folder = output / model
    start = time.time()
    stable, reason, reference = run(cellmech, model, default_dt, folder)
    if not stable:
        return {"model": model, "default_dt": default_dt, "largest_stable_dt": math.nan,
                "smallest_unstable_dt": default_dt, "limit_over_default": math.nan,
                "runs": 1, "failure": "the default is unstable: " + reason}
    lo, hi, failure, runs = default_dt, None, "", 1
    while hi is None and lo < MAX_FACTOR * default_dt:
        dt = 2 * lo
        runs += 1
        ok, why = probe(cellmech, model, dt, folder, reference)
        if ok:
            lo = dt
        else:
            hi, failure = dt, why
    while hi is not None and hi / lo > RESOLUTION:
        dt = math.sqrt(lo * hi)
        runs += 1
        ok, why = probe(cellmech, model, dt, folder, reference)
        if ok:
            lo = dt
        else:
            hi, failure = dt, why
    print(f"{model}: {runs} runs, {time.time() - start:.0f} s", file=sys.stderr)
    return {"model": model, "default_dt": default_dt, "largest_stable_dt": lo,
            "smallest_unstable_dt": hi if hi is not None else math.nan,
            "limit_over_default": lo / default_dt, "runs": runs,
            "failure": failure if hi is not None else f"stable up to {MAX_FACTOR} x the default"}


def table(rows):
    lines = ["| model | scene | default dt | largest stable dt | smallest unstable dt | "
             "limit / default | failure at the smallest unstable dt |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['model']} | `{PROBES[r['model']][0]}` | {r['default_dt']:.3g} | "
                     f"{r['largest_stable_dt']:.3g} | {r['smallest_unstable_dt']:.3g} | "
                     f"{r['limit_over_default']:.2f} | {r['failure'].replace('|', chr(92) + '|')} |")
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("models", nargs="*", default=list(PROBES))
    parser.add_argument("--cellmech", default=str(ROOT / "build" / "cellmech"))
    parser.add_argument("--output", default="results/stability_map")
    parser.add_argument("--check")
    parser.add_argument("--factor", type=float, default=2.0)
    args = parser.parse_args()
    output = pathlib.Path(args.output)
    output.mkdir(parents=True, exist_ok=True)
    for model in ([args.check] if args.check else args.models):
        if model not in PROBES:
            sys.exit(f"stability_map: unknown model '{model}' ({', '.join(PROBES)})")

    if args.check:
        # Conditions 1 and 3 only: the default run that condition 2 compares with would double
        # the test's time.
        model = args.check
        dt = args.factor * PROBES[model][1]
        stable, why, _ = run(args.cellmech, model, dt, output / "check")
        print(f"{model}: dt {dt:.3g} = {args.factor:g} x the default: "
              + ("stable" if stable else "UNSTABLE: " + why))
        return 0 if stable else 1

    rows = [stability_map(args.cellmech, m, output) for m in args.models]
    with open(output / "stability_map.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        for r in rows:
            writer.writerow({k: ("" if isinstance(v, float) and not math.isfinite(v) else v)
                             for k, v in r.items()})
    text = table(rows)
    (output / "stability_map.md").write_text(text)
    print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
