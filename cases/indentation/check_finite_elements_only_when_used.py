#!/usr/bin/python3
"""A scene pays for the finite elements only when it has them (issue 19): the summary.json of a
particles-only run must show no mesh built and MPI not started, that of a coupled run both.

    check_finite_elements_only_when_used.py PARTICLES_SUMMARY COUPLED_SUMMARY"""
import json
import sys


def main():
    with open(sys.argv[1]) as f:
        particles = json.load(f)
    with open(sys.argv[2]) as f:
        coupled = json.load(f)
    print("particles-only: %d meshes, MPI %s; coupled: %d meshes, MPI %s" %
          (particles["finite_element_meshes"], particles["mpi_initialized"],
           coupled["finite_element_meshes"], coupled["mpi_initialized"]))
    ok = (particles["finite_element_meshes"] == 0 and particles["mpi_initialized"] is False and
          coupled["finite_element_meshes"] >= 1 and coupled["mpi_initialized"] is True)
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
