#!/usr/bin/python3
"""Map of a `doblab sweep` run: observed classes with the predicted boundary on top.

usage: /usr/bin/python3 scripts/plot_sweep.py DIR   (reads DIR/sweep.json, writes DIR/sweep_map.png)
1-D: observed envelope growth rate and predicted ln max|p| against the key, points coloured by
the observed class, predicted (and observed, with --refine) boundaries as vertical lines.
2-D: one marker per point coloured by the observed class (the predicted one when not observed),
the predicted boundary points joined as a line.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLORS = {"decaying": "tab:green", "sustained": "tab:orange", "growing": "tab:red", "diverged": "darkred", "unknown": "tab:gray"}


def cls(p):
    if "error" in p:
        return "unknown"
    if "observed" in p:
        return p["observed"]["classification"]
    return p["predicted"]["classification"]


def main(directory):
    with open(os.path.join(directory, "sweep.json"), encoding="utf-8") as f:
        sweep = json.load(f)
    axes = sweep["axes"]
    points = sweep["points"]
    bounds = sweep["boundaries"]
    fig, ax = plt.subplots(figsize=(8, 5.5))
    k0 = axes[0]["key"]
    if len(axes) == 1:
        xs = [p["values"][k0] for p in points if "error" not in p]
        pred = [p["predicted"]["growth_rate_per_sample"] for p in points if "error" not in p]
        ax.plot(xs, pred, "k-", lw=1, label="predicted ln max|p|")
        for c, col in COLORS.items():
            sel = [p for p in points if "observed" in p and cls(p) == c and p["observed"]["growth_rate_per_sample"] is not None]
            if sel:
                ax.scatter([p["values"][k0] for p in sel], [p["observed"]["growth_rate_per_sample"] for p in sel],
                           color=col, label="observed: " + c, zorder=3)
        ax.axhline(0.0, color="gray", lw=0.5)
        ax.set_ylabel("envelope growth rate per sample")
        ax.set_yscale("symlog", linthresh=1e-5)
        for b in bounds:
            if b["predicted"] is not None:
                ax.axvline(b["predicted"], color="k", ls="--", lw=1)
            if b.get("observed") is not None:
                ax.axvline(b["observed"], color="tab:blue", ls=":", lw=1.5)
        ax.set_xlabel(k0)
    else:
        k1 = axes[1]["key"]
        for c, col in COLORS.items():
            sel = [p for p in points if cls(p) == c]
            if sel:
                ax.scatter([p["values"][k0] for p in sel], [p["values"][k1] for p in sel], color=col, s=30,
                           marker="s", label=("observed: " if "observed" in sel[0] else "predicted: ") + c)
        key = bounds[0]["key"] if bounds else k0
        other = k1 if key == k0 else k0
        branches = sorted({b.get("branch", 0) for b in bounds})
        for n, br in enumerate(branches):
            pts = sorted(((b["predicted"], b["fixed"][other]) for b in bounds
                          if b["predicted"] is not None and b.get("branch", 0) == br), key=lambda t: t[1])
            label = "predicted boundary" if n == 0 else None
            if pts and key == k0:
                ax.plot([x for x, _ in pts], [y for _, y in pts], "k.-", lw=1.5, label=label)
            elif pts:
                ax.plot([y for _, y in pts], [x for x, _ in pts], "k.-", lw=1.5, label=label)
        obs = [(b["observed"], b["fixed"][other]) for b in bounds if b.get("observed") is not None]
        if obs:
            if key == k0:
                ax.scatter([x for x, _ in obs], [y for _, y in obs], marker="x", color="tab:blue", label="observed boundary")
            else:
                ax.scatter([y for _, y in obs], [x for x, _ in obs], marker="x", color="tab:blue", label="observed boundary")
        ax.set_xlabel(k0)
        ax.set_ylabel(k1)
        if axes[1]["log"]:
            ax.set_yscale("log")
    if axes[0]["log"]:
        ax.set_xscale("log")
    ax.set_title("doblab sweep: observed classes, predicted boundary (analysis)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "sweep_map.png"), dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
