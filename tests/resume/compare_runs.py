"""compare_runs.py REFERENCE RESUMED: the resumed run's result files are the uninterrupted run's.

Every CSV (and every other text file but logs) byte for byte; summary.json key by key, exactly,
but for its wall times (wall_seconds, timers). HDF5 states are not compared: HDF5 records when
a file's objects were written. Prints what differs and exits 1.
"""
import json
import os
import pathlib
import sys

WALL_TIME_KEYS = {"wall_seconds", "timers"}
# Results computed from wall times (a case's throughput), "results.<name>", comma-separated.
IGNORED_RESULTS = {k.split(".", 1)[1] for k in os.environ.get("CELLMECH_RESUME_IGNORE", "").split(",")
                   if k.startswith("results.")}
COMPARED = {".csv", ".json", ".txt", ".xdmf"}


def files(folder):
    return {
        p.relative_to(folder).as_posix()
        for p in folder.rglob("*")
        if p.is_file() and p.suffix in COMPARED and "checkpoint" not in p.parts
    }


def main(reference, resumed):
    reference, resumed = pathlib.Path(reference), pathlib.Path(resumed)
    problems = []
    a, b = files(reference), files(resumed)
    for missing in sorted(a - b):
        problems.append(f"{missing}: only in the uninterrupted run")
    for extra in sorted(b - a):
        problems.append(f"{extra}: only in the resumed run")
    compared = 0
    for name in sorted(a & b):
        x, y = (reference / name).read_bytes(), (resumed / name).read_bytes()
        if name == "summary.json":
            sx, sy = json.loads(x), json.loads(y)
            for key in WALL_TIME_KEYS:
                sx.pop(key, None)
                sy.pop(key, None)
            for key in IGNORED_RESULTS:
                sx.get("results", {}).pop(key, None)
                sy.get("results", {}).pop(key, None)
            for key in sorted(set(sx) | set(sy)):
                if sx.get(key) != sy.get(key):
                    if key == "results":
                        for r in sorted(set(sx[key]) | set(sy[key])):
                            if sx[key].get(r) != sy[key].get(r):
                                problems.append(f"summary.json results.{r}: "
                                                f"{sx[key].get(r)!r} != {sy[key].get(r)!r}")
                    else:
                        problems.append(f"summary.json {key}: {sx.get(key)!r} != {sy.get(key)!r}")
        elif x != y:
            lines_x, lines_y = x.decode().splitlines(), y.decode().splitlines()
            first = next((k for k, (u, v) in enumerate(zip(lines_x, lines_y)) if u != v),
                         min(len(lines_x), len(lines_y)))
            problems.append(f"{name}: differs from line {first + 1} "
                            f"({len(lines_x)} lines against {len(lines_y)})")
        compared += 1
    if "summary.json" not in a:
        problems.append("no summary.json in the uninterrupted run")
    for p in problems:
        print(p)
    print(f"{compared} files compared, {len(problems)} differences")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
