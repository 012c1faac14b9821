#!/bin/bash
# Temperature vs time step of the particle models, with and without their bonded terms
# (docs/accuracy.md, "Stability"): the same simulated time at each dt, the mean kinetic
# temperature of its second half. Usage: scripts/stability_temperature.sh [build folder]
set -euo pipefail
study=${1:-build}/tests/stability/stability_study
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
for dt in 0.005 0.01 0.02 0.03; do # 50 time units
  "$study" temperature fluid $dt $(/usr/bin/python3 -c "print(round(50 / $dt))") pairs
done
for model in membrane network cell; do # 5 time units
  for dt in 2.5e-4 5e-4 1e-3; do
    for terms in bonded pairs; do
      "$study" temperature $model $dt $(/usr/bin/python3 -c "print(round(5 / $dt))") $terms ||
        echo "$model $terms: dt $dt failed"
    done
  done
done
