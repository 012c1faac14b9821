#!/usr/bin/env bash
# check_run.sh SCENARIO DRIVER SCENE_DIR WORK_DIR
#
# Successful runs of the cellmech program (with the cli_probe case) and what they leave behind.
# Each SCENARIO is one ctest; JSON is checked with Debian's python3 (standard library only).
set -euo pipefail

scenario=$1 driver=$2 scenes=$3 work_dir=$4
rm -rf "$work_dir"
mkdir -p "$work_dir"
cd "$work_dir"

fail() {
  echo "FAIL ($scenario): $*"
  for f in stdout.txt stderr.txt; do [[ -f $f ]] && { echo "--- $f:"; cat "$f"; }; done
  exit 1
}

# json_check FILE PYTHON_EXPRESSION: the expression, evaluated with `s` = the parsed file, is true.
json_check() {
  /usr/bin/python3 - "$1" "$2" <<'PY' || fail "$1: $2"
import json, sys
s = json.load(open(sys.argv[1]))
sys.exit(0 if eval(sys.argv[2]) else 1)
PY
}

case $scenario in
  set_override)
    # --set values end up in summary.json's scene, typed by their pattern; --threads is recorded.
    "$driver" run "$scenes/good.prm" --set 'Probe/Radius=4' --set 'Probe/Loading/Mode = sine' \
      --threads 2 --output out >stdout.txt 2>stderr.txt || fail "exit code $?"
    json_check out/summary.json 's["scene"]["Probe"]["Radius"] == 4.0'
    json_check out/summary.json 's["scene"]["Probe"]["Loading"]["Mode"] == "sine"'
    json_check out/summary.json 's["scene"]["Probe"]["Steps"] == 20'
    json_check out/summary.json 's["threads"] == 2 and s["case"] == "cli_probe"'
    ;;
  summary_contents)
    # The result-file contract: every key of summary.json, the CSV with its header, no temporaries,
    # and the end-of-run report on stdout.
    "$driver" run "$scenes/good.prm" --output out >stdout.txt 2>stderr.txt || fail "exit code $?"
    json_check out/summary.json 'list(s) == ["case", "version", "git_hash", "scene", "units", "wall_seconds", "steps", "threads", "simd_target", "n_particles", "finite_element_meshes", "mpi_initialized", "stop_reason", "timers", "results"] and s["stop_reason"] is None and s["simd_target"] != ""'
    # A scene without a continuum builds no mesh and starts no MPI.
    json_check out/summary.json 's["finite_element_meshes"] == 0 and s["mpi_initialized"] is False'
    json_check out/summary.json 's["steps"] == 20 and s["n_particles"] == 1 and s["wall_seconds"] > 0'
    json_check out/summary.json '"probe loop" in s["timers"] and s["results"]["mode"] == "ramp"'
    json_check out/summary.json 'abs(s["results"]["peak_force_nN"] - 1.5) < 1e-12'
    [[ $(head -1 out/probe.csv) == "step,time,force_nN" ]] || fail "probe.csv header"
    [[ $(wc -l <out/probe.csv) -eq 21 ]] || fail "probe.csv should have 20 rows"
    [[ -z $(find out -name '*.tmp') ]] || fail "temporary files left behind"
    grep -q "Total wallclock time elapsed since start" stdout.txt || fail "no timer table"
    grep -q "^Probe work: " stdout.txt || fail "no headline"
    grep -qx "Results: out" stdout.txt || fail "no results folder line"
    [[ ! -s stderr.txt ]] || fail "stderr is not empty"
    ;;
  default_output_folder)
    "$driver" run "$scenes/good.prm" >stdout.txt 2>stderr.txt || fail "exit code $?"
    [[ -f results/cli_probe/summary.json ]] || fail "no results/cli_probe/summary.json"
    grep -qx "Results: results/cli_probe" stdout.txt || fail "no results folder line"
    ;;
  quiet)
    "$driver" run "$scenes/good.prm" --quiet --output out >stdout.txt 2>stderr.txt ||
      fail "exit code $?"
    ! grep -q "wallclock" stdout.txt || fail "--quiet still prints the timer table"
    grep -qx "Results: out" stdout.txt || fail "no results folder line"
    [[ ! -s stderr.txt ]] || fail "stderr is not empty"
    ;;
  json_scene)
    "$driver" run "$scenes/good.json" --output out >stdout.txt 2>stderr.txt || fail "exit code $?"
    json_check out/summary.json 's["scene"]["Probe"]["Steps"] == 8 and s["scene"]["Probe"]["Radius"] == 3.0'
    json_check out/summary.json 's["scene"]["Probe"]["Loading"]["Mode"] == "sine"'
    ;;
  run_failure)
    # A RunFailure exits with 3 and one line; the stale summary.json of an earlier run is gone and
    # the half-written CSV is removed.
    mkdir out
    echo '{"stale": true}' >out/summary.json
    status=0
    "$driver" run "$scenes/good.prm" --set 'Testing/Fail at step=5' --output out \
      >stdout.txt 2>stderr.txt || status=$?
    [[ $status -eq 3 ]] || fail "exit code $status, expected 3"
    [[ $(wc -l <stderr.txt) -eq 1 ]] || fail "stderr should be one line"
    grep -q "^cellmech: run failed: probe failed at step 5" stderr.txt || fail "message"
    [[ ! -e out/summary.json ]] || fail "summary.json exists after a failed run"
    # Nothing but the checkpoint folder, which a resume or a sweep's retry continues from.
    [[ -z $(ls -A out | grep -vx checkpoint) ]] || fail "files left after a failed run: $(ls -A out)"
    [[ -f out/checkpoint/manifest ]] || fail "no checkpoint left after a failed run"
    ;;
  params_all)
    "$driver" params >stdout.txt 2>stderr.txt || fail "exit code $?"
    grep -q "^Case cli_probe: test-only probe experiment" stdout.txt || fail "case line"
    grep -A4 "^  Probe/Radius$" stdout.txt >radius.txt || fail "no Probe/Radius"
    grep -q "default: 2.5" radius.txt || fail "no default"
    grep -q "unit:    um" radius.txt || fail "no unit"
    grep -q "allowed: \[Double 0...MAX_DOUBLE (inclusive)\]" radius.txt || fail "no pattern"
    grep -q "Radius of the probe tip." radius.txt || fail "no documentation"
    grep -q "^  Probe/Loading/Mode$" stdout.txt || fail "nested subsection missing"
    ;;
  params_scene)
    "$driver" params "$scenes/good.prm" >stdout.txt 2>stderr.txt || fail "exit code $?"
    grep -A3 "^  Probe/Steps$" stdout.txt >steps.txt || fail "no Probe/Steps"
    grep -q "default: 10" steps.txt || fail "no default"
    grep -q "value:   20" steps.txt || fail "no scene value"
    [[ -z $(ls -A | grep -v -e stdout.txt -e stderr.txt -e steps.txt) ]] || fail "params wrote files"
    ;;
  units_default)
    # Every scene has a Units block; the default mapping is mechanical, written into summary.json
    # and reported at the end of the run.
    "$driver" run "$scenes/good.prm" --output out >stdout.txt 2>stderr.txt || fail "exit code $?"
    json_check out/summary.json 's["units"]["mapping"] == "mechanical" and s["units"]["length_m"] == 1e-6 and s["units"]["energy_J"] == 1.15e-18 and abs(s["units"]["time_s"] - 3.3333333333333335e-05) < 1e-20'
    json_check out/summary.json 'abs(s["units"]["pressure_Pa"] - 1.15) < 1e-12 and abs(s["units"]["force_N"] - 1.15e-12) < 1e-24'
    json_check out/summary.json 's["scene"]["Units"]["Mapping"] == "mechanical" and s["scene"]["Units"]["Length"] == 1e-6'
    grep -q "^units: mechanical mapping, 1 length = 1e-06 m, 1 energy = 1.15e-18 J" stdout.txt ||
      fail "no units line"
    ;;
  units_thermal)
    # The thermal mapping derives its base units from kBT and the spring constants; the scene
    # in summary.json shows the derived values.
    "$driver" run "$scenes/good.prm" --set Units/Mapping=thermal --output out >stdout.txt \
      2>stderr.txt || fail "exit code $?"
    json_check out/summary.json 's["units"]["mapping"] == "thermal" and abs(s["units"]["length_m"] - (4.1164e-21 / 1.15e-6) ** 0.5) < 1e-22 and s["units"]["energy_J"] == 4.1164e-21'
    json_check out/summary.json 'abs(s["units"]["length_m"] * 1e9 - 59.83) < 0.01 and abs(s["units"]["pressure_Pa"] - 19.2215) < 1e-4'
    json_check out/summary.json 's["scene"]["Units"]["Mapping"] == "thermal" and s["scene"]["Units"]["Length"] == s["units"]["length_m"] and s["scene"]["Units"]["Energy"] == 4.1164e-21'
    # Its summary's scene, fed back as a JSON scene, is accepted and gives the same units.
    /usr/bin/python3 -c 'import json,sys; s=json.load(open("out/summary.json"))["scene"]; json.dump(s, open("again.json","w"))'
    "$driver" run again.json --output again >stdout2.txt 2>stderr2.txt || fail "again.json: exit code $?"
    json_check again/summary.json 's["units"] == json.load(open("out/summary.json"))["units"]'
    ;;
  units_custom)
    "$driver" run "$scenes/units_custom.prm" --output out >stdout.txt 2>stderr.txt ||
      fail "exit code $?"
    json_check out/summary.json 's["units"]["mapping"] == "custom" and s["units"]["length_m"] == 2e-6 and s["units"]["energy_J"] == 4e-21 and s["units"]["time_s"] == 1e-3'
    json_check out/summary.json 'abs(s["units"]["pressure_Pa"] - 4e-21 / 8e-18) < 1e-15 and abs(s["units"]["frequency_Hz"] - 1e3) < 1e-9'
    ;;
  params_units)
    # `cellmech params SCENE` lists the Units entries with unit, pattern and documentation, the
    # values the mapping derives, and the mapping in use.
    "$driver" params "$scenes/units_custom.prm" >stdout.txt 2>stderr.txt || fail "exit code $?"
    grep -A4 "^  Units/Mapping$" stdout.txt >mapping.txt || fail "no Units/Mapping"
    grep -q "default: mechanical" mapping.txt || fail "no default mapping"
    grep -q "value:   custom" mapping.txt || fail "no scene mapping"
    grep -q "allowed: \[Selection mechanical|thermal|custom \]" mapping.txt || fail "no pattern"
    grep -A5 "^  Units/Length$" stdout.txt >length.txt || fail "no Units/Length"
    grep -q "unit:    m$" length.txt || fail "no unit"
    grep -q "value:   2e-06" length.txt || fail "no custom value"
    grep -q "Read with Mapping = custom" length.txt || fail "no documentation"
    grep -q "^units: custom mapping, 1 length = 2e-06 m" stdout.txt || fail "no units line"
    # A scene with the thermal mapping shows the derived length.
    printf 'set Case = cli_probe\nsubsection Units\n  set Mapping = thermal\nend\n' >thermal.prm
    "$driver" params thermal.prm >thermal.txt 2>stderr.txt || fail "thermal: exit code $?"
    grep -A3 "^  Units/Length$" thermal.txt | grep -q "value:   5.98287" || fail "no derived length"
    ;;
  include)
    # An included fragment's values (and a nested include's) reach the run; lines after the
    # include override it; a relative include is found from any working folder.
    "$driver" run "$scenes/include_good.prm" --output out >stdout.txt 2>stderr.txt || fail "exit code $?"
    json_check out/summary.json 's["scene"]["Probe"]["Radius"] == 4.0 and s["scene"]["Probe"]["Steps"] == 12'
    json_check out/summary.json 's["scene"]["Probe"]["Loading"]["Amplitude"] == 3.0'
    "$driver" params "$scenes/include_good.prm" >stdout.txt 2>stderr.txt || fail "params: exit code $?"
    grep -A3 "^  Probe/Radius$" stdout.txt | grep -q "value:   4" || fail "params: included value missing"
    ;;
  *)
    fail "unknown scenario"
    ;;
esac
echo "ok: $scenario"
