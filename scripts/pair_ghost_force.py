#!/usr/bin/python3
"""The force that the membrane's DPD repulsion leaves on a coupled cap under force blending, from
a relaxed particle state (docs/coupling.md, "Force blending on the cell").

    pair_ghost_force.py STATE.h5 [--patch-radius 3] [--width 2] [--floor 0.3] [--a 100] [--rc 0.5]

Force blending weighs the bonded terms' force on each member by alpha at that member, while the
pair term weighs each pair by (alpha_i + alpha_j) / 2. For a pre-stressed membrane the difference,
sum_j f_ij (alpha_ij - alpha_i) on particle i, does not vanish where alpha varies. This evaluates
it for the membrane-membrane repulsion a (1 - r / rc) of STATE's membrane particles (species 0),
with alpha of the linear profile around the cap's top point (the zone's centre on the tool axis),
and prints its sum along z over the cap and over the handshake shell, and its mean normal and
tangential (towards the pole) parts in the shell. Needs h5py and scipy (Debian's python3)."""
import argparse

import h5py
import numpy as np
from scipy.spatial import cKDTree


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("state")
    parser.add_argument("--patch-radius", type=float, default=3.0)
    parser.add_argument("--width", type=float, default=2.0)
    parser.add_argument("--floor", type=float, default=0.3)
    parser.add_argument("--a", type=float, default=100.0)
    parser.add_argument("--rc", type=float, default=0.5)
    parser.add_argument("--cell-radius", type=float, default=8.0)
    args = parser.parse_args()

    with h5py.File(args.state, "r") as f:
        x = np.stack([f["x"][:], f["y"][:], f["z"][:]], axis=1)
        species = f["species"][:]
    X = x[species == 0]
    centre = np.array([X[:, 0].mean(), X[:, 1].mean(), X[:, 2].max()])
    d = np.linalg.norm(X - centre, axis=1)
    r_p, w, floor = args.patch_radius, args.width, args.floor
    alpha = np.where(d < r_p, 1.0,
                     np.where(d < r_p + w, 1 - (1 - floor) * (d - r_p) / w, 0.0))

    pairs = cKDTree(X).query_pairs(args.rc, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    r = X[i] - X[j]
    length = np.linalg.norm(r, axis=1)
    f = (args.a * (1 - length / args.rc) / length)[:, None] * r  # on i; -f on j
    pairwise = (alpha[i] + alpha[j]) / 2
    ghost = np.zeros_like(X)
    np.add.at(ghost, i, (pairwise - alpha[i])[:, None] * f)
    np.add.at(ghost, j, -(pairwise - alpha[j])[:, None] * f)

    shell = (d > r_p) & (d < r_p + w)
    normal = X - (centre - np.array([0.0, 0.0, args.cell_radius]))
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    to_pole = centre - X
    to_pole -= (to_pole * normal).sum(axis=1)[:, None] * normal
    to_pole /= np.linalg.norm(to_pole, axis=1)[:, None] + 1e-300
    print("%s: %d cap particles, %d in the shell, %d pairs" % (args.state, len(X), shell.sum(),
                                                             len(pairs)))
    print("ghost force along z: %.1f over the cap, %.1f over the shell (force units)" %
          (ghost[:, 2].sum(), ghost[shell, 2].sum()))
    print("in the shell: mean |ghost| %.3f, normal part %.3f, part towards the pole %.3f" %
          (np.linalg.norm(ghost[shell], axis=1).mean(), (ghost[shell] * normal[shell]).sum(1).mean(),
           (ghost[shell] * to_pole[shell]).sum(1).mean()))


if __name__ == "__main__":
    main()
