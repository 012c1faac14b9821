#!/bin/bash
# Bad geometry is an input error (exit 2, one line naming the parameter) and nothing runs.
set -uo pipefail
cellmech=$1
dir=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail=0
expect() { # expect <parameter named in the message> <scene> <--set ...>
  local what=$1 scene=$2
  shift 2
  local msg
  msg=$("$cellmech" run "$scene" "$@" --output "$out/run" --quiet 2>&1 >/dev/null)
  local rc=$?
  if [ $rc -ne 2 ] || ! grep -q "$what" <<<"$msg"; then
    echo "FAIL: $* -> exit $rc: $msg"
    fail=1
  else
    echo "ok: $* -> $msg"
  fi
}
expect "Probe/Gap" "$dir/indentation/indentation_small.prm" --set "Probe/Gap=-1"
expect "Probe/Gap" "$dir/indentation/indentation_small.prm" --set "Probe/Gap=0.1"
expect "Probe/Half angle" "$dir/indentation/indentation_small.prm" --set "Probe/Half angle=0"
expect "Substrate/Side" "$dir/indentation/indentation_small.prm" --set "Substrate/Side=2"
expect "Substrate/Adhesion radius" "$dir/indentation/indentation_small.prm" --set "Substrate/Adhesion radius=1.5"
expect "Substrate/Adhesion radius" "$dir/indentation/indentation_small.prm" --set "Substrate/Adhesion radius=0.1"
expect "Substrate/Adhesion stiffness" "$dir/indentation/indentation_small.prm" --set "Substrate/Adhesion stiffness=0"
expect "Membrane/Maximum length" "$dir/indentation/indentation_small.prm" --set "Membrane/Maximum length=0.5"
expect "Continuum model/Contact penalty factor" "$dir/indentation/indentation_coupled_small.prm" --set Model=continuum --set "Continuum model/Contact penalty factor=0"
expect "Tip refinements" "$dir/indentation/indentation_coupled_small.prm" --set Model=continuum --set "Continuum model/Tip refinements=9"
expect "Patch friction" "$dir/indentation/indentation_coupled_small.prm" --set "Coupling/Patch friction=-1"
expect "Coupling/Rest shape: .*: file does not exist" "$dir/indentation/indentation_coupled_small.prm" --set "Coupling/Rest shape=$out/no_such_state.h5"
: >"$out/empty.h5"
expect "Coupling/Rest shape: .*empty.h5" "$dir/indentation/indentation_coupled_small.prm" --set "Coupling/Rest shape=$out/empty.h5"
expect "Model" "$dir/microinjection/microinjection_small.prm" --set Model=continuum
expect "Holding pipette/Gap" "$dir/microinjection/microinjection_small.prm" --set "Holding pipette/Gap=-2"
expect "Injection pipette/Gap" "$dir/microinjection/microinjection_small.prm" --set "Injection pipette/Gap=-0.5"
expect "Suction/Pressure" "$dir/microinjection/microinjection_small.prm" --set "Holding pipette/Enabled=false"
exit $fail
