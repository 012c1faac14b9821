#!/usr/bin/python3
"""Plots of the indentation case (like the paper's Figure 3B): the force-indentation curve with the
Sneddon fit drawn and the fit window shaded, the raw force-travel curve, and the relaxation."""
import csv
import math
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    # An empty field is a missing value (the program writes no "nan").
    return {k: [float(r[k]) if r[k] != "" else math.nan for r in rows] for k in rows[0]} if rows else {}


def main(folder):
    c = read(os.path.join(folder, "force_indentation.csv"))
    t = read(os.path.join(folder, "force_travel.csv"))
    # A continuum run (Model = continuum) starts from the stress-free ball: no relaxation.
    relaxation = os.path.join(folder, "relaxation.csv")
    r = read(relaxation) if os.path.exists(relaxation) else {}
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    a = ax[0]
    a.plot(c["depth_um"], c["force_nN"], ".", ms=3, label="simulation")
    a.plot(c["depth_um"], c["sneddon_fit_nN"], "-", label="Sneddon cone fit")
    win = [d for d, w in zip(c["depth_um"], c["in_window"]) if w > 0]
    if win:
        a.axvspan(min(win), max(win), color="0.9", label="fit window")
    a.set_xlabel("indentation depth (um)")
    a.set_ylabel("force (nN)")
    a.set_title("force-indentation")
    a.legend()
    a = ax[1]
    a.plot(t["travel_um"], t["force_nN"], "-", lw=0.8, label="probe")
    a.plot(t["travel_um"], [-x for x in t["substrate_force_nN"]], "-", lw=0.8, label="-substrate")
    a.set_xlabel("probe travel (um)")
    a.set_ylabel("force (nN)")
    a.set_title("force-travel (raw samples)")
    a.legend()
    a = ax[2]
    if not r:
        a.text(0.5, 0.5, "no relaxation\n(continuum model)", ha="center", va="center")
        a.set_axis_off()
    else:
        plot_relaxation(a, r)
    fig.tight_layout()
    tmp = os.path.join(folder, "force_indentation.png.tmp")
    fig.savefig(tmp, format="png", dpi=120)
    os.replace(tmp, os.path.join(folder, "force_indentation.png"))


def plot_relaxation(a, r):
    a.plot(r["step"], r["potential_energy"], "o-")
    a.set_xlabel("relaxation step")
    a.set_ylabel("potential energy")
    b = a.twinx()
    b.plot(r["step"], r["cell_height"], "s-", color="C1")
    b.set_ylabel("cell height", color="C1")
    a.set_title("relaxation")


if __name__ == "__main__":
    main(sys.argv[1])
