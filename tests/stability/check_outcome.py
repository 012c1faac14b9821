#!/usr/bin/python3
"""Runs one adversarial scene and checks the contract of docs/accuracy.md ("Stability").

Usage: check_outcome.py CELLMECH OUTPUT EXPECTED SCENE [cellmech run arguments ...]

EXPECTED is what the run must do:
  ran          exit 0, summary.json written
  instability  exit 3 with one stderr line "cellmech: run failed: instability: ..." that names
               a step and a particle (or a bond's particles) and says where the last good state
               was saved; that file exists; no summary.json
  input        exit 2 with one stderr line "cellmech: error: ..."; no output folder
Whatever happened, no file in the output folder may hold a NaN or an infinity.
"""

import pathlib
import re
import shutil
import subprocess
import sys

NON_FINITE = re.compile(r"(?<![A-Za-z_])[-+]?(nan|inf|infinity)(?![A-Za-z_])", re.IGNORECASE)


def fail(message):
    print("FAIL:", message)
    sys.exit(1)


def main():
    cellmech, output, expected, scene, *extra = sys.argv[1:]
    output = pathlib.Path(output)
    shutil.rmtree(output, ignore_errors=True)
    done = subprocess.run([cellmech, "run", scene, "--quiet", "--threads", "1",
                           "--output", str(output), *extra], capture_output=True, text=True)
    lines = done.stderr.strip().splitlines()
    message = lines[-1] if lines else ""
    print(f"exit {done.returncode}: {message}")

    if expected == "input":
        if done.returncode != 2 or len(lines) != 1 or not message.startswith("cellmech: error: "):
            fail(f"expected a one-line input error (exit 2), got exit {done.returncode}")
        if output.exists():
            fail(f"bad input left {output}")
        return 0

    for path in output.rglob("*"):
        if path.suffix in (".csv", ".json", ".txt", ".xdmf") and path.is_file():
            for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
                if NON_FINITE.search(line):
                    fail(f"{path}:{number} holds a non-finite value: {line[:120]}")

    if expected == "ran":
        if done.returncode != 0 or not (output / "summary.json").is_file():
            fail(f"expected a completed run, got exit {done.returncode}")
        return 0

    if expected != "instability":
        fail(f"unknown expectation '{expected}'")
    if done.returncode != 3 or len(lines) != 1:
        fail(f"expected a one-line run failure (exit 3), got exit {done.returncode}, "
             f"{len(lines)} stderr lines")
    if not message.startswith("cellmech: run failed: instability: "):
        fail("the failure is not reported as an instability")
    if not re.search(r"\bstep \d+", message):
        fail("the message names no step")
    if not re.search(r"\bparticles? \d+|\bbond \d+-\d+", message):
        fail("the message names no particle")
    saved = re.search(r"last good state \(step \d+\) saved to (\S+)", message)
    if not saved or not pathlib.Path(saved.group(1)).is_file():
        fail("no last good state saved")
    if (output / "summary.json").exists():
        fail("a failed run left summary.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
