#!/usr/bin/env bash
# check_calibrate.sh SCENARIO CELLMECH DATA_DIR SOURCE_DIR WORK_DIR
#
# `cellmech calibrate` that succeeds: the fragment it writes (atomically, with the fit in its
# header), what it prints, and scenes that include the fragment. DATA_DIR is tests/cli/calibrate.
set -euo pipefail

scenario=$1 cellmech=$2 data=$3 source=$4 work_dir=$5
rm -rf "$work_dir"
mkdir -p "$work_dir"
cd "$work_dir"

fail() {
  echo "FAIL ($scenario): $*"
  for f in stdout.txt stderr.txt; do [[ -f $f ]] && { echo "--- $f:"; cat "$f"; }; done
  exit 1
}

# value FILE NAME: the value of `set NAME = ...` in a parameter file.
value() {
  sed -n "s/^ *set $2 *= *//p" "$1"
}

case $scenario in
  si_csv)
    # good.csv samples G_inf = 50 Pa + (100 Pa, 1 ms) + (200 Pa, 0.1 ms) over three decades: with
    # 4 branches per decade the fit is close, every modulus positive, in simulation units
    # (1 pressure unit = 1.15 Pa, 1 time unit = 3.333e-5 s).
    "$cellmech" calibrate "$data/good.csv" --branches-per-decade 4 --output bulk.prm \
      >stdout.txt 2>stderr.txt || fail "exit code $?"
    [[ -s bulk.prm && ! -e bulk.prm.tmp ]] || fail "no fragment, or a temporary left"
    [[ ! -s stderr.txt ]] || fail "stderr is not empty"
    grep -q "^Written: bulk.prm$" stdout.txt || fail "no 'Written' line"
    grep -Eq "^  relative rms error of G\*: [0-9.e-]+$" stdout.txt || fail "no rms error printed"
    grep -Eq "^  branches: [0-9]+ of [0-9]+ on the grid \(4 per decade\); every modulus >= 0" stdout.txt ||
      fail "no branch count printed"
    grep -q "^# Relative rms error of G\* over the data" bulk.prm || fail "no rms error in the fragment"
    grep -q "converted from SI with 1 time unit = 3.33333e-05 s, 1 pressure unit = 1.15 Pa" bulk.prm ||
      fail "no unit note in the fragment"
    /usr/bin/python3 - bulk.prm <<'PY' || fail "fragment values"
import re, sys
text = open(sys.argv[1]).read()
get = lambda name: re.search(r"set %s *= *(.*)" % name, text).group(1)
rms = float(re.search(r"Relative rms error of G\* over the data, .*: (\S+)", text).group(1))
g_inf = float(get("Long-term shear modulus"))
g = [float(x) for x in get("Branch shear moduli").split(",")]
tau = [float(x) for x in get("Branch relaxation times").split(",")]
assert rms < 0.02, rms
assert len(g) == len(tau) >= 2 and min(g) > 0 and min(tau) > 0, (g, tau)
# G_inf = 50 Pa = 43.5 units; the instantaneous modulus 350 Pa = 304 units.
assert abs(g_inf - 50 / 1.15) < 0.1 * 50 / 1.15, g_inf
assert abs(g_inf + sum(g) - 350 / 1.15) < 0.05 * 350 / 1.15, (g_inf, sum(g))
assert get("Poisson ratio") == "0.3" and get("Bulk modulus") == "0"
assert text.count("subsection") == 2 and text.rstrip().endswith("end\nend")
PY
    ;;
  rheology_run)
    # A cytoskeleton_rheology results folder: moduli.csv in the run's own simulation units.
    "$cellmech" calibrate "$data/rheology_run" --output bulk.prm --poisson-ratio 0.25 \
      >stdout.txt 2>stderr.txt || fail "exit code $?"
    grep -q "simulation units of the run (its unit mapping is the target's" bulk.prm ||
      fail "no unit note"
    grep -q "5 frequencies" bulk.prm || fail "not the run's five frequencies"
    [[ $(value bulk.prm "Poisson ratio") == 0.25 ]] || fail "Poisson ratio"
    ;;
  included_by_a_scene)
    # A continuum scene includes the fragment after its own material: `cellmech params` shows the
    # fragment's values, which a later line of the scene still overrides.
    "$cellmech" calibrate "$data/good.csv" --output bulk.prm >stdout.txt 2>stderr.txt ||
      fail "exit code $?"
    cat >scene.prm <<EOF
include $source/cases/continuum_indentation/continuum_indentation.prm
include bulk.prm
subsection Continuum
  subsection Material
    set Poisson ratio = 0.35
  end
end
EOF
    "$cellmech" params scene.prm >params.txt 2>stderr.txt || fail "params: exit code $?"
    g_inf=$(value bulk.prm "Long-term shear modulus")
    grep -A3 "^  Continuum/Material/Long-term shear modulus$" params.txt | grep -qF "value:   $g_inf" ||
      fail "the fragment's G_inf ($g_inf) did not reach the scene"
    grep -A3 "^  Continuum/Material/Branch relaxation times$" params.txt |
      grep -qF "value:   $(value bulk.prm "Branch relaxation times")" || fail "the branch times"
    grep -A3 "^  Continuum/Material/Poisson ratio$" params.txt | grep -qF "value:   0.35" ||
      fail "the scene's own later value did not win"
    ;;
  units_of_a_scene)
    # --units: the mapping of the scene the fragment is for. A time unit twice the default halves
    # every relaxation time in simulation units; the moduli stay (same pressure unit).
    "$cellmech" calibrate "$data/good.csv" --output default.prm >stdout.txt 2>stderr.txt ||
      fail "exit code $?"
    cat >slow.prm <<EOF
include $source/cases/indentation/indentation_small.prm
subsection Units
  set Mapping = custom
  set Length  = 1e-6
  set Energy  = 1.15e-18
  set Time    = 6.666666666666667e-5
end
EOF
    "$cellmech" calibrate "$data/good.csv" --units slow.prm --output slow_bulk.prm \
      >stdout.txt 2>stderr.txt || fail "--units: exit code $?"
    grep -q "1 time unit = 6.66667e-05 s" slow_bulk.prm || fail "no unit note"
    /usr/bin/python3 - default.prm slow_bulk.prm <<'PY' || fail "relaxation times not scaled"
import re, sys
def read(path):
    text = open(path).read()
    get = lambda name: [float(x) for x in re.search(r"set %s *= *(.*)" % name, text).group(1).split(",")]
    return get("Long-term shear modulus"), get("Branch shear moduli"), get("Branch relaxation times")
(g0, g, tau), (g0s, gs, taus) = read(sys.argv[1]), read(sys.argv[2])
close = lambda a, b: all(abs(x - y) <= 1e-9 * abs(y) for x, y in zip(a, b)) and len(a) == len(b)
assert close(g0s, g0) and close(gs, g), (g0, g0s, g, gs)
assert close(taus, [t / 2 for t in tau]), (tau, taus)
PY
    ;;
  *)
    fail "unknown scenario"
    ;;
esac
echo "ok ($scenario)"
