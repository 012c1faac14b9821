#!/usr/bin/python3
"""Plots of the microinjection case: heat map of the normal strain along the injection axis on the
section through the cell centre (like Figure 5b/6), the strain histogram, and the injection force."""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def read(path, skip_comments=False):
    with open(path) as f:
        lines = [l for l in f if not (skip_comments and (l.startswith("#") or not l.strip()))]
    rows = list(csv.DictReader(lines))
    # An empty field is a missing value (the program writes no "nan").
    return {k: [float(r[k]) if r[k] != "" else math.nan for r in rows] for k in rows[0]} if rows else {}


def save(fig, folder, name):
    tmp = os.path.join(folder, name + ".tmp")
    fig.savefig(tmp, format="png", dpi=120)
    os.replace(tmp, os.path.join(folder, name))


def main(folder):
    m = read(os.path.join(folder, "strain_section.csv"))
    fig, ax = plt.subplots(figsize=(6, 5))
    sc = ax.scatter(m["x"], m["y"], c=m["strain"], cmap="coolwarm_r", s=12, vmin=-0.3, vmax=0.3)
    fig.colorbar(sc, label="normal strain E_yy")
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y (injection axis)")
    ax.set_title("strain at rupture, section through the centre")
    save(fig, folder, "strain_heatmap.png")

    h = read(os.path.join(folder, "strain_histogram.csv"), skip_comments=True)
    fig, ax = plt.subplots(figsize=(6, 4))
    widths = [u - l for l, u in zip(h["lower"], h["upper"])]
    ax.bar(h["lower"], h["count"], width=widths, align="edge", edgecolor="k")
    ax.set_xlabel("normal strain along the injection axis")
    ax.set_ylabel("particles")
    save(fig, folder, "strain_histogram.png")

    i = read(os.path.join(folder, "injection.csv"))
    if i:
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(i["depth_um"], i["force_nN"])
        ax.set_xlabel("injection depth (um)")
        ax.set_ylabel("force on the pipette (nN)")
        save(fig, folder, "injection_force.png")


if __name__ == "__main__":
    main(sys.argv[1])
