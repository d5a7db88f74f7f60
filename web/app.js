// doblab dashboard front end: one page for live runs (Server-Sent Events from /api/live) and
// replayed run directories (/api/run/I, several overlaid). Plots with uPlot (bundled, no CDN).
// Every time axis is t [s] of the run. Events are drawn in lanes, one per kind, under the plots
// (fault windows as shaded spans naming the fault); as markers on the plots only the kinds ticked
// above the lanes (by default those with at most 20 events: a storm stays in its lane).
// window.__doblab exposes what is drawn (per panel point counts, the plotted series, markers) to
// the browser tests.
"use strict";

(function () {
  const COLORS = ["#175cd3", "#c4320a", "#067647", "#6941c6", "#b54708", "#0e7090"];
  const EVENT_COLORS = {
    fault_injected: "#b42318", fault_start: "#b42318", fault_end: "#f97066", watchdog_trip: "#dc6803",
    watchdog_recover: "#12b76a", error: "#7a271a", rejected: "#c11574", mode: "#98a2b3", end: "#667085",
  };
  // the run start and end are the edges of the time axis anyway
  const IN_LANES = (e) => e.kind !== "mode" && e.kind !== "end";
  // fault_start and fault_end are the edges of one span in the "fault window" lane
  const laneOf = (e) => (e.kind === "fault_start" || e.kind === "fault_end" ? "fault window" : e.kind);
  // A kind is drawn as markers when ticked, or by default when it has at most 20 events.
  const kMarkerDefaultMax = 20;
  const markerOn = (l) => (state.markerChoice.has(l) ? state.markerChoice.get(l) : (state.laneCounts.get(l) || 0) <= kMarkerDefaultMax);
  const SHOW_MARKER = (e) => IN_LANES(e) && markerOn(laneOf(e));

  const state = {
    mode: null, runs: [], charts: {}, ended: false, dirty: false, userZoom: null,
    laneCounts: new Map(), markerChoice: new Map(),
    test: { ready: false, errors: [], panels: {}, series: [], markers: 0, samplesMessages: 0, stats: 0, sessions: [] },
  };
  window.__doblab = state.test;
  // For the tests: each time panel's x range.
  state.test.xRanges = () => Object.fromEntries(Object.keys(PANELS).filter((n) => state.charts[n])
    .map((n) => [n, [state.charts[n].scales.x.min, state.charts[n].scales.x.max]]));

  const $ = (id) => document.getElementById(id);
  const fmt = (v, d = 4) => (v === null || v === undefined || Number.isNaN(v)) ? "—"
    : (typeof v === "number" ? (Math.abs(v) >= 1e5 || (Math.abs(v) < 1e-3 && v !== 0) ? v.toExponential(3) : +v.toPrecision(d)) : String(v));
  const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c]));
  // The observed class of a run: the worst of its signals' (docs/design.md §6), never "did not diverge".
  const observedClass = (s) => {
    if (s.diverged) return `<span class="verdict-unstable">diverged at t = ${fmt(s.t_diverge)} s</span>`;
    const c = s.observed && s.observed.classification;
    if (!c) return s.diverged === false ? "not diverged (class not yet observed)" : "";
    return c === "growing" ? `<span class="verdict-unstable">growing</span>` : esc(c);
  };
  const signalClasses = (s) => {
    const sig = s.observed && s.observed.signals;
    if (!sig) return "";
    return Object.entries(sig).map(([k, g]) => `${esc(k)} ${esc(g.classification)} ${fmt(g.growth_rate_per_sample)}`).join(" · ") +
      (s.observed.forced_by ? `<br><i>forced by ${esc(s.observed.forced_by)}: the envelopes include the forced response</i>` : "");
  };

  // ---------------- runs ----------------
  const COLS = ["k", "t", "q_ref", "q", "current", "current_applied", "tau_dis", "tau_hat", "latency_us",
                "misses", "late", "watchdog", "lost", "overruns", "ctrl_missed"];
  function newRun(i) {
    const cols = {};
    COLS.forEach((c) => (cols[c] = []));
    return { index: i, color: COLORS[i % COLORS.length], meta: {}, prediction: null, stats: null, events: [], cols };
  }
  // A planar_2r arm's live page also gets both joints' q per sample (the drawing), when sent.
  const ARM_COLS = ["arm_q1", "arm_q2"];
  function appendSeries(run, s) {
    for (const c of COLS) {
      const src = s[c] || [];
      const dst = run.cols[c];
      for (let i = 0; i < src.length; i++) dst.push(src[i]);
    }
    const n = (s.k || []).length;
    for (const c of ARM_COLS) {
      const dst = run.cols[c] || (run.cols[c] = []);
      for (let i = 0; i < n; i++) dst.push(s[c] ? s[c][i] : null);
    }
  }
  // Live: the arm's poses are the samples' (every point of the stream, decimated as it is).
  function liveArm(run) {
    const links = run.meta.arm_links;
    if (!links || !run.cols.arm_q1 || !run.cols.arm_q1.some((v) => v !== null)) return null;
    return { links, t: run.cols.t, q1: run.cols.arm_q1, q2: run.cols.arm_q2, note: "live: the poses of the streamed samples" };
  }
  const label = (run) => (state.runs.length > 1 ? ` [${run.meta.name || "run " + run.index}${run.meta.command ? " · " + run.meta.command : ""}]` : "");

  // ---------------- panels ----------------
  // Each panel: unit (y axis label) and, per run, its series: [column or fn, name, dashed].
  const err = (c, i) => (c.q_ref[i] == null || c.q[i] == null ? null : c.q_ref[i] - c.q[i]);
  const PANELS = {
    position: { unit: "position [rad]", series: [["q_ref", "q_ref [rad]", true], ["q", "q [rad]", false]], prediction: true },
    error: { unit: "error [rad]", series: [[err, "e [rad]", false]] },
    current: { unit: "current [A]", series: [["current", "I commanded [A]", false], ["current_applied", "I applied [A]", true]] },
    disturbance: { unit: "torque [N·m]", series: [["tau_dis", "τ_dis [N·m]", false], ["tau_hat", "τ̂ [N·m]", true]] },
    counters: { unit: "samples", series: [["misses", "deadline misses", false], ["late", "late commands", true],
                                          ["lost", "telemetry lost", false], ["overruns", "controller overruns", true]] },
    watchdog: { unit: "state", series: [["watchdog", "watchdog safe state", false]], step: true, height: 140,
                range: [-0.05, 1.15] },
  };

  function markerPlugin() {
    return {
      hooks: {
        draw: [(u) => {
          const ctx = u.ctx;
          const { top, height } = u.bbox;
          ctx.save();
          let n = 0, lastLabel = -Infinity;
          for (const run of state.runs) {
            for (const e of run.events) {
              if (!SHOW_MARKER(e)) continue;
              const x = u.valToPos(e.t, "x", true);
              if (x < u.bbox.left || x > u.bbox.left + u.bbox.width) continue;
              ctx.strokeStyle = EVENT_COLORS[e.kind] || "#475467";
              ctx.lineWidth = 1.5 * devicePixelRatio;
              ctx.setLineDash([4 * devicePixelRatio, 3 * devicePixelRatio]);
              ctx.beginPath();
              ctx.moveTo(x, top);
              ctx.lineTo(x, top + height);
              ctx.stroke();
              ctx.setLineDash([]);
              n++;
              if (x - lastLabel < 120 * devicePixelRatio) continue;  // labels do not pile up; the line is drawn
              lastLabel = x;
              ctx.fillStyle = ctx.strokeStyle;
              ctx.font = `${10 * devicePixelRatio}px system-ui, sans-serif`;
              ctx.fillText(e.kind + (e.source ? ` (${e.source})` : ""), x + 3 * devicePixelRatio, top + 11 * devicePixelRatio);
            }
          }
          ctx.restore();
          u.__markers = n;
          state.test.markers = Object.values(state.charts).reduce((a, ch) => a + (ch.__markers || 0), 0);
        }],
      },
    };
  }

  function chartWidth(el) { return Math.max(300, el.clientWidth - 4); }

  // One x range for every time panel: the user's zoom (drag to select, double-click to reset) or
  // the union of every panel's data. Live updates keep a zoom the user made.
  function fullXRange() {
    let lo = Infinity, hi = -Infinity;
    for (const name of Object.keys(PANELS)) {
      const u = state.charts[name];
      const xs = u && u.data[0];
      if (!xs || !xs.length) continue;
      lo = Math.min(lo, xs[0]);
      hi = Math.max(hi, xs[xs.length - 1]);
    }
    return lo < hi ? { min: lo, max: hi } : null;
  }
  function applyX() {
    const r = state.userZoom || fullXRange();
    if (!r) return;
    for (const name of [...Object.keys(PANELS), "lanes"]) if (state.charts[name]) state.charts[name].setScale("x", r);
  }
  function onSelect(u) {
    if (u.select.width < 3) return;
    const min = u.posToVal(u.select.left, "x"), max = u.posToVal(u.select.left + u.select.width, "x");
    u.setSelect({ left: 0, top: 0, width: 0, height: 0 }, false);
    state.userZoom = { min, max };
    applyX();
  }

  function chartSpec(name) {
    const p = PANELS[name];
    const series = [{ label: "t [s]", value: (u, v) => (v == null ? "—" : v.toFixed(4)) }];
    const tables = [];
    for (const run of state.runs) {
      const c = run.cols;
      const table = [c.t];
      p.series.forEach(([col, nm, dashed], j) => {
        const ys = typeof col === "function" ? c.t.map((_, i) => col(c, i)) : c[col];
        table.push(ys);
        const shade = j === 0 ? run.color : shadeColor(run.color, j);
        series.push({ label: nm + label(run), stroke: shade, width: 1.5, dash: dashed ? [6, 4] : undefined,
                      paths: p.step ? uPlot.paths.stepped({ align: 1 }) : undefined, spanGaps: false,
                      value: (u, v) => fmt(v) });
      });
      tables.push(table);
      if (p.prediction && run.prediction && run.prediction.response) {
        const r = run.prediction.response;
        tables.push([r.t, r.q]);
        series.push({ label: "q linear model [rad]" + label(run), stroke: run.color, width: 2, dash: [2, 3],
                      alpha: 0.6, value: (u, v) => fmt(v) });
      }
    }
    return { series, data: tables.length === 1 ? tables[0] : uPlot.join(tables) };
  }

  function buildChart(name) {
    const p = PANELS[name];
    const el = $("panel-" + name).querySelector(".chart");
    const { series, data } = chartSpec(name);
    const old = state.charts[name];
    if (old && old.series.length === series.length) {
      old.setData(data, true);  // same series: update in place (applyX restores the x range)
    } else {
      const opts = {
        width: chartWidth(el), height: p.height || 220,
        scales: { x: { time: false }, y: p.range ? { range: p.range } : {} },
        axes: [{ label: "t [s]" }, { label: p.unit, size: 70 }],
        series, legend: { live: true },
        cursor: { sync: { key: "doblab-t" }, drag: { x: true, y: false, setScale: false } },
        hooks: { setSelect: [onSelect], setCursor: [onCursor] },
        plugins: [markerPlugin()],
      };
      if (old) old.destroy();
      el.innerHTML = "";
      const u = new uPlot(opts, data, el);
      u.over.addEventListener("dblclick", () => { state.userZoom = null; applyX(); });
      state.charts[name] = u;
    }
    state.test.panels[name] = { points: data[0].length, series: series.length - 1 };
  }

  // ---------------- event lanes ----------------
  // Lanes in order of first appearance; per lane its count over every run.
  function laneCounts() {
    const counts = new Map();
    for (const run of state.runs) {
      for (const e of run.events) {
        if (!IN_LANES(e)) continue;
        const l = laneOf(e);
        counts.set(l, (counts.get(l) || 0) + (e.kind === "fault_end" ? 0 : 1));
      }
    }
    return counts;
  }
  // A run's fault windows: fault_start … fault_end of the same fault index (an open one to the
  // run's last sample), named by the fault's kind.
  function faultSpans(run) {
    const open = new Map(), spans = [];
    const tEnd = run.cols.t.length ? run.cols.t[run.cols.t.length - 1] : 0;
    for (const e of run.events) {
      const d = typeof e.detail === "object" && e.detail !== null ? e.detail : {};
      if (e.kind === "fault_start") open.set(d.fault, { t0: e.t, kind: d.kind || "fault" });
      if (e.kind === "fault_end" && open.has(d.fault)) {
        spans.push({ ...open.get(d.fault), t1: e.t });
        open.delete(d.fault);
      }
    }
    for (const s of open.values()) spans.push({ ...s, t1: tEnd });
    return spans;
  }
  function lanesPlugin(lanes, counts) {
    return {
      hooks: {
        draw: [(u) => {
          const ctx = u.ctx, dpr = devicePixelRatio, { left, top, width } = u.bbox;
          ctx.save();
          ctx.font = `${10 * dpr}px system-ui, sans-serif`;
          ctx.textAlign = "left";
          let spans = 0;
          lanes.forEach((l, i) => {
            const y = u.valToPos(i, "y", true);
            ctx.fillStyle = "#475467";
            ctx.textBaseline = "bottom";
            ctx.fillText(`${l} (${counts.get(l) || 0})`, left + 4 * dpr, y - 6 * dpr);
            ctx.textBaseline = "middle";
            if (l !== "fault window") return nameInstants(u, l, y);
            for (const run of state.runs) {
              for (const s of faultSpans(run)) {
                const x0 = Math.max(left, u.valToPos(s.t0, "x", true)), x1 = Math.min(left + width, u.valToPos(s.t1, "x", true));
                if (x1 < left || x0 > left + width) continue;
                ctx.fillStyle = run.color + "44";
                ctx.fillRect(x0, y - 5 * dpr, Math.max(2 * dpr, x1 - x0), 10 * dpr);
                ctx.fillStyle = "#101828";
                if (x1 - x0 > 40 * dpr) ctx.fillText(s.kind, x0 + 3 * dpr, y);
                spans++;
              }
            }
          });
          ctx.restore();
          state.test.spans = spans;
        }],
      },
    };
  }
  // An instant's fault (its detail's kind, or the launcher's action and node) beside its point,
  // labels at least 90 px apart.
  function nameInstants(u, lane, y) {
    const ctx = u.ctx, dpr = devicePixelRatio, { left, width } = u.bbox;
    let last = -Infinity;
    ctx.fillStyle = "#101828";
    for (const run of state.runs) {
      for (const e of run.events) {
        if (!IN_LANES(e) || laneOf(e) !== lane) continue;
        const d = typeof e.detail === "object" && e.detail !== null ? e.detail : {};
        const name = typeof d.kind === "string" ? d.kind : typeof d.action === "string" ? `${d.action} ${d.node || ""}` : "";
        const x = u.valToPos(e.t, "x", true);
        if (!name || x < left || x > left + width || x - last < 90 * dpr) continue;
        last = x;
        ctx.fillText(name, x + 6 * dpr, y);
      }
    }
  }

  // The kinds drawn as markers on the plots, ticked here (markerOn).
  function laneFilter(counts) {
    const box = $("lane-filter");
    box.innerHTML = counts.size ? "markers on the plots: " + [...counts].map(([l, n]) =>
      `<label><input type="checkbox" data-lane="${esc(l)}"${markerOn(l) ? " checked" : ""}> ${esc(l)} (${n})</label>`).join(" ")
      : "no events";
    box.querySelectorAll("input").forEach((cb) => cb.addEventListener("change", () => {
      state.markerChoice.set(cb.dataset.lane, cb.checked);
      for (const name of Object.keys(PANELS)) if (state.charts[name]) state.charts[name].redraw(false);
      state.test.events = state.runs.reduce((a, r) => a + r.events.filter(SHOW_MARKER).length, 0);
    }));
  }
  function buildLanes() {
    const counts = laneCounts(), lanes = [...counts.keys()];
    state.laneCounts = counts;
    laneFilter(counts);
    const el = $("panel-lanes").querySelector(".chart");
    const times = [...new Set(state.runs.flatMap((r) => r.events.filter(IN_LANES).map((e) => e.t)))].sort((a, b) => a - b);
    const data = [times];
    const series = [{ label: "t [s]", value: (u, v) => (v == null ? "—" : v.toFixed(4)) }];
    lanes.forEach((l, i) => {
      const at = new Set(state.runs.flatMap((r) => r.events.filter((e) => IN_LANES(e) && laneOf(e) === l).map((e) => e.t)));
      data.push(times.map((t) => (at.has(t) ? i : null)));
      const color = EVENT_COLORS[l] || (l === "fault window" ? EVENT_COLORS.fault_start : "#475467");
      series.push({ label: l, stroke: color, paths: () => null, points: { show: true, size: 8, fill: color, width: 0 } });
    });
    if (state.charts.lanes) state.charts.lanes.destroy();
    el.innerHTML = "";
    state.charts.lanes = new uPlot({
      width: chartWidth(el), height: 34 * Math.max(1, lanes.length) + 50,
      scales: { x: { time: false }, y: { range: [-0.5, Math.max(0.5, lanes.length - 0.5)] } },
      axes: [{ size: 30 }, { size: 70, values: (u, splits) => splits.map(() => ""), splits: () => lanes.map((_, i) => i) }],
      series, legend: { show: false },
      cursor: { sync: { key: "doblab-t" }, drag: { x: true, y: false, setScale: false }, points: { show: false } },
      hooks: { setSelect: [onSelect] },
      plugins: [lanesPlugin(lanes, counts)],
    }, data, el);
    state.charts.lanes.over.addEventListener("dblclick", () => { state.userZoom = null; applyX(); });
    state.test.lanes = lanes.map((l) => ({ lane: l, count: counts.get(l) }));
  }

  // ---------------- the arm (a planar_2r run, docs/design.md §12) ----------------
  // The two links drawn at the time under the cursor (else the last pose), with the tip's path;
  // y up (gravity along −y). The poses are every n-th sample (arm.every): a drawing, not a signal.
  function armPose(arm, t) {
    let lo = 0, hi = arm.t.length - 1;
    if (t !== null && t !== undefined) {
      while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (arm.t[mid] <= t) lo = mid; else hi = mid - 1; }
    } else lo = hi;
    const q1 = arm.q1[lo], q2 = arm.q2[lo], [l1, l2] = arm.links;
    if (q1 === null || q2 === null || q1 === undefined || q2 === undefined) return null;
    const elbow = [l1 * Math.cos(q1), l1 * Math.sin(q1)];
    return { t: arm.t[lo], q1, q2, elbow, tip: [elbow[0] + l2 * Math.cos(q1 + q2), elbow[1] + l2 * Math.sin(q1 + q2)] };
  }
  function drawArm(t) {
    const run = state.runs.find((r) => r.arm);
    if (!run) return;
    const arm = run.arm, cv = $("arm"), g = cv.getContext("2d");
    const w = cv.width, h = cv.height, reach = arm.links[0] + arm.links[1];
    const sc = (Math.min(w, h) / 2 - 12) / reach, X = (x) => w / 2 + x * sc, Y = (y) => h / 2 - y * sc;
    g.clearRect(0, 0, w, h);
    g.strokeStyle = "#d0d5dd"; g.beginPath(); g.arc(w / 2, h / 2, reach * sc, 0, 2 * Math.PI); g.stroke();
    g.strokeStyle = "#98a2b3"; g.beginPath();
    arm.t.forEach((_, i) => {
      const p = armPose(arm, arm.t[i]);
      if (p) (i === 0 ? g.moveTo(X(p.tip[0]), Y(p.tip[1])) : g.lineTo(X(p.tip[0]), Y(p.tip[1])));
    });
    g.stroke();
    const p = armPose(arm, t);
    if (!p) return;
    g.strokeStyle = run.color; g.lineWidth = 4; g.beginPath();
    g.moveTo(X(0), Y(0)); g.lineTo(X(p.elbow[0]), Y(p.elbow[1])); g.lineTo(X(p.tip[0]), Y(p.tip[1])); g.stroke();
    g.lineWidth = 1; g.fillStyle = "#101828";
    for (const [x, y] of [[0, 0], p.elbow, p.tip]) { g.beginPath(); g.arc(X(x), Y(y), 4, 0, 2 * Math.PI); g.fill(); }
    $("arm-info").textContent = `t = ${fmt(p.t)} s · q1 = ${fmt(p.q1)} rad · q2 = ${fmt(p.q2)} rad · tip (${fmt(p.tip[0])}, ${fmt(p.tip[1])}) m · ${arm.note}`;
    state.test.arm = { frames: arm.t.length, t: p.t, q1: p.q1, q2: p.q2, elbow: p.elbow, tip: p.tip };
  }
  function onCursor(u) {
    const i = u.cursor.idx;
    if (i !== null && i !== undefined && state.runs.some((r) => r.arm)) drawArm(u.data[0][i]);
  }

  function shadeColor(hex, j) {
    // a lighter/darker variant of the run's colour for its 2nd, 3rd… series
    const n = parseInt(hex.slice(1), 16);
    const f = [1, 0.55, 1.35, 0.8][j % 4];
    const ch = (s) => Math.max(0, Math.min(255, Math.round(((n >> s) & 255) * f + (f > 1 ? 40 : 0))));
    return `rgb(${ch(16)},${ch(8)},${ch(0)})`;
  }

  // Why a run has no latency histogram: simulate has no network; a robot's record has no timing.csv,
  // its joint's percentiles are in summary.json (docs/design.md §12).
  function noLatency(run) {
    const m = run.meta, l = m.summary && m.summary.timing && m.summary.timing.command_latency_us;
    if (l && l.count) return `p50 ${fmt(l.p50)} µs · p99 ${fmt(l.p99)} µs · max ${fmt(l.max)} µs · ${l.count} commands ` +
      "(summary.json: this record has no timing.csv, so no histogram)";
    return m.command === "simulate" ? "no latency (simulate)" : "no latency recorded";
  }
  function buildHistogram() {
    const el = $("panel-latency").querySelector(".chart");
    const series = [{ label: "latency [µs]" }];
    const tables = [];
    const pcts = [];
    for (const run of state.runs) {
      const s = run.stats;
      if (!s || !s.edges_us) continue;
      const x = [], y = [];
      for (let i = 1; i < s.edges_us.length; i++) {  // counts[i] covers [edges[i-1], edges[i])
        x.push(Math.sqrt(s.edges_us[i - 1] * s.edges_us[i]));
        y.push(s.counts[i] || null);
      }
      tables.push([x, y]);
      series.push({ label: "samples" + label(run), stroke: run.color, fill: run.color + "55", width: 1,
                    paths: uPlot.paths.bars({ size: [0.9, 40], align: 0 }) });
      pcts.push(`<span style="color:${run.color}">${esc(run.meta.name || "run")}: ` +
        (s.count ? `p50 ${fmt(s.p50)} µs · p99 ${fmt(s.p99)} µs · max ${fmt(s.max)} µs · ${s.count} commands` : noLatency(run)) + "</span>");
    }
    $("latency-pcts").innerHTML = pcts.join("<br>");
    if (!tables.length) return;
    const data = tables.length === 1 ? tables[0] : uPlot.join(tables);
    const opts = {
      width: chartWidth(el), height: 200,
      scales: { x: { time: false, distr: 3 }, y: { range: (u, lo, hi) => [0, Math.max(1, hi * 1.05)] } },
      axes: [{ label: "latency [µs] (log)" }, { label: "samples", size: 60 }],
      series, legend: { live: false },
    };
    if (state.charts.latency) state.charts.latency.destroy();
    el.innerHTML = "";
    state.charts.latency = new uPlot(opts, data, el);
    state.test.panels.latency = { points: data[0].length, series: series.length - 1,
                                  count: state.runs.reduce((a, r) => a + ((r.stats && r.stats.count) || 0), 0) };
  }

  function rejectionsTable() {
    const rows = [];
    for (const run of state.runs) {
      const c = (run.stats && run.stats.counters) || {};
      const add = (node, key, v) => rows.push([run, node, key, v]);
      for (const node of ["plant", "controller"]) {
        const n = c[node];
        if (!n || typeof n !== "object") continue;
        const byReason = n.rejected_by_reason || {};
        for (const [reason, v] of Object.entries(byReason)) add(node, "rejected: " + reason, v);
        for (const key of ["rejected_commands", "rejected_states", "watchdog_trips", "deadline_misses", "stale_dropped",
                           "late_discarded", "duplicate_commands", "commands_lost_by_model", "states_resent", "overruns"]) {
          if (key in n) add(node, key, n[key]);
        }
      }
      if (run.stats) {
        add("monitor", "deadline misses (per sample)", run.stats.deadline_misses);
        add("monitor", "telemetry samples lost", run.stats.lost);
      }
    }
    const tr = rows.map(([run, node, key, v]) =>
      `<tr><td style="color:${run.color}">${esc(run.meta.name || run.index)}</td><td>${esc(node)}</td><td>${esc(key)}</td>` +
      `<td class="num ${v ? "nonzero" : ""}">${fmt(v, 6)}</td></tr>`).join("");
    $("rejections").innerHTML = rows.length ? `<table><tr><th>run</th><th>node</th><th>counter</th><th class="num">count</th></tr>${tr}</table>`
      : "<p>no counters yet (they come with the nodes' end records)</p>";
    state.test.panels.rejections = { rows: rows.length };
  }

  const detailText = (e) => (typeof e.detail === "object" && e.detail !== null ? JSON.stringify(e.detail) : String(e.detail ?? ""));
  function eventsTable() {
    const rows = [];
    for (const run of state.runs) for (const e of run.events) rows.push([run, e]);
    rows.sort((a, b) => a[1].t - b[1].t);
    const tr = rows.map(([run, e]) =>
      `<tr><td style="color:${run.color}">${esc(run.meta.name || run.index)}</td><td class="num">${fmt(e.t, 5)}</td>` +
      `<td class="num">${e.k}</td><td>${esc(e.source)}</td><td style="color:${EVENT_COLORS[e.kind] || "inherit"}">${esc(e.kind)}</td>` +
      `<td title="${esc(detailText(e))}">${esc(detailText(e).slice(0, 140))}${detailText(e).length > 140 ? "…" : ""}</td></tr>`).join("");
    $("events").innerHTML = rows.length ? `<table><tr><th>run</th><th class="num">t [s]</th><th class="num">k</th><th>source</th><th>kind</th><th>detail</th></tr>${tr}</table>`
      : "<p>no events</p>";
    state.test.panels.events = { rows: rows.length };
  }

  function runCards() {
    $("runs").innerHTML = state.runs.map((run) => {
      const m = run.meta, p = run.prediction || {}, s = m.summary || {}, st = run.stats || {};
      const kv = [["run id", m.run_id], ["mode", m.mode], ["command", m.command], ["T_s [s]", m.sample_time],
                  ["x = αgT_s", m.x], ["α", m.alpha], ["g_DOb [rad/s]", m.g_dob], [m.samples !== undefined ? "samples" : "points shown", m.samples ?? run.cols.k.length],
                  ["delay [samples]", m.state_delay_samples != null ? m.state_delay_samples + m.command_delay_samples : null],
                  ["DOb", m.dob_variant], ["hosts", m.hosts ? JSON.stringify(m.hosts) : null], ["complete", m.complete],
                  ["doblab", m.version]]
        .filter(([, v]) => v !== undefined && v !== null)
        .map(([k, v]) => `<span>${esc(k)}</span><span>${esc(fmt(v, 6))}</span>`).join("");
      const verdict = p.error ? `<span class="verdict-unstable">${esc(p.error)}</span>` : (p.verdict
        ? `<span class="${p.stable ? "verdict-stable" : "verdict-unstable"}">${esc(p.verdict)}</span><br>` +
          `max|p| = ${fmt(p.max_pole_modulus, 8)} · ln max|p| = ${fmt(p.ln_max_pole, 4)} /sample` +
          (p.dominant ? `<br>dominant: ζ = ${fmt(p.dominant.zeta)}, ω_n = ${fmt(p.dominant.wn)} rad/s` : "") +
          `<br>DOb pole ${fmt(p.inner_pole && p.inner_pole[0])}${p.inner_pole && p.inner_pole[1] ? " ± j" + fmt(Math.abs(p.inner_pole[1])) : ""}` +
          ` · Eq. 13 ${p.eq13 ? "✓" : "✗"} · Eq. 14 ${p.eq14 ? "✓" : "✗"} · x_max ${fmt(p.x_max)}` +
          (p.response ? "" : `<br><i>${esc(p.response_note || "")}</i>`)
        : "waiting for the analysis…");
      const observed = (s.rms_error !== undefined || st.count !== undefined)
        ? [observedClass(s),
           s.rms_error !== undefined ? `rms error ${fmt(s.rms_error)} rad · max|q| ${fmt(s.max_abs_q)} rad` : "",
           s.step_metrics_withheld ? `overshoot, settling: not reported (${esc(s.step_metrics_withheld)})`
             : s.overshoot_pct !== undefined ? `overshoot ${fmt(s.overshoot_pct)} % · settling ${fmt(s.settling_time_2pct)} s` : "",
           s.observed && s.observed.growth_rate_per_sample != null
             ? `envelope growth ${fmt(s.observed.growth_rate_per_sample)} /sample` +
               (s.observed.signal ? ` (in ${esc(s.observed.signal)})` : "") +
               (p.ln_max_pole !== undefined ? ` vs predicted ln max|p| ${fmt(p.ln_max_pole)}` : "") : "",
           signalClasses(s),
           s.verdict && s.verdict.against === "measured loop delay"
             ? `judged at the measured loop delay ${fmt(s.verdict.loop_delay_samples)} samples: predicted ${esc(s.verdict.predicted)}, ` +
               `<span class="${s.verdict.agrees ? "verdict-stable" : "verdict-unstable"}">${s.verdict.agrees ? "agrees" : "DISAGREES"}</span>` +
               (s.verdict.configured ? ` (at the configured delay: ${esc(s.verdict.configured.predicted)})` : "")
             : "",
           st.count ? `latency p50 ${fmt(st.p50)} µs · p99 ${fmt(st.p99)} µs · max ${fmt(st.max)} µs` : "",
           st.deadline_misses !== undefined ? `deadline misses ${st.deadline_misses} · lost ${st.lost ?? 0}` : ""]
          .filter(Boolean).join("<br>")
        : "waiting for data…";
      return `<div class="run" style="--run-color:${run.color}" data-run="${run.index}"><h3>${esc(m.name || "run " + run.index)}` +
        `${m.dir ? ` <small style="color:#5b6573">${esc(m.dir)}</small>` : ""}</h3><div class="kv">${kv}</div>` +
        `<div class="cmp"><div><b>predicted (analysis)</b>${verdict}</div><div><b>observed</b>${observed}</div></div></div>`;
    }).join("");
  }

  function redraw() {
    state.dirty = false;
    buildLanes();  // first: its counts decide which kinds the plots mark
    for (const name of Object.keys(PANELS)) buildChart(name);
    applyX();
    buildHistogram();
    rejectionsTable();
    eventsTable();
    runCards();
    if (state.mode === "live") for (const r of state.runs) r.arm = liveArm(r);
    const armRun = state.runs.find((r) => r.arm);
    $("panel-arm").hidden = !armRun;
    if (armRun) drawArm(null);
    state.test.series = state.runs.map((r) => ({ name: r.meta.name, k: r.cols.k, q: r.cols.q, t: r.cols.t }));
    state.test.events = state.runs.reduce((a, r) => a + r.events.filter(SHOW_MARKER).length, 0);
  }

  // Live: redraw at most 4 times a second, whatever the message rate.
  let redrawTimer = null;
  function scheduleRedraw() {
    state.dirty = true;
    if (redrawTimer) return;
    redrawTimer = setTimeout(() => { redrawTimer = null; if (state.dirty) redraw(); }, 250);
  }
  window.addEventListener("resize", () => {
    for (const [name, u] of Object.entries(state.charts)) {
      const el = $("panel-" + name).querySelector(".chart");  // lanes: #panel-lanes
      u.setSize({ width: chartWidth(el), height: u.height });
    }
  });

  // ---------------- replay ----------------
  async function replay(n) {
    for (let i = 0; i < n; i++) {
      const r = await fetch(`api/run/${i}`);
      if (!r.ok) throw new Error(`api/run/${i}: HTTP ${r.status}`);
      const j = await r.json();
      const run = newRun(i);
      run.meta = j.meta || {};
      run.prediction = j.prediction || null;
      run.stats = j.stats || null;
      run.events = j.events || [];
      run.arm = j.arm || null;
      appendSeries(run, j.series || {});
      state.runs.push(run);
    }
    redraw();
    $("status").textContent = `${n} recorded run${n > 1 ? "s" : ""}`;
    state.test.ready = true;
  }

  // ---------------- session picker (live) ----------------
  // The sessions live on the domain (from doblab/session): picking one opens its monitor's page;
  // a session whose monitor serves none shows the command that would serve it.
  function sessionLabel(x) {
    const pct = x.samples ? ` ${Math.min(100, Math.round((100 * x.k) / x.samples))} %` : "";
    return `${x.name} · ${x.run_id} · ${x.mode}${pct} · ${x.host}${x.watched ? " (watching)" : x.dashboard ? "" : " (no page)"}`;
  }
  function showSessions(list) {
    state.test.sessions = list;
    const sel = $("sessions");
    sel.innerHTML = list.map((x, i) =>
      `<option value="${i}"${x.watched ? " selected" : ""}>${esc(sessionLabel(x))}</option>`).join("");
    $("picker").hidden = list.length < 2 && !list.some((x) => !x.watched);
    sel.onchange = () => {
      const x = list[+sel.value];
      if (!x || x.watched) { $("session-hint").textContent = ""; return; }
      if (x.dashboard) { window.location.href = x.dashboard; return; }
      $("session-hint").textContent = `no page: doblab run CONFIG --nodes monitor --run-id ${x.run_id} --dashboard`;
    };
  }

  // ---------------- live ----------------
  // The live stream. The browser retries an EventSource by itself after a network error but not
  // after an HTTP error (a 503 when the monitor has all the clients it serves): such a stream is
  // reopened here, with backoff 1, 2, 4 … 30 s, at most kMaxReconnects times.
  const kMaxReconnects = 60;
  function live() {
    const run = newRun(0);
    state.runs.push(run);
    state.test.reconnects = 0;
    connectLive(run, 0);
    state.test.ready = true;
  }

  function connectLive(run, attempt) {
    const es = new EventSource("api/live");
    let k0 = null;
    es.addEventListener("meta", (ev) => {
      // Every connection (and reconnection) starts with meta, then the history: start over.
      for (const c of [...COLS, ...ARM_COLS]) run.cols[c] = [];
      run.events = [];
      const m = JSON.parse(ev.data);
      run.meta = m;
      run.prediction = m.prediction || null;
      scheduleRedraw();
    });
    es.addEventListener("sessions", (ev) => showSessions(JSON.parse(ev.data)));
    es.addEventListener("samples", (ev) => {
      attempt = 0;  // a stream that delivers resets the backoff
      const s = JSON.parse(ev.data);
      appendSeries(run, s);
      state.test.series = [{ name: run.meta.name, k: run.cols.k, q: run.cols.q, t: run.cols.t }];
      if (k0 === null && s.k && s.k.length) k0 = s.k[0];
      state.test.samplesMessages++;
      $("status").textContent = `live · k = ${run.cols.k[run.cols.k.length - 1]} · t = ${fmt(run.cols.t[run.cols.t.length - 1], 5)} s`;
      scheduleRedraw();
    });
    es.addEventListener("event", (ev) => {
      const e = JSON.parse(ev.data);
      const T = run.meta.sample_time || 0;
      if (e.t === undefined) e.t = e.k * T;
      run.events.push(e);
      scheduleRedraw();
    });
    es.addEventListener("stats", (ev) => {
      run.stats = JSON.parse(ev.data);
      state.test.stats++;
      scheduleRedraw();
    });
    es.addEventListener("end", () => {
      state.ended = true;
      es.close();
      $("status").textContent += " · run ended";
      $("mode").textContent = "LIVE · ended";
      redraw();
      state.test.ended = true;
    });
    es.onerror = () => {
      if (state.ended) return;
      if (es.readyState !== EventSource.CLOSED) {  // the browser retries this one itself
        $("status").textContent = "disconnected — retrying…";
        return;
      }
      es.close();
      if (attempt >= kMaxReconnects) {
        $("status").textContent = "the live stream refused this page " + attempt + " times; reload to try again";
        return;
      }
      const wait = Math.min(30, 2 ** attempt);
      $("status").textContent = `live stream refused (too many viewers?) — retrying in ${wait} s`;
      state.test.reconnects++;
      setTimeout(() => connectLive(run, attempt + 1), wait * 1000);
    };
  }

  async function main() {
    try {
      const info = await (await fetch("api/info")).json();
      state.mode = info.mode;
      $("mode").textContent = info.mode.toUpperCase();
      $("mode").className = "badge " + info.mode;
      $("footer-info").textContent = `bundle ${(info.assets_bytes / 1024).toFixed(1)} KiB`;
      if (info.mode === "live") live();
      else await replay(info.runs);
    } catch (e) {
      state.test.errors.push(String(e));
      $("status").textContent = "error: " + e;
      console.error(e);
    }
  }
  main();
})();
