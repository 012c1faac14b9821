"""Figure 1 of the paper for a membrane_rheology run: (A) MSD of the tracked membrane particles
against lag time, (B) G' and G'' against the Laplace frequency s with the quadratic log-log fits
of the high-frequency window; plus area/volume deviations and the bond-length histogram.

Usage: /usr/bin/python3 plot_membrane_rheology.py RESULTS_DIR  (writes membrane_rheology.png)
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


def positive(x, y):
    pairs = [(a, b) for a, b in zip(x, y) if b > 0 and not math.isnan(b)]
    return [p[0] for p in pairs], [p[1] for p in pairs]


def main(directory):
    msd = read(os.path.join(directory, "msd.csv"))
    mod = read(os.path.join(directory, "moduli.csv"))
    series = read(os.path.join(directory, "membrane.csv"))
    bonds = read(os.path.join(directory, "bond_lengths.csv"))
    fig, ax = plt.subplots(2, 2, figsize=(11, 8.5))

    a = ax[0][0]
    a.loglog(msd["lag"], msd["msd"], "o--", ms=3, label="MSD (40 tracked particles)")
    a.set_xlabel("lag time t [sim]")
    a.set_ylabel(r"$\langle \Delta r^2 \rangle$ [sim length$^2$]")
    a.set_title("(A) mean-square displacement")
    a.legend()

    b = ax[0][1]
    for key, fit, label, colour in (("G_storage", "G_storage_fit", "G'", "C0"),
                                    ("G_loss", "G_loss_fit", "G''", "C3")):
        x, y = positive(mod["s"], mod[key])
        b.loglog(x, y, "--", marker="o", ms=3, color=colour, label=label + " (GSER)")
        xf, yf = positive(mod["s"], mod[fit])
        if xf:
            b.loglog(xf, yf, "-", lw=2.5, color=colour, alpha=0.6, label=label + " quadratic fit")
    b.set_xlabel("Laplace frequency s = 1/t [sim]")
    b.set_ylabel("modulus [sim]")
    b.set_title("(B) storage and loss moduli")
    b.legend(fontsize=8)

    c = ax[1][0]
    if series:
        c.plot(series["time"], [100 * v for v in series["area_deviation"]], label="A/A0 - 1")
        c.plot(series["time"], [100 * v for v in series["volume_deviation"]], label="V/V0 - 1")
    c.set_xlabel("time [sim]")
    c.set_ylabel("deviation [%]")
    c.set_title("area and volume")
    c.legend()

    d = ax[1][1]
    if bonds:
        width = bonds["length"][1] - bonds["length"][0]
        d.bar(bonds["length"], bonds["count"], width=width)
    d.set_xlabel("bond length (0 to l_max)")
    d.set_ylabel("bonds")
    d.set_title("bond-length histogram (end of run)")

    fig.tight_layout()
    out = os.path.join(directory, "membrane_rheology.png")
    fig.savefig(out + ".tmp.png", dpi=110)
    os.replace(out + ".tmp.png", out)


if __name__ == "__main__":
    main(sys.argv[1])
