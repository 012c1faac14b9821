#!/usr/bin/env bash
# check_units_every_case.sh CELLMECH WORK_DIR SCENE...
#
# Every case has the scene-wide `Units` block (cases/common/scene_units.h): `cellmech params`
# lists Units/Mapping once per registered case, and in each SCENE a bad mapping and a non-positive
# custom value are bad input (exit 2, nothing on stdout, one stderr line naming the parameter),
# refused before anything runs or is written.
set -uo pipefail
cellmech=$1 work=$2
shift 2
rm -rf "$work"
mkdir -p "$work"
cd "$work"
fail=0

cases=$("$cellmech" params | grep -c "^Case ")
units=$("$cellmech" params | grep -c "^  Units/Mapping$")
if [[ $cases -eq 0 || $cases -ne $units ]]; then
  echo "FAIL: $cases cases, $units of them list Units/Mapping"
  fail=1
else
  echo "ok: all $cases cases list Units/Mapping"
fi

expect() { # expect <scene> <regex> <--set ...>
  local scene=$1 regex=$2
  shift 2
  local status=0
  "$cellmech" run "$scene" --output out --quiet "$@" >stdout.txt 2>stderr.txt || status=$?
  local lines
  lines=$(wc -l <stderr.txt)
  if [[ $status -ne 2 || -s stdout.txt || $lines -ne 1 || -e out ]] || ! grep -Eq -- "$regex" stderr.txt; then
    echo "FAIL: $scene $* -> exit $status, $lines stderr lines: $(cat stderr.txt)"
    fail=1
  else
    echo "ok: $(basename "$scene") $* -> $(cat stderr.txt)"
  fi
  rm -rf out stdout.txt stderr.txt
}
for scene in "$@"; do
  expect "$scene" "^cellmech: error: --set: Units/Mapping: value 'lj' does not match \[Selection mechanical\|thermal\|custom \]$" \
    --set Units/Mapping=lj
  expect "$scene" "^cellmech: error: --set: Units/Length: must be positive and finite with Mapping = custom, got 0 m$" \
    --set Units/Mapping=custom --set Units/Length=0
done
exit $fail
