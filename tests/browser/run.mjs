// Browser tests of the doblab dashboard: Debian's headless Chromium driven by playwright-core
// (npm, pinned by package-lock.json; it never downloads a browser: executablePath is the Debian
// binary). Installs its npm packages itself (npm ci into the artifacts' parent) when missing.
//
//   node run.mjs replay --doblab BIN --chromium PATH --source SRC --artifacts DIR
//       a simulate run and a `doblab run --kill controller@0.3` run (watchdog trip, fault),
//       served by `doblab dashboard`, overlaid;
//   node run.mjs live   --doblab BIN --chromium PATH --source SRC --artifacts DIR
//       the page during a real `doblab run --dashboard` (realtime, 1 kHz, 3 s, a controller kill),
//       then a late visitor of the same URL, who gets the finished run's replay.
//   node run.mjs retry  --doblab BIN --chromium PATH --source SRC --artifacts DIR
//       a 9th viewer of a live run (8 clients held): refused (503), retries, streams once one leaves.
//   node run.mjs arm    --doblab BIN --chromium PATH --source SRC --artifacts DIR
//       a realtime `doblab run --dashboard --dashboard-axis 1` of the two-link arm's pick and
//       place: joint 1 live during the run, then its replay at the same URL with the arm drawn in
//       its plane at the last pose and at the cursor's time, its elbow and tip at the forward
//       kinematics of both joints' rows in trajectory.csv.
//
// Checks: no console errors; every panel receives data; the plotted q series' last values equal
// the run's trajectory.csv rows with the same k; the event/fault markers are drawn; a screenshot
// is written to DIR. Every wait is bounded; every process started here is ended by its pid.
import { spawn, spawnSync } from "node:child_process";
import fs from "node:fs";
import http from "node:http";
import os from "node:os";
import path from "node:path";
import { createRequire } from "node:module";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const argv = process.argv.slice(2);
const which = argv[0];
const opt = (name, dflt) => {
  const i = argv.indexOf("--" + name);
  return i >= 0 ? argv[i + 1] : dflt;
};
const doblab = opt("doblab");
const chromium = opt("chromium", "/usr/bin/chromium");
const source = opt("source", path.resolve(here, "../.."));
const artifacts = path.resolve(opt("artifacts", "browser-artifacts"));
if (!["replay", "live", "retry", "arm"].includes(which) || !doblab) {
  console.error("usage: node run.mjs replay|live|retry|arm --doblab BIN [--chromium PATH] [--source DIR] [--artifacts DIR]");
  process.exit(2);
}
fs.mkdirSync(artifacts, { recursive: true });

let passed = 0, failed = 0;
const check = (ok, what, detail = "") => {
  if (ok) passed++;
  else failed++;
  console.log(`${ok ? "ok  " : "FAIL"} ${what}${detail ? ": " + detail : ""}`);
};

// ---- playwright-core, installed next to the artifacts if missing ----
function loadPlaywright() {
  const prefix = path.join(path.dirname(artifacts), "browser-node");
  const mod = path.join(prefix, "node_modules", "playwright-core");
  const lock = fs.readFileSync(path.join(here, "package-lock.json"), "utf8");
  const stamp = path.join(prefix, ".lock-copy");
  if (!fs.existsSync(mod) || !fs.existsSync(stamp) || fs.readFileSync(stamp, "utf8") !== lock) {
    fs.mkdirSync(prefix, { recursive: true });
    fs.copyFileSync(path.join(here, "package.json"), path.join(prefix, "package.json"));
    fs.copyFileSync(path.join(here, "package-lock.json"), path.join(prefix, "package-lock.json"));
    console.log(`installing playwright-core into ${prefix} (npm ci)`);
    const r = spawnSync("npm", ["ci", "--prefix", prefix, "--no-audit", "--no-fund", "--ignore-scripts"], {
      stdio: "inherit", timeout: 300000, env: { ...process.env, PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD: "1" },
    });
    if (r.status !== 0) throw new Error("npm ci of playwright-core failed");
    fs.writeFileSync(stamp, lock);
  }
  return createRequire(path.join(prefix, "package.json"))("playwright-core");
}

