#!/usr/bin/python3
"""Static figure of recorded runs for `doblab plot` (the dashboard's panels, docs/design.md §9).

usage: /usr/bin/python3 scripts/plot_run.py --out FILE.png|FILE.svg|FILE.pdf [--manifest FILE.json] RUN.json...

Each RUN.json is the replay payload that `doblab plot` writes for one run directory (the same data
as the dashboard's /api/run/I: meta, series, events, stats, prediction). Several runs are overlaid,
one colour per run (one run: one colour per series). Panels:
  position q_ref, q and the linear model's q [rad] · error [rad] · current commanded and applied [A]
  · τ_dis and τ̂ [N·m] · deadline misses, late commands, telemetry lost (cumulative) · watchdog
  state · latency histogram with p50/p99/max [µs] · predicted verdict beside the observation,
  counters by reason.
Events and faults are drawn in lanes under the time axes, one per kind with its count (a fault
window shaded from fault_start to fault_end and named by its fault, an instant named beside its
point), and as vertical markers on every time axis the kinds with at most 20 events (as the page
marks by default: a storm stays in its lane). --manifest writes what was drawn (for each axis:
title, labels, series with their point counts, markers; the lanes and spans) so tests check data,
not pixels.
"""
import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.gridspec import GridSpec  # noqa: E402

COLORS = ["#175cd3", "#c4320a", "#067647", "#6941c6", "#b54708", "#0e7090"]
# One run: each series of a panel its own colour (q_ref, q and the prediction told apart at a
# glance); several runs: one colour per run, the series by line style.
SERIES_COLORS = ["#344054", "#175cd3", "#c4320a", "#067647"]
PREDICTION_COLOR = "#e04f16"
EVENT_COLORS = {"fault_injected": "#b42318", "fault_start": "#b42318", "fault_end": "#f97066",
                "watchdog_trip": "#dc6803", "watchdog_recover": "#12b76a", "error": "#7a271a", "rejected": "#c11574"}
HIDDEN_EVENTS = ("mode", "end")  # the edges of the time axis
MARKER_MAX = 20  # a kind with more events is drawn in its lane only


def lane_of(e):
    return "fault window" if e.get("kind") in ("fault_start", "fault_end") else e.get("kind")


def lane_counts(runs):
    counts = {}
    for run in runs:
        for e in run.get("events", []):
            if e.get("kind") in HIDDEN_EVENTS:
                continue
            counts[lane_of(e)] = counts.get(lane_of(e), 0) + (0 if e.get("kind") == "fault_end" else 1)
    return counts


def values(series, name):
    return [float("nan") if v is None else v for v in series.get(name, [])]


def run_label(run, n_runs):
    m = run["meta"]
    if n_runs == 1:
        return ""
    return " [%s%s]" % (m.get("name", "run"), " · " + m["command"] if m.get("command") else "")


class Manifest:
    def __init__(self):
        self.axes = []

    def axis(self, name, ax):
        entry = {"name": name, "title": ax.get_title(), "xlabel": ax.get_xlabel(), "ylabel": ax.get_ylabel(),
                 "series": [], "markers": 0}
        self.axes.append(entry)
        return entry


def plot_time(ax, entry, run, color, n_runs, columns, t=None, linestyles=None):
    s = run["series"]
    t = t if t is not None else s.get("t", [])
    for j, (col, label) in enumerate(columns):
        ys = col(s) if callable(col) else values(s, col)
        ls = (linestyles or ["-", "--", ":", "-."])[j % 4]
        c = SERIES_COLORS[j % len(SERIES_COLORS)] if n_runs == 1 and len(columns) > 1 else color
        ax.plot(t, ys, ls, color=c, lw=1.2 if j == 0 else 1.0, alpha=1.0 if j == 0 else 0.85,
                label=label + run_label(run, n_runs))
        entry["series"].append({"label": label + run_label(run, n_runs), "points": len(ys), "color": c})


