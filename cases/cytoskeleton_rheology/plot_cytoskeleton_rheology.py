"""Plots of a cytoskeleton_rheology run, after the paper's Figure 2: (A) shear stress against time
at one frequency with its sinusoid fit, (B) G' and G'' against frequency.

Usage: /usr/bin/python3 plot_cytoskeleton_rheology.py RESULTS_DIR
(writes RESULTS_DIR/cytoskeleton_rheology.png)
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


def main(directory):
    stress = read(os.path.join(directory, "stress.csv"))
    moduli = read(os.path.join(directory, "moduli.csv"))
    freqs = moduli["frequency"]
    # Panel A at the frequency closest (in log) to the middle of the list.
    pick = sorted(freqs)[len(freqs) // 2]
    rows = [k for k, f in enumerate(stress["frequency"]) if f == pick]
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    t = [stress["time"][k] for k in rows]
    a.plot(t, [stress["stress"][k] for k in rows], ".", ms=3, label="stress (virial)")
    a.plot(t, [stress["stress_fit"][k] for k in rows], "-", label="sinusoid fit")
    a2 = a.twinx()
    a2.plot(t, [stress["strain"][k] for k in rows], "k:", lw=1, label="strain")
    a2.set_ylabel("strain")
    a.set_xlabel("time [sim]")
    a.set_ylabel("shear stress [sim]")
    a.set_title("(A) f = %g (sim units)" % pick)
    a.legend(loc="upper left", fontsize=8)
    hz = moduli["frequency_Hz"]
    # Log axes: non-positive moduli (noise about zero) are left out, not clipped.
    for key, style, label in (("G_storage_Pa", "x-", "G'"), ("G_loss_Pa", "o-", "G''")):
        pts = [(f, g) for f, g in zip(hz, moduli[key]) if g > 0]
        b.loglog([p[0] for p in pts], [p[1] for p in pts], style, mfc="none", label=label)
    b.set_xlabel("frequency [Hz]")
    b.set_ylabel("modulus [Pa]")
    b.set_title("(B) storage and loss moduli")
    b.legend()
    fig.tight_layout()
    out = os.path.join(directory, "cytoskeleton_rheology.png")
    fig.savefig(out + ".tmp.png", dpi=120)
    os.replace(out + ".tmp.png", out)


if __name__ == "__main__":
    main(sys.argv[1])
