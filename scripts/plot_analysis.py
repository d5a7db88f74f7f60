#!/usr/bin/python3
"""Plots for `doblab analyze --export DIR` (paper Figs. 3-5) from the CSVs in DIR.

usage: /usr/bin/python3 scripts/plot_analysis.py DIR

Reads DIR/inner_response.csv, DIR/root_locus_alpha.csv, DIR/root_locus_g.csv and writes
DIR/fig3_4_inner_sensitivity.png and DIR/fig5_root_loci.png. Needs Debian's python3-matplotlib.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def inner_plots(d):
    rows = read(os.path.join(d, "inner_response.csv"))
    fig, axes = plt.subplots(2, 2, figsize=(11, 8), sharex=True)
    for col, family in enumerate(("alpha", "g")):
        curves = {}
        for r in rows:
            if r["family"] != family:
                continue
            key = (r["domain"], float(r["alpha"]), float(r["g_dob"]), float(r["x"]))
            curves.setdefault(key, []).append((float(r["omega"]), float(r["S"]), float(r["T"])))
        colours = {}
        for (domain, alpha, g, x), pts in sorted(curves.items()):
            label_key = (alpha, g)
            if label_key not in colours:
                colours[label_key] = "C%d" % len(colours)
            style = "-" if domain == "discrete" else "--"
            w = [p[0] for p in pts]
            label = "%s α=%.3g g=%.3g (x=%.3g)" % (domain[:4], alpha, g, x)
            for row, idx in ((0, 1), (1, 2)):
                mag = [20 * math.log10(max(p[idx], 1e-300)) for p in pts]
                axes[row][col].semilogx(w, mag, style, color=colours[label_key], label=label if row == 0 else None)
        axes[0][col].set_title("|S_i| versus %s (solid: discrete, dashed: continuous)" % ("α" if family == "alpha" else "g_DOb"))
        axes[1][col].set_title("|T_i| versus %s" % ("α" if family == "alpha" else "g_DOb"))
        axes[1][col].set_xlabel("ω [rad/s]")
        for row in (0, 1):
            axes[row][col].set_ylabel("dB")
            axes[row][col].grid(True, which="both", alpha=0.3)
        axes[0][col].legend(fontsize=6)
    fig.tight_layout()
    out = os.path.join(d, "fig3_4_inner_sensitivity.png")
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def locus(ax, rows, domain, title, xlabel, ylabel, unit_circle):
    pts = [(float(r["param"]), float(r["re"]), float(r["im"])) for r in rows if r["domain"] == domain]
    if not pts:
        return
    logs = [math.log10(p[0]) for p in pts]
    sc = ax.scatter([p[1] for p in pts], [p[2] for p in pts], c=logs, s=3, cmap="viridis")
    if unit_circle:
        t = [2 * math.pi * i / 400 for i in range(401)]
        ax.plot([math.cos(a) for a in t], [math.sin(a) for a in t], "k-", lw=0.8)
        ax.set_xlim(-1.6, 1.6)
        ax.set_ylim(-1.6, 1.6)
        ax.set_aspect("equal")
    else:
        ax.axvline(0.0, color="k", lw=0.8)
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    plt.colorbar(sc, ax=ax, label="log10(parameter)")


def root_loci(d):
    ra = read(os.path.join(d, "root_locus_alpha.csv"))
    rg = read(os.path.join(d, "root_locus_g.csv"))
    fig, axes = plt.subplots(1, 3, figsize=(16, 5))
    locus(axes[0], ra, "continuous", "a) continuous, versus α", "Re s", "Im s", False)
    axes[0].set_xlim(-3000, 500)
    locus(axes[1], ra, "discrete", "b) discrete, versus α", "Re z", "Im z", True)
    locus(axes[2], rg, "discrete", "c) discrete, versus g_DOb", "Re z", "Im z", True)
    fig.tight_layout()
    out = os.path.join(d, "fig5_root_loci.png")
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = sys.argv[1]
    for out in (inner_plots(d), root_loci(d)):
        print("wrote", out, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