// ---- processes ----
const children = [];
function start(exe, args, logName) {
  const log = fs.openSync(path.join(artifacts, logName), "w");
  const p = spawn(exe, args, { stdio: ["ignore", "pipe", log] });
  children.push(p);
  p.out = "";
  p.stdout.on("data", (d) => { p.out += d.toString(); fs.appendFileSync(path.join(artifacts, logName), d); });
  p.exited = new Promise((res) => p.on("exit", (code, sig) => res({ code, sig })));
  return p;
}
async function waitFor(fn, ms, what) {
  const t0 = Date.now();
  for (;;) {
    const v = await fn();
    if (v) return v;
    if (Date.now() - t0 > ms) throw new Error(`timed out after ${ms} ms waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 100));
  }
}
function runSync(args, what) {
  const r = spawnSync(doblab, args, { encoding: "utf8", timeout: 120000 });
  fs.writeFileSync(path.join(artifacts, what + ".log"), (r.stdout || "") + (r.stderr || ""));
  if (r.status !== 0) throw new Error(`doblab ${args.join(" ")} failed (exit ${r.status}); see ${what}.log`);
}
function cleanup() {
  for (const p of children) {
    if (p.exitCode === null && p.signalCode === null) {
      try { process.kill(p.pid, "SIGTERM"); } catch {}
    }
  }
}
process.on("exit", cleanup);

// ---- trajectory.csv rows by k ----
// A CSV file as its columns by name and its rows' fields.
function readCsv(file) {
  const lines = fs.readFileSync(file, "utf8").trim().split("\n");
  const h = lines[0].split(",");
  return { col: (name) => h.indexOf(name), rows: lines.slice(1).map((l) => l.split(",")) };
}
function readTrajectory(file) {
  const { col, rows } = readCsv(file);
  const ik = col("k"), iq = col("q");
  return new Map(rows.map((f) => [Number(f[ik]), Number(f[iq])]));
}

// ---- the page ----
const TIME_PANELS = ["position", "error", "current", "disturbance", "counters", "watchdog"];
const TIME_PANELS_N = TIME_PANELS.length;
async function launch(pw) {
  return pw.chromium.launch({
    executablePath: chromium, headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"],
  });
}
async function newPage(browser) {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  const consoleErrors = [];
  page.on("console", (m) => { if (m.type() === "error") consoleErrors.push(m.text()); });
  page.on("pageerror", (e) => consoleErrors.push(String(e)));
  page.on("requestfailed", (r) => { if (!r.url().includes("/api/live")) consoleErrors.push("request failed: " + r.url()); });
  return { page, consoleErrors };
}
async function openPage(pw, url, opened = null) {
  const browser = opened ? null : await launch(pw);
  const { page, consoleErrors } = opened || (await newPage(browser));
  // The launcher prints the URL as it starts the monitor: wait until the server answers.
  await waitFor(() => new Promise((res) => {
    const req = http.get(url + "api/info", (r) => { r.resume(); res(r.statusCode === 200); });
    req.on("error", () => res(false));
    req.setTimeout(1000, () => { req.destroy(); res(false); });
  }), 30000, "the dashboard server at " + url);
  await page.goto(url, { waitUntil: "load", timeout: 30000 });
  consoleErrors.splice(0);  // refused attempts are not page errors
  return { browser, page, consoleErrors };
}

function checkPage(snap, trajectories, consoleErrors, minMarkerKinds) {
  check(consoleErrors.length === 0, "no console errors", consoleErrors.join(" | "));
  check(snap.errors.length === 0, "page reported no errors", snap.errors.join(" | "));
  for (const name of TIME_PANELS) {
    const p = snap.panels[name];
    check(p && p.points > 0 && p.series > 0, `panel ${name} has data`, JSON.stringify(p));
  }
  check(snap.panels.latency && snap.panels.latency.count > 0, "latency histogram has data", JSON.stringify(snap.panels.latency));
  check(snap.panels.rejections && snap.panels.rejections.rows > 0, "rejections table has rows", JSON.stringify(snap.panels.rejections));
  check(snap.panels.events && snap.panels.events.rows > 0, "events table has rows", JSON.stringify(snap.panels.events));
  trajectories.forEach((rows, i) => {
    const s = snap.series[i];
    const n = s.k.length;
    check(n > 0, `run ${i}: q series plotted`, `${n} points`);
    let same = 0, detail = "";
    const lastK = Math.max(...rows.keys());
    for (let j = Math.max(0, n - 5); j < n; j++) {
      const want = rows.get(s.k[j]);
      if (want !== undefined && want === s.q[j]) same++;
      else detail += ` k=${s.k[j]}: page ${s.q[j]} csv ${want}`;
    }
    check(same === Math.min(5, n), `run ${i}: last ${Math.min(5, n)} plotted q values equal trajectory.csv`, detail);
    check(s.k[n - 1] === lastK, `run ${i}: the plot ends at the csv's last row`, `page k=${s.k[n - 1]} csv k=${lastK}`);
  });
  // Each marker is drawn on every time axis.
  check(snap.events >= minMarkerKinds && snap.markers >= snap.events * TIME_PANELS.length,
        "event/fault markers drawn on every time axis", `${snap.events} events, ${snap.markers} markers drawn`);
}