def markers(ax, entry, runs, top, counts):
    for run in runs:
        for e in run.get("events", []):
            if e.get("kind") in HIDDEN_EVENTS or counts.get(lane_of(e), 0) > MARKER_MAX:
                continue
            c = EVENT_COLORS.get(e.get("kind"), "#475467")
            ax.axvline(e["t"], color=c, lw=1.0, ls=(0, (4, 3)), alpha=0.9)
            entry["markers"] += 1
            if top:
                ax.text(e["t"], 1.02, "%s (%s)" % (e.get("kind"), e.get("source", "")), transform=ax.get_xaxis_transform(),
                        rotation=30, va="bottom", ha="left", fontsize=6.5, color=c)


def detail_of(e):
    d = e.get("detail")
    return d if isinstance(d, dict) else {}


def fault_spans(run):
    """fault_start ... fault_end of the same fault index (an open one to the run's last sample)."""
    t = run["series"].get("t", [])
    t_end = t[-1] if t else 0.0
    open_, spans = {}, []
    for e in run.get("events", []):
        d = detail_of(e)
        if e.get("kind") == "fault_start":
            open_[d.get("fault")] = (e["t"], d.get("kind", "fault"))
        elif e.get("kind") == "fault_end" and d.get("fault") in open_:
            t0, kind = open_.pop(d.get("fault"))
            spans.append((t0, e["t"], kind))
    spans.extend((t0, t_end, kind) for t0, kind in open_.values())
    return spans


def lanes(ax, entry, runs, counts):
    names = list(counts)
    entry["lanes"] = [{"lane": l, "count": counts[l]} for l in names]
    entry["spans"] = 0
    for i, lane in enumerate(names):
        for r, run in enumerate(runs):
            c = COLORS[r % len(COLORS)]
            if lane == "fault window":
                for t0, t1, kind in fault_spans(run):
                    ax.barh(i, t1 - t0, left=t0, height=0.5, color=c, alpha=0.3)
                    ax.text(t0, i, " " + kind, va="center", fontsize=7)
                    entry["spans"] += 1
                continue
            ts = [e["t"] for e in run.get("events", []) if lane_of(e) == lane]
            ax.plot(ts, [i] * len(ts), "o", ms=4, color=EVENT_COLORS.get(lane, c))
            named = [e for e in run.get("events", []) if lane_of(e) == lane and
                     isinstance(detail_of(e).get("kind", detail_of(e).get("action")), str)]
            for e in named[:MARKER_MAX]:  # a storm is not labelled point by point
                d = detail_of(e)
                ax.text(e["t"], i + 0.18, " " + d.get("kind", d.get("action")), fontsize=6.5)
    ax.set_yticks(range(len(names)))
    ax.set_yticklabels(["%s (%d)" % (l, counts[l]) for l in names], fontsize=7.5)
    ax.set_ylim(-0.6, max(0.6, len(names) - 0.4))


def fmt(v, d=4):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    if isinstance(v, (int, float)):
        return ("%." + str(d) + "g") % v
    return str(v)


