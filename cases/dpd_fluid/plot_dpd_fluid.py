"""Plots of a dpd_fluid run: temperature and pressure traces, shear stress, velocity profile.

Usage: /usr/bin/python3 plot_dpd_fluid.py RESULTS_DIR  (writes RESULTS_DIR/dpd_fluid.png)
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    # An empty field is a missing value (the program writes no "nan").
    return {k: [float(r[k]) if r[k] != "" else math.nan for r in rows] for k in rows[0]} if rows else {}


def slope(x, y):
    """Least-squares slope of y(x)."""
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    return sum((a - mx) * (b - my) for a, b in zip(x, y)) / sum((a - mx) ** 2 for a in x)


def main(directory):
    thermo = read(os.path.join(directory, "thermo.csv"))
    shear_path = os.path.join(directory, "shear.csv")
    profile_path = os.path.join(directory, "velocity_profile.csv")
    has_shear = os.path.exists(shear_path) and os.path.exists(profile_path)
    fig, axes = plt.subplots(1, 3 if has_shear else 2, figsize=(13 if has_shear else 9, 3.6))
    axes[0].plot(thermo["time"], thermo["temperature"], lw=0.8)
    axes[0].axhline(1.0, color="k", ls="--", lw=0.8, label="kBT = 1")
    axes[0].legend(fontsize=8)
    axes[0].set_xlabel("time")
    axes[0].set_ylabel("kinetic temperature")
    axes[1].plot(thermo["time"], thermo["pressure"], lw=0.8, label="total")
    axes[1].axhline(23.64, color="k", ls="--", lw=0.8, label="23.64 (dt -> 0)")
    axes[1].set_xlabel("time")
    axes[1].set_ylabel("pressure")
    axes[1].legend(fontsize=8)
    if has_shear:
        profile = read(profile_path)
        y, vx, imposed = profile["y"], profile["vx"], profile["vx_imposed"]
        axes[2].plot(y, vx, "o", ms=3, label=f"measured (slope {slope(y, vx):.3g})")
        axes[2].plot(y, imposed, "-", lw=0.8, label=f"imposed (slope {slope(y, imposed):.3g})")
        axes[2].set_xlabel("y")
        axes[2].set_ylabel("mean v_x")
        axes[2].legend(fontsize=8)
    fig.tight_layout()
    target = os.path.join(directory, "dpd_fluid.png")
    fig.savefig(target + ".tmp.png", dpi=120)
    os.replace(target + ".tmp.png", target)


if __name__ == "__main__":
    main(sys.argv[1])