async function replayTest(pw) {
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "doblab-browser-"));
  const cfg = path.join(source, "config/paper/fig6_regulation.yaml");
  const domain = 170 + (process.pid % 10);
  try {
    runSync(["simulate", cfg, "--out", path.join(tmp, "sim"),
             "--set", "faults=[{kind: sensor_bias, from: 0.2, to: 0.4, position: 0.01}]"], "simulate");
    runSync(["run", cfg, "--out", path.join(tmp, "run"), "--set", `network.domain=${domain}`, "--kill", "controller@0.3"], "run");
    // --config: these run directories have no scenario.resolved.yaml; the prediction needs the reference.
    const dash = start(doblab, ["dashboard", path.join(tmp, "sim"), path.join(tmp, "run"), "--http", "0", "--timeout", "180",
                                "--config", cfg], "dashboard.log");
    const url = await waitFor(() => (dash.out.match(/http:\/\/\S+/) || [])[0], 30000, "the dashboard's URL");
    check(url.startsWith("http://127.0.0.1:"), "dashboard binds 127.0.0.1 by default", url);
    const browser = await launch(pw);
    const { page, consoleErrors } = await openPage(pw, url, await newPage(browser));
    await page.waitForFunction(() => window.__doblab && window.__doblab.ready && window.__doblab.panels.events, null, { timeout: 30000 });
    await page.waitForTimeout(300);
    const snap = await page.evaluate(() => window.__doblab);
    checkPage(snap, [readTrajectory(path.join(tmp, "sim", "trajectory.csv")), readTrajectory(path.join(tmp, "run", "trajectory.csv"))],
              consoleErrors, 2);
    check(snap.panels.position.series === 6, "position panel: q_ref, q and the linear model's q per run",
          `${snap.panels.position.series} series`);
    // Events in lanes: one per kind, the simulated fault window a shaded span named by its kind;
    // unticking a kind takes its markers off every plot, and only its.
    const lanes = await page.evaluate(() => ({ lanes: window.__doblab.lanes, spans: window.__doblab.spans,
                                               markers: window.__doblab.markers, events: window.__doblab.events }));
    const laneOf = (name) => (lanes.lanes || []).find((l) => l.lane === name) || { count: 0 };
    check(laneOf("watchdog_trip").count >= 1 && laneOf("fault_injected").count === 1 && laneOf("fault window").count === 1 &&
          lanes.spans === 1, "events in lanes, one per kind; the fault window a shaded span", JSON.stringify(lanes));
    await page.uncheck('#lane-filter input[data-lane="watchdog_trip"]');
    await page.waitForTimeout(200);
    const unticked = await page.evaluate(() => ({ markers: window.__doblab.markers, events: window.__doblab.events }));
    check(unticked.events === lanes.events - laneOf("watchdog_trip").count && unticked.markers === unticked.events * TIME_PANELS_N,
          "unticking a kind takes its markers off every plot", JSON.stringify({ before: lanes, after: unticked }));
    await page.check('#lane-filter input[data-lane="watchdog_trip"]');
    await page.waitForTimeout(200);
    const kinds = await page.evaluate(() => Array.from(document.querySelectorAll("#events td")).map((td) => td.textContent));
    check(kinds.includes("watchdog_trip") && kinds.includes("fault_injected"), "watchdog trip and injected fault listed");
    // the predicted column of each run's card (the observed column has its own class: growing after the kill)
    const verdicts = await page.evaluate(() => Array.from(document.querySelectorAll(".cmp > div:first-child .verdict-stable, .cmp > div:first-child .verdict-unstable")).map((e) => e.textContent));
    check(verdicts.length >= 2 && verdicts.every((v) => v.startsWith("stable")), "predicted verdict shown for each run", verdicts.join(" | "));
    // Drag-zoom on the position panel zooms every time panel (back in view: the filter scrolled).
    await page.locator("#panel-position .u-over").scrollIntoViewIfNeeded();
    const over = await page.locator("#panel-position .u-over").boundingBox();
    await page.mouse.move(over.x + over.width * 0.25, over.y + over.height / 2);
    await page.mouse.down();
    await page.mouse.move(over.x + over.width * 0.45, over.y + over.height / 2, { steps: 8 });
    await page.mouse.up();
    await page.waitForTimeout(200);
    const ranges = await page.evaluate(() => window.__doblab.xRanges());
    const [lo, hi] = ranges.position;
    check(hi - lo < 0.5 && Object.values(ranges).every(([a, b]) => Math.abs(a - lo) < 1e-9 && Math.abs(b - hi) < 1e-9),
          "zoom on one time axis zooms them all", JSON.stringify(ranges));
    await page.screenshot({ path: path.join(artifacts, "dashboard-replay-zoomed.png"), fullPage: true });
    await page.dblclick("#panel-position .u-over");
    await page.waitForTimeout(200);
    const reset = await page.evaluate(() => window.__doblab.xRanges());
    check(reset.error[1] - reset.error[0] > 0.9, "double-click resets the zoom", JSON.stringify(reset.error));
    const shot = path.join(artifacts, "dashboard-replay.png");
    await page.screenshot({ path: shot, fullPage: true });
    check(fs.statSync(shot).size > 20000, "screenshot written", shot);
    await browser.close();
    process.kill(dash.pid, "SIGTERM");
    const ex = await Promise.race([dash.exited, new Promise((r) => setTimeout(() => r(null), 5000))]);
    check(ex && ex.code === 0, "dashboard stops cleanly on SIGTERM", JSON.stringify(ex));
  } finally {
    fs.rmSync(tmp, { recursive: true, force: true });
  }
}

