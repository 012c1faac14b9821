#!/bin/bash
# check_rest_shape_small.sh CELLMECH SCENE WORK_DIR SPHERE_RUN
#
# Coupling/Rest shape end to end on the small coupled scene: its particles-only run (the same
# cell, relaxed), then the coupled run started in that run's relaxed shape. The coupled run must
# finish with a Young's modulus, report the particle cell's area and volume strains, and its
# ball must have the relaxed membrane's shape: the ball's top on the tool axis (reference mesh of
# relaxed_continuum) where the relaxed particle membrane's top is, and not where the ball of
# SPHERE_RUN (the same coupled scene without a rest shape) has it, on the built sphere.
# Prints "[measure]" lines. About a minute.
set -euo pipefail
cellmech=$1 scene=$2 out=$3 sphere_run=$4
rm -rf "$out"
mkdir -p "$out"
"$cellmech" run "$scene" --set Model=particles --threads 1 --quiet --output "$out/particles"
"$cellmech" run "$scene" --threads 1 --quiet --output "$out/coupled" \
  --set "Coupling/Rest shape=$out/particles/relaxed_state.h5"
/usr/bin/python3 - "$out" "$sphere_run" <<'PY'
import json, sys
import h5py, numpy
out, sphere_run = sys.argv[1], sys.argv[2]
summary = json.load(open(out + "/coupled/summary.json"))
results = summary["results"]
for key in ["young_modulus_kPa", "rest_shape_area_strain", "rest_shape_volume_strain"]:
    if key not in results:
        sys.exit("FAIL: the coupled run's summary.json has no %s" % key)
state = h5py.File(out + "/particles/relaxed_state.h5", "r")
x = numpy.c_[state["x"][:], state["y"][:], state["z"][:]]
membrane = x[state["species"][:] == 0]
mesh = h5py.File(out + "/coupled/relaxed_continuum_0000.h5", "r")["nodes"][:]
# The ball's top node is the image of the sphere's top, on the tool axis: it must lie on the
# relaxed membrane, whose vertices near the axis are within about l0^2 / (8 R) of its facets.
ball = mesh[numpy.argmax(mesh[:, 2])]
near = numpy.hypot(membrane[:, 0] - ball[0], membrane[:, 1] - ball[1]) < 0.6
particle_top = membrane[near, 2].max()
ball_top = ball[2]
sphere_top = h5py.File(sphere_run + "/relaxed_continuum_0000.h5", "r")["nodes"][:, 2].max()
print("[measure] E %.4g kPa; particle cell's area strain %.4g, volume strain %.4g" % (
    results["young_modulus_kPa"], results["rest_shape_area_strain"],
    results["rest_shape_volume_strain"]))
print("[measure] top on the axis: relaxed particle membrane %.4f, coupled ball %.4f, built "
      "sphere %.4f" % (particle_top, ball_top, sphere_top))
if not abs(ball_top - particle_top) < 0.25 * abs(sphere_top - particle_top):
    sys.exit("FAIL: the ball's top is not the relaxed membrane's")
PY