def text_panel(ax, runs):
    ax.axis("off")
    lines = []
    for i, run in enumerate(runs):
        m, p, st, s = run["meta"], run.get("prediction", {}), run.get("stats", {}), run["meta"].get("summary", {})
        lines.append(("%s  (%s, %s)" % (m.get("name", "run"), m.get("command", "?"), m.get("dir", "")), COLORS[i % 6], True))
        lines.append(("mode %s · T_s = %s s · x = αgT_s = %s · α = %s · g_DOb = %s rad/s%s" % (
            m.get("mode", "?"), fmt(m.get("sample_time")), fmt(m.get("x")), fmt(m.get("alpha")), fmt(m.get("g_dob")),
            " · run id " + str(m["run_id"]) if m.get("run_id") is not None else ""), "k", False))
        if "error" in p:
            lines.append(("predicted: " + p["error"], "#b42318", False))
        elif p:
            dom = p.get("dominant", {})
            lines.append(("predicted: %s · max|p| = %.8g · ln max|p| = %.4g /sample · ζ = %s, ω_n = %s rad/s" % (
                p.get("verdict"), p.get("max_pole_modulus", float("nan")), p.get("ln_max_pole", float("nan")),
                fmt(dom.get("zeta")), fmt(dom.get("wn"))), "#067647" if p.get("stable") else "#b42318", False))
        obs = []
        if "rms_error" in s:
            step = ("overshoot, settling " + s["step_metrics_withheld"]) if s.get("step_metrics_withheld") else \
                "overshoot %s %% · settling %s s" % (fmt(s.get("overshoot_pct")), fmt(s.get("settling_time_2pct")))
            obs.append("rms error %s rad · max|q| %s rad · %s%s" % (
                fmt(s.get("rms_error")), fmt(s.get("max_abs_q")), step, " · DIVERGED" if s.get("diverged") else ""))
        og = s.get("observed") if isinstance(s.get("observed"), dict) else {}
        if og.get("growth_rate_per_sample") is not None:
            # the run's class is the worst of its signals' (docs/analysis.md)
            obs.append("observed %s (in %s), envelope growth %s /sample vs predicted ln max|p| %s%s" % (
                og.get("classification", ""), og.get("signal") or "error", fmt(og["growth_rate_per_sample"]),
                fmt(p.get("ln_max_pole")), (" · forced by " + og["forced_by"]) if og.get("forced_by") else ""))
        if st.get("count"):
            obs.append("latency p50 %s µs · p99 %s µs · max %s µs" % (fmt(st["p50"]), fmt(st["p99"]), fmt(st["max"])))
        obs.append("deadline misses %s · telemetry lost %s" % (st.get("deadline_misses", 0), st.get("lost", 0)))
        rej = []
        for node, c in (st.get("counters") or {}).items():
            if isinstance(c, dict):
                for reason, v in (c.get("rejected_by_reason") or {}).items():
                    rej.append("%s %s=%s" % (node, reason, v))
                if "watchdog_trips" in c:
                    rej.append("%s watchdog trips=%s" % (node, c["watchdog_trips"]))
        if rej:
            obs.append("rejected by reason: " + ", ".join(rej))
        for o in obs:
            lines.append(("observed: " + o, "k", False))
        lines.append(("", "k", False))
    y = 1.0
    for text, color, bold in lines:
        ax.text(0.0, y, text, transform=ax.transAxes, fontsize=6.5, color=color, va="top",
                fontweight="bold" if bold else "normal", wrap=True)
        y -= 0.07


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--manifest")
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args()
    runs = []
    for path in a.runs:
        with open(path) as f:
            runs.append(json.load(f))
    n = len(runs)

    counts = lane_counts(runs)
    fig = plt.figure(figsize=(15, 20 + 0.25 * len(counts)))
    gs = GridSpec(8, 2, figure=fig, height_ratios=[1.2, 1, 1, 1, 1, 0.55, 0.3 + 0.12 * max(1, len(counts)), 1.1],
                  hspace=0.55, wspace=0.18, top=0.955, bottom=0.04)
    panels = [
        ("position", "position q_ref, q and the linear model's prediction", "position [rad]"),
        ("error", "error e = q_ref − q", "error [rad]"),
        ("current", "current: commanded I[k] (solid) and applied (dashed)", "current [A]"),
        ("disturbance", "disturbance τ_dis (solid) and estimate τ̂ (dashed)", "torque [N·m]"),
        ("counters", "deadline misses, late commands, telemetry lost (cumulative)", "samples"),
        ("watchdog", "watchdog state (1 = plant held in its safe state)", "state"),
    ]
    man = Manifest()
    axes = {}
    first = None
    for row, (name, title, ylabel) in enumerate(panels):
        ax = fig.add_subplot(gs[row, :], sharex=first)
        first = first or ax
        ax.set_title(title, fontsize=10, loc="left")
        ax.set_ylabel(ylabel)
        ax.set_xlabel("t [s]")
        ax.grid(True, alpha=0.3)
        axes[name] = (ax, man.axis(name, ax))

    def err(s):
        return [r - q if r is not None and q is not None else float("nan") for r, q in zip(s.get("q_ref", []), s.get("q", []))]

    for i, run in enumerate(runs):
        c = COLORS[i % len(COLORS)]
        ax, e = axes["position"]
        plot_time(ax, e, run, c, n, [("q_ref", "q_ref [rad]"), ("q", "q [rad]")], linestyles=["--", "-"])
        resp = (run.get("prediction") or {}).get("response")
        if resp:
            ys = [float("nan") if v is None else v for v in resp["q"]]
            ax.plot(resp["t"], ys, ":", color=PREDICTION_COLOR if n == 1 else c, lw=2.0, alpha=0.8,
                    label="q linear model [rad]" + run_label(run, n))
            e["series"].append({"label": "q linear model [rad]" + run_label(run, n), "points": len(ys),
                                "color": PREDICTION_COLOR if n == 1 else c})
        plot_time(*axes["error"], run, c, n, [(err, "e [rad]")])
        plot_time(*axes["current"], run, c, n, [("current", "I commanded [A]"), ("current_applied", "I applied [A]")])
        plot_time(*axes["disturbance"], run, c, n, [("tau_dis", "τ_dis [N·m]"), ("tau_hat", "τ̂ [N·m]")])
        plot_time(*axes["counters"], run, c, n, [("misses", "deadline misses"), ("late", "late commands"),
                                                  ("lost", "telemetry lost")])
        ax, e = axes["watchdog"]
        s = run["series"]
        ws = values(s, "watchdog")
        ax.step(s.get("t", []), ws, where="post", color=c, lw=1.2, label="watchdog safe state" + run_label(run, n))
        e["series"].append({"label": "watchdog safe state" + run_label(run, n), "points": len(ws)})
    axes["watchdog"][0].set_ylim(-0.1, 1.2)
    for k, (name, _, _) in enumerate(panels):
        ax, e = axes[name]
        markers(ax, e, runs, top=(k == 0), counts=counts)  # labelled once, on the top axis
        ax.legend(fontsize=8, loc="best", ncol=2)
    lx = fig.add_subplot(gs[6, :], sharex=first)
    lx.set_title("events in lanes, one per kind (fault windows shaded; markers above: kinds with at most %d)" % MARKER_MAX,
                 fontsize=10, loc="left")
    lx.set_xlabel("t [s]")
    lx.grid(True, axis="x", alpha=0.3)
    lanes(lx, man.axis("lanes", lx), runs, counts)

    # Latency histogram, p50/p99/max lines.
    ax = fig.add_subplot(gs[7, 0])
    ax.set_title("command latency (state → command at the plant)", fontsize=10, loc="left")
    ax.set_xlabel("latency [µs] (log)")
    ax.set_ylabel("samples")
    ax.set_xscale("log")
    ax.grid(True, alpha=0.3, which="both")
    e = man.axis("latency", ax)
    for i, run in enumerate(runs):
        st = run.get("stats") or {}
        edges, counts = st.get("edges_us"), st.get("counts")
        if not edges or not st.get("count"):
            continue
        c = COLORS[i % len(COLORS)]
        lo = edges[:-1]
        widths = [b - a for a, b in zip(edges[:-1], edges[1:])]
        ax.bar(lo, counts[1:len(edges)], width=widths, align="edge", color=c, alpha=0.45, edgecolor=c,
               label="samples" + run_label(run, n))
        e["series"].append({"label": "samples" + run_label(run, n), "points": len(lo), "count": st["count"]})
        for q, ls in (("p50", "-"), ("p99", "--"), ("max", ":")):
            ax.axvline(st[q], color=c, ls=ls, lw=1.2, label="%s %.4g µs%s" % (q, st[q], run_label(run, n)))
    if e["series"]:
        ax.legend(fontsize=6.5)
    else:
        ax.text(0.5, 0.5, "no latency (simulate runs have none)", transform=ax.transAxes, ha="center")
    ax.set_title(ax.get_title(), fontsize=10, loc="left")

    tx = fig.add_subplot(gs[7, 1])
    text_panel(tx, runs)
    man.axis("summary", tx)

    fig.suptitle("doblab: " + ", ".join("%s (%s)" % (r["meta"].get("name", "run"), r["meta"].get("command", "?")) for r in runs),
                 fontsize=12, y=0.985)
    fig.savefig(a.out, dpi=110, bbox_inches="tight")
    plt.close(fig)
    if a.manifest:
        with open(a.manifest, "w") as f:
            json.dump({"file": os.path.abspath(a.out), "runs": [r["meta"].get("name") for r in runs], "axes": man.axes}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