async function liveTest(pw) {
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "doblab-browser-live-"));
  const cfg = path.join(source, "config/paper/fig6_regulation.yaml");
  const domain = 170 + ((process.pid + 5) % 10);
  const browser = await launch(pw);  // before the run: the page must see it live (a loaded
  const opened = await newPage(browser);  // machine takes seconds to start Chromium)
  try {
    // Realtime at 1 kHz for 5 s (slow enough to watch), a load step, the controller killed at
    // 2.5 s (watchdog trip); x = αgT_s = 0.1.
    // First another session on the same domain, with its own page, for the session picker: a
    // plant that announces it and waits for a controller, and that session's monitor serving its
    // page; both idle (no CPU taken from the run and Chromium), ended by their pids.
    const bin = path.dirname(doblab);
    const otherArgs = ["--config", cfg, "--run-id", "00000000000000b2", "--set", `network.domain=${domain}`,
                       "--set", "mode=realtime", "--set", "sample_time=0.001", "--match-timeout", "120"];
    const otherPlant = start(path.join(bin, "doblab-plant"), otherArgs, "live-other-plant.log");
    const otherMonitor = start(path.join(bin, "doblab-monitor"),
                               [...otherArgs, "--http", "0", "--out", path.join(tmp, "other")], "live-other-monitor.log");
    const otherUrl = await waitFor(() => (fs.readFileSync(path.join(artifacts, "live-other-monitor.log"), "utf8")
      .match(/dashboard at (http:\/\/127\.0\.0\.1:\d+\/)/) || [])[1], 30000, "the other session's page URL");
    const run = start(doblab, ["run", cfg, "--out", path.join(tmp, "run"), "--dashboard", "0",
                               "--set", `network.domain=${domain}`, "--set", "mode=realtime",
                               "--set", "sample_time=0.001", "--set", "duration=5.0",
                               "--set", "controller.dob.bandwidth=100",
                               "--set", "plant.disturbance.load_steps=[{time: 1.0, torque: 0.2}]",
                               "--kill", "controller@2.5", "--dashboard-linger", "60"], "live-run.log");
    const url = await waitFor(() => (run.out.match(/dashboard at (http:\/\/127\.0\.0\.1:\d+\/)/) || [])[1],
                              30000, "the dashboard URL from doblab run");
    check(Boolean(url), "doblab run --dashboard prints the URL", url);
    const { page, consoleErrors } = await openPage(pw, url, opened);
    const picked = await browser.newPage();  // a second page of this run: it picks the other session
    await picked.goto(url, { waitUntil: "load", timeout: 30000 });
    await page.waitForFunction(() => window.__doblab && (window.__doblab.samplesMessages >= 3 || window.__doblab.ended),
                               null, { timeout: 30000 });
    const during = await page.evaluate(() => ({ n: window.__doblab.series.length ? window.__doblab.series[0].k.length : 0,
                                                messages: window.__doblab.samplesMessages, ended: Boolean(window.__doblab.ended) }));
    check(during.n > 0 && during.messages >= 3 && !during.ended, "samples stream in while the run is going on",
          JSON.stringify(during));
    await page.screenshot({ path: path.join(artifacts, "dashboard-live-during.png"), fullPage: true });
    // Session picker: the second run on the same domain, with its own page, is listed (from
    // doblab/session), and picking it opens that page.
    await page.waitForFunction((u) => (window.__doblab.sessions || []).some((x) => !x.watched && x.dashboard === u),
                               otherUrl, { timeout: 30000 }).catch(() => {});
    // The watched session's k is its plant's progress (doblab/progress), not the announced 0.
    await page.waitForFunction(() => (window.__doblab.sessions || []).some((x) => x.watched && x.k > 0),
                               null, { timeout: 15000 }).catch(() => {});
    const sessions = await page.evaluate(() => window.__doblab.sessions);
    const watched = sessions.find((x) => x.watched) || {};
    check(watched.k > 0 && watched.k <= watched.samples, "session picker shows the running session's progress k",
          JSON.stringify(watched));
    check(sessions.length >= 2 && sessions.filter((x) => x.watched).length === 1 &&
          sessions.some((x) => !x.watched && x.dashboard === otherUrl && x.run_id === "00000000000000b2"),
          "session picker lists both sessions on the domain, the other with its page", JSON.stringify(sessions));
    await picked.waitForFunction((u) => window.__doblab && (window.__doblab.sessions || []).some((x) => x.dashboard === u),
                                 otherUrl, { timeout: 30000 }).catch(() => {});
    const idx = await picked.evaluate((u) => (window.__doblab.sessions || []).findIndex((x) => x.dashboard === u), otherUrl);
    if (idx >= 0) {
      await Promise.all([picked.waitForURL(otherUrl, { timeout: 15000 }).catch(() => {}),
                         picked.selectOption("#sessions", String(idx))]);
    }
    check(picked.url() === otherUrl, "picking the other session opens its page", `${picked.url()} vs ${otherUrl}`);
    await picked.screenshot({ path: path.join(artifacts, "dashboard-live-picked.png"), fullPage: true });
    await picked.close();
    await page.waitForFunction(() => window.__doblab.ended === true, null, { timeout: 60000 });
    await page.waitForTimeout(400);
    // A visitor after the run: the same URL serves the finished run's replay (whole record), and
    // Ctrl-C ends the linger at once with the run's own exit code.
    await waitFor(() => run.out.includes("serving 1 run at " + url), 60000, "the replay after the run at " + url);
    const late = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
    await late.goto(url, { waitUntil: "load", timeout: 30000 });
    await late.waitForFunction(() => window.__doblab && window.__doblab.ready && window.__doblab.series.length > 0,
                               null, { timeout: 30000 });
    const lateSnap = await late.evaluate(() => ({ mode: document.getElementById("mode").textContent,
                                                  k: window.__doblab.series[0].k }));
    const rows = readTrajectory(path.join(tmp, "run", "trajectory.csv"));
    check(lateSnap.mode === "REPLAY" && lateSnap.k.length === rows.size && lateSnap.k[lateSnap.k.length - 1] === Math.max(...rows.keys()),
          "a late visitor gets the replay of the whole run", `${lateSnap.mode}, ${lateSnap.k.length} of ${rows.size} rows`);
    await late.screenshot({ path: path.join(artifacts, "dashboard-live-late-visitor.png"), fullPage: true });
    await late.close();
    process.kill(run.pid, "SIGINT");
    const ex = await Promise.race([run.exited, new Promise((r) => setTimeout(() => r(null), 10000))]);
    check(ex !== null && ex.code === 0, "Ctrl-C ends the replay at once, the run's exit code kept", JSON.stringify(ex));
    for (const p of [otherMonitor, otherPlant]) process.kill(p.pid, "SIGTERM");
    // Nothing outlives the test: both end within seconds of SIGTERM (else SIGKILL, and a failure).
    for (const p of [otherMonitor, otherPlant]) {
      const end = await Promise.race([p.exited, new Promise((r) => setTimeout(() => r(null), 10000))]);
      if (end === null) process.kill(p.pid, "SIGKILL");
      check(end !== null, "the other session's node ends on SIGTERM", p.spawnargs.join(" "));
    }
    const snap = await page.evaluate(() => window.__doblab);
    // The launcher's --kill is not on the event topic: the live markers are the plant's watchdog events.
    checkPage(snap, [readTrajectory(path.join(tmp, "run", "trajectory.csv"))], consoleErrors, 1);
    const xr = await page.evaluate(() => window.__doblab.xRanges());
    const tLast = snap.series[0].t[snap.series[0].t.length - 1];
    check(Object.values(xr).every(([, hi]) => hi >= tLast), "every time axis reaches the run's last sample",
          `t_last=${tLast} ${JSON.stringify(xr)}`);
    const shot = path.join(artifacts, "dashboard-live.png");
    await page.screenshot({ path: shot, fullPage: true });
    check(fs.statSync(shot).size > 20000, "screenshot written", shot);
  } finally {
    await browser.close();
    fs.rmSync(tmp, { recursive: true, force: true });
  }
}

