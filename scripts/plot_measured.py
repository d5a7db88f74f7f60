#!/usr/bin/python3
"""Plot for `doblab analyze CONFIG --measured RUN_DIR --export DIR`: measured sensitivities at the
multisine's tones (markers) over the predicted curves (lines), with the predicted and measured
peaks marked (the waterbed of Eq. 8).

usage: /usr/bin/python3 scripts/plot_measured.py DIR

Reads DIR/measured_sensitivity.csv and DIR/predicted_sensitivity.csv, writes
DIR/measured_sensitivity.png. Needs Debian's python3-matplotlib.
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


def db(v):
    return 20.0 * math.log10(max(float(v), 1e-300))


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = sys.argv[1]
    meas = read(os.path.join(d, "measured_sensitivity.csv"))
    pred = read(os.path.join(d, "predicted_sensitivity.csv"))
    f_pred = [float(r["frequency_hz"]) for r in pred]
    f_meas = [float(r["frequency_hz"]) for r in meas]
    panels = [
        ("S_i", "|S_i| inner loop (Eq. 7)", "S_i", "S_i_pred", "S_i_meas"),
        ("T_i", "|T_i| inner loop", "T_i", "T_i_pred", "T_i_meas"),
        ("S_o", "|S_o| outer loop, position break (Eq. 15)", "S_o", "S_o_pred", "S_o_meas"),
        ("S_in", "|S| plant-input break", "S_in", "S_in_pred", "S_in_meas"),
    ]
    fig, axes = plt.subplots(2, 2, figsize=(12, 8), sharex=True)
    for ax, (name, title, col, pcol, mcol) in zip(axes.flat, panels):
        curve = [db(r[col]) for r in pred]
        ax.semilogx(f_pred, curve, "-", color="tab:blue", label="predicted (analysis)")
        m = [db(r[mcol]) for r in meas]
        ax.semilogx(f_meas, m, "o", mfc="none", color="tab:red", label="measured (multisine tones)")
        i = max(range(len(curve)), key=lambda k: curve[k])
        ax.plot([f_pred[i]], [curve[i]], "v", color="tab:blue")
        ax.annotate("predicted peak %.3g" % (10 ** (curve[i] / 20)), (f_pred[i], curve[i]),
                    textcoords="offset points", xytext=(-90, 8), fontsize=8, color="tab:blue")
        if m:
            j = max(range(len(m)), key=lambda k: m[k])
            ax.annotate("measured max %.3g" % (10 ** (m[j] / 20)), (f_meas[j], m[j]),
                        textcoords="offset points", xytext=(-90, -14), fontsize=8, color="tab:red")
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_title(title)
        ax.set_ylabel("dB")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="lower right")
    if f_meas:
        for ax in axes.flat:
            ax.set_xlim(min(f_meas) / 3.0, max(f_pred) * 1.15)
    for ax in axes[1]:
        ax.set_xlabel("frequency (Hz); Nyquist at the right end")
    fig.suptitle("measured vs predicted sensitivities (the waterbed: ln|S_i| integrates to 0 over [0, pi])")
    fig.tight_layout()
    out = os.path.join(d, "measured_sensitivity.png")
    fig.savefig(out, dpi=110)
    print("wrote " + out, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
