#!/usr/bin/python3
"""Plots for `doblab analyze --export DIR` (paper Figs. 3-5) from the CSVs in DIR.

usage: /usr/bin/python3 scripts/plot_analysis.py DIR

Reads DIR/inner_response.csv, DIR/root_locus_alpha.csv, DIR/root_locus_g.csv and writes
DIR/fig3_4_inner_sensitivity.png and DIR/fig5_root_loci.png. Needs Debian's python3-matplotlib.

With DIR/summary.json (the analysis JSON, written by --export) the figures also show
- the operating point: its |S_i|, |T_i| curves drawn bold, its closed-loop poles as red stars;
- the bounds 1/Γ_S and 1/Γ_T of Eq. 13/14 as horizontal lines on |S_i| and |T_i|;
- curves of loops that the analysis finds unstable (α or g_DOb outside the stable intervals)
  dotted and labelled UNSTABLE (their |S|, |T| mean nothing);
- a zoomed inset near z = 1, where the dominant discrete poles sit;
- colour bars labelled with the swept parameter.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def read_summary(d):
    path = os.path.join(d, "summary.json")
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        return json.load(f)


def in_intervals(v, intervals):
    """True when v lies in one of the [lo, hi] intervals (hi None = unbounded); None if unknown."""
    if intervals is None:
        return None
    for lo, hi in intervals:
        if v >= lo * (1 - 1e-9) and (hi is None or v <= hi * (1 + 1e-9)):
            return True
    return False


def curve_stable(summary, family, domain, alpha, g):
    if not summary:
        return None
    if domain == "discrete":
        iv = summary.get("intervals", {})
    else:
        iv = summary.get("continuous", {}).get("intervals", {})
    return in_intervals(alpha, iv.get("alpha")) if family == "alpha" else in_intervals(g, iv.get("g_dob"))


def operating_point(summary):
    m = summary.get("model", {})
    return summary.get("alpha"), m.get("g_dob")


def close(a, b):
    return a is not None and b is not None and abs(a - b) <= 1e-9 * max(abs(a), abs(b), 1e-300)


def inner_plots(d):
    rows = read(os.path.join(d, "inner_response.csv"))
    summary = read_summary(d)
    inner = summary.get("inner", {})
    gamma = {1: inner.get("gamma_s"), 2: inner.get("gamma_t")}
    op_alpha, op_g = operating_point(summary)
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5), sharex=True)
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
            stable = curve_stable(summary, family, domain, alpha, g)
            op = close(alpha, op_alpha) and close(g, op_g)
            style = "-" if domain == "discrete" else "--"
            if stable is False:
                style = ":"
            w = [p[0] for p in pts]
            label = "%s α=%.3g g=%.3g (x=%.3g)%s%s" % (domain[:4], alpha, g, x, " operating point" if op else "",
                                                      " UNSTABLE" if stable is False else "")
            for row, idx in ((0, 1), (1, 2)):
                mag = [20 * math.log10(max(p[idx], 1e-300)) for p in pts]
                axes[row][col].semilogx(w, mag, style, color=colours[label_key], lw=2.6 if op else 1.1,
                                        alpha=0.55 if stable is False else 1.0, label=label if row == 0 else None)
        for row, name in ((0, "Γ_S"), (1, "Γ_T")):
            gm = gamma[row + 1]
            if gm:
                axes[row][col].axhline(20 * math.log10(1.0 / gm), color="k", lw=1.0, ls="-.",
                                       label="1/%s = %.3g (%.1f dB)" % (name, 1.0 / gm, 20 * math.log10(1.0 / gm)))
        axes[0][col].set_title("|S_i| versus %s (solid: discrete, dashed: continuous)" % ("α" if family == "alpha" else "g_DOb"))
        axes[1][col].set_title("|T_i| versus %s" % ("α" if family == "alpha" else "g_DOb"))
        axes[1][col].set_xlabel("ω [rad/s]")
        for row in (0, 1):
            axes[row][col].set_ylabel("magnitude [dB]")
            axes[row][col].grid(True, which="both", alpha=0.3)
            axes[row][col].legend(fontsize=6)
    fig.tight_layout()
    out = os.path.join(d, "fig3_4_inner_sensitivity.png")
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def unit_circle(ax):
    t = [2 * math.pi * i / 2000 for i in range(2001)]
    ax.plot([math.cos(a) for a in t], [math.sin(a) for a in t], "k-", lw=0.8)


def locus(ax, rows, domain, title, xlabel, ylabel, on_z, param_label, op_poles=None):
    pts = [(float(r["param"]), float(r["re"]), float(r["im"])) for r in rows if r["domain"] == domain]
    if not pts:
        return
    logs = [math.log10(p[0]) for p in pts]
    sc = ax.scatter([p[1] for p in pts], [p[2] for p in pts], c=logs, s=3, cmap="viridis")
    if on_z:
        unit_circle(ax)
        ax.set_xlim(-1.6, 1.6)
        ax.set_ylim(-1.6, 1.6)
        ax.set_aspect("equal")
    else:
        ax.axvline(0.0, color="k", lw=0.8)
    if op_poles:
        ax.scatter([p[0] for p in op_poles], [p[1] for p in op_poles], marker="*", s=140, c="red",
                   edgecolors="k", linewidths=0.6, zorder=5, label="operating point")
        ax.legend(loc="lower left", fontsize=7)
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    plt.colorbar(sc, ax=ax, label="log10 " + param_label)
    if on_z:
        inset_near_one(ax, pts, logs, sc, op_poles)


def inset_near_one(ax, pts, logs, sc, op_poles):
    """Zoom on z = 1, where the dominant (slow) poles sit; the window follows the operating point."""
    dist = [math.hypot(p[0] - 1.0, p[1]) for p in (op_poles or [])]
    near = sorted(d for d in dist if d > 0)
    w = min(0.25, max(0.01, 2.5 * near[0])) if near else 0.08
    axins = ax.inset_axes([0.6, 0.03, 0.37, 0.37])  # lower right: empty in the z-plane
    sel = [(p, l) for p, l in zip(pts, logs) if 1 - w <= p[1] <= 1 + w and -w <= p[2] <= w]
    axins.scatter([p[0][1] for p in sel], [p[0][2] for p in sel], c=[p[1] for p in sel], s=4, cmap="viridis",
                  norm=sc.norm)
    unit_circle(axins)
    if op_poles:
        axins.scatter([p[0] for p in op_poles], [p[1] for p in op_poles], marker="*", s=110, c="red",
                      edgecolors="k", linewidths=0.6, zorder=5)
    axins.set_xlim(1 - w, 1 + w)
    axins.set_ylim(-w, w)
    axins.set_aspect("equal")
    axins.tick_params(labelsize=6)
    axins.set_title("near z = 1", fontsize=7)
    axins.grid(True, alpha=0.3)
    ax.indicate_inset_zoom(axins, edgecolor="0.3")


def root_loci(d):
    ra = read(os.path.join(d, "root_locus_alpha.csv"))
    rg = read(os.path.join(d, "root_locus_g.csv"))
    summary = read_summary(d)
    z_op = summary.get("outer", {}).get("poles")
    s_op = summary.get("continuous", {}).get("poles")
    fig, axes = plt.subplots(1, 3, figsize=(18, 5.8))
    locus(axes[0], ra, "continuous", "a) continuous, versus α", "Re s [1/s]", "Im s [rad/s]", False, "α", s_op)
    axes[0].set_xlim(-3000, 500)
    locus(axes[1], ra, "discrete", "b) discrete, versus α", "Re z", "Im z", True, "α", z_op)
    locus(axes[2], rg, "discrete", "c) discrete, versus g_DOb", "Re z", "Im z", True, "g_DOb [rad/s]", z_op)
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