// A page that comes when the monitor already serves its 8 clients gets 503: it retries with
// backoff and streams (with the history) once a client leaves.
async function retryTest(pw) {
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "doblab-browser-"));
  const cfg = path.join(source, "config/paper/fig6_regulation.yaml");
  const domain = 190 + (process.pid % 10);
  const run = start(doblab, ["run", cfg, "--out", path.join(tmp, "run"), "--dashboard", "0",
                             "--set", `network.domain=${domain}`, "--set", "mode=realtime",
                             "--set", "sample_time=0.001", "--set", "duration=15.0", "--dashboard-linger", "0"], "retry-run.log");
  let browser = null;
  const holders = [];
  try {
    const url = await waitFor(() => (run.out.match(/dashboard at (http:\/\/127\.0\.0\.1:\d+\/)/) || [])[1],
                              30000, "the dashboard URL from doblab run");
    await waitFor(() => new Promise((res) => {
      const req = http.get(url + "api/info", (r) => { r.resume(); res(r.statusCode === 200); });
      req.on("error", () => res(false));
      req.setTimeout(1000, () => { req.destroy(); res(false); });
    }), 30000, "the dashboard server at " + url);
    const statuses = [];
    for (let i = 0; i < 8; i++) {
      holders.push(http.get(url + "api/live", (r) => { statuses.push(r.statusCode); r.on("data", () => {}); }));
    }
    await waitFor(() => statuses.length === 8, 10000, "8 live clients");
    check(statuses.every((c) => c === 200), "8 clients hold the live stream", JSON.stringify(statuses));
    browser = await launch(pw);
    const { page } = await newPage(browser);
    await page.goto(url, { waitUntil: "load", timeout: 30000 });
    await page.waitForFunction(() => window.__doblab && window.__doblab.reconnects >= 1, null, { timeout: 15000 });
    const refused = await page.evaluate(() => ({ r: window.__doblab.reconnects, m: window.__doblab.samplesMessages,
                                                 s: document.getElementById("status").textContent }));
    check(refused.m === 0 && refused.s.includes("retrying"), "the 9th page is refused and says it retries",
          JSON.stringify(refused));
    for (const h of holders) h.destroy();
    await page.waitForFunction(() => window.__doblab.samplesMessages >= 3, null, { timeout: 20000 });
    const after = await page.evaluate(() => ({ n: window.__doblab.series.length ? window.__doblab.series[0].k.length : 0,
                                               m: window.__doblab.samplesMessages }));
    check(after.n > 0 && after.m >= 3, "once a client leaves the page streams, with the history", JSON.stringify(after));
    const ex = await Promise.race([run.exited, new Promise((r) => setTimeout(() => r(null), 60000))]);
    check(ex !== null, "doblab run ends", JSON.stringify(ex));
  } finally {
    for (const h of holders) h.destroy();
    if (browser) await browser.close();
    fs.rmSync(tmp, { recursive: true, force: true });
  }
}

// trajectory.csv of several axes: t → [q of axis 0, q of axis 1].
function readArmRows(file) {
  const { col, rows: lines } = readCsv(file);
  const it = col("t"), ia = col("axis"), iq = col("q");
  const rows = new Map();
  for (const f of lines) {
    const t = Number(f[it]);
    if (!rows.has(t)) rows.set(t, [null, null]);
    rows.get(t)[Number(f[ia])] = Number(f[iq]);
  }
  return rows;
}

// trajectory.csv of several axes: k → q of one axis.
function readAxisRows(file, axis) {
  const { col, rows } = readCsv(file);
  const ik = col("k"), ia = col("axis"), iq = col("q");
  return new Map(rows.filter((f) => Number(f[ia]) === axis).map((f) => [Number(f[ik]), Number(f[iq])]));
}

async function armTest(pw) {
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "doblab-browser-arm-"));
  const cfg = path.join(source, "config/scenarios/arm_pick_place.yaml");
  const domain = 180 + (process.pid % 10);
  try {
    // The pick and place in realtime with its live page on joint 1; after the run the same URL
    // serves the run's replay of joint 1, where the arm is drawn.
    const run = start(doblab, ["run", cfg, "--out", path.join(tmp, "run"), "--set", `network.domain=${domain}`,
                               "--set", "mode=realtime", "--dashboard", "0", "--dashboard-axis", "1",
                               "--dashboard-linger", "120"], "arm-run.log");
    const url = await waitFor(() => (run.out.match(/dashboard at (http:\/\/127\.0\.0\.1:\d+\/)/) || [])[1],
                              30000, "the dashboard URL from doblab run");
    const browser = await launch(pw);
    const { page: livePage, consoleErrors: liveErrors } = await openPage(pw, url, await newPage(browser));
    await livePage.waitForFunction(() => window.__doblab && window.__doblab.samplesMessages >= 3, null, { timeout: 30000 });
    const during = await livePage.evaluate(() => ({ mode: document.getElementById("mode").textContent,
                                                    ended: Boolean(window.__doblab.ended) }));
    check(during.mode.startsWith("LIVE") && !during.ended, "a robot's live page streams during the run", JSON.stringify(during));
    await livePage.waitForFunction(() => window.__doblab.ended === true, null, { timeout: 60000 });
    await livePage.waitForTimeout(300);
    check(await livePage.evaluate(() => document.body.innerText.includes("arm-pick-place joint 1")),
          "the live page names the joint it shows");
    const live = await livePage.evaluate(() => window.__doblab.series[0]);
    // The arm drawn live at the last streamed pose: both joints' rows of that k in trajectory.csv.
    const liveArm = await livePage.evaluate(() => window.__doblab.arm || null);
    const armRows = readArmRows(path.join(tmp, "run", "trajectory.csv"));
    const [la, lb] = liveArm ? armRows.get(liveArm.t) || [NaN, NaN] : [NaN, NaN];
    check(liveArm !== null && !(await livePage.locator("#panel-arm").isHidden()) && liveArm.q1 === la && liveArm.q2 === lb &&
          liveArm.t === Math.max(...armRows.keys()),
          "the live page draws the arm at the last sample's pose of both joints", JSON.stringify({ page: liveArm, csv: [la, lb] }));
    const joint1 = readAxisRows(path.join(tmp, "run", "trajectory.csv"), 1);
    const joint0 = readAxisRows(path.join(tmp, "run", "trajectory.csv"), 0);
    let same = 0, other = 0;
    for (let j = Math.max(0, live.k.length - 5); j < live.k.length; j++) {
      same += joint1.get(live.k[j]) === live.q[j] ? 1 : 0;
      other += joint0.get(live.k[j]) === live.q[j] ? 1 : 0;
    }
    check(live.k.length > 0 && same === Math.min(5, live.k.length) && other === 0 &&
          live.k[live.k.length - 1] === Math.max(...joint1.keys()),
          "the live page's q is joint 1's trajectory.csv rows, to the last", `${same} equal, ${other} equal joint 0's`);
    check(liveErrors.length === 0, "no console errors on the live page", liveErrors.join(" | "));
    await livePage.screenshot({ path: path.join(artifacts, "dashboard-arm-live.png"), fullPage: true });
    await livePage.close();
    await waitFor(() => run.out.includes("serving 1 run at " + url), 60000, "the replay after the run at " + url);
    const { page, consoleErrors } = await openPage(pw, url, await newPage(browser));
    await page.waitForFunction(() => window.__doblab && window.__doblab.ready && window.__doblab.arm, null, { timeout: 30000 });
    const rows = readArmRows(path.join(tmp, "run", "trajectory.csv"));
    const [l1, l2] = [0.30, 0.25];  // config/scenarios/arm_pick_place.yaml
    const fk = (q1, q2) => { const e = [l1 * Math.cos(q1), l1 * Math.sin(q1)]; return [e, [e[0] + l2 * Math.cos(q1 + q2), e[1] + l2 * Math.sin(q1 + q2)]]; };
    const near = (a, b) => Math.abs(a[0] - b[0]) < 1e-12 && Math.abs(a[1] - b[1]) < 1e-12;
    const last = await page.evaluate(() => window.__doblab.arm);
    const tLast = Math.max(...rows.keys());
    const [qa, qb] = rows.get(last.t) || [NaN, NaN];
    const [e0, p0] = fk(qa, qb);
    check(!(await page.locator("#panel-arm").isHidden()), "the arm panel is shown for a planar_2r run");
    check(last.frames > 100 && last.frames <= 1001, "the arm's poses: at most 1000 frames and the last", String(last.frames));
    check(last.t === tLast && near(last.elbow, e0) && near(last.tip, p0),
          "without a cursor the arm is drawn at its last pose, at the forward kinematics of both joints' rows",
          JSON.stringify({ page: last, csv: { t: tLast, q: [qa, qb], elbow: e0, tip: p0 } }));
    const over = await page.locator("#panel-position .u-over").boundingBox();
    await page.mouse.move(over.x + over.width * 0.3, over.y + over.height / 2);
    await page.waitForTimeout(200);
    const hovered = await page.evaluate(() => window.__doblab.arm);
    const [qc, qd] = rows.get(hovered.t) || [NaN, NaN];
    const [e1, p1] = fk(qc, qd);
    check(hovered.t > 0.5 && hovered.t < 1.5 && near(hovered.elbow, e1) && near(hovered.tip, p1),
          "at the cursor's time the arm is drawn at that sample's pose", JSON.stringify({ page: hovered, csv: [qc, qd] }));
    check(!near(hovered.tip, last.tip), "the drawing follows the cursor", JSON.stringify([hovered.tip, last.tip]));
    check(consoleErrors.length === 0, "no console errors", consoleErrors.join(" | "));
    const shot = path.join(artifacts, "dashboard-arm.png");
    await page.screenshot({ path: shot, fullPage: true });
    check(fs.statSync(shot).size > 20000, "screenshot written", shot);
    await browser.close();
    process.kill(run.pid, "SIGINT");
    const ex = await Promise.race([run.exited, new Promise((r) => setTimeout(() => r(null), 10000))]);
    check(ex !== null && ex.code === 0, "Ctrl-C ends the replay after the run", JSON.stringify(ex));
  } finally {
    fs.rmSync(tmp, { recursive: true, force: true });
  }
}

try {
  const pw = loadPlaywright();
  if (which === "replay") await replayTest(pw);
  else if (which === "arm") await armTest(pw);
  else if (which === "retry") await retryTest(pw);
  else await liveTest(pw);
} catch (e) {
  failed++;
  console.log("FAIL " + (e && e.stack ? e.stack : e));
}
cleanup();
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
