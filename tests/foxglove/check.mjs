// doblab's live Foxglove WebSocket feed (dashboard/foxglove_server.hpp, docs/interop.md) read by
// the protocol's reference client (@foxglove/ws-protocol over ws, pinned by package-lock.json;
// installed next to the work directory by `npm ci` when missing), during a realtime
// `doblab run --foxglove 0`:
//   serverInfo (read-only: no capabilities) and the advertised channels of the MCAP export;
//   a subscribed client receives /doblab/plant samples whose k strictly increase, every one the
//   run recorded, the last ones equal to trajectory.csv bit for bit, and the run completes;
//   a client that stops reading is dropped while the first keeps receiving;
//   a malformed text message and an oversize one close that client only.
// usage: node check.mjs --doblab BIN --config FILE --work DIR
import fs from "node:fs";
import path from "node:path";
import { spawn } from "node:child_process";
import { fileURLToPath } from "node:url";
import { arg, checker, pinnedRequire } from "../node/support.mjs";

const here = path.dirname(fileURLToPath(import.meta.url));
const doblab = arg("--doblab"), config = arg("--config"), work = arg("--work");
fs.rmSync(work, { recursive: true, force: true });
fs.mkdirSync(work, { recursive: true });
const { check, summary } = checker();

function loadClient() {
  const req = pinnedRequire(here, path.join(path.dirname(work), "foxglove-node"), "@foxglove/ws-protocol");
  return { FoxgloveClient: req("@foxglove/ws-protocol").FoxgloveClient, WebSocket: req("ws") };
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
async function waitFor(fn, ms, what) {
  const t0 = Date.now();
  while (!fn()) {
    if (Date.now() - t0 > ms) throw new Error(`timed out after ${ms} ms waiting for ${what}`);
    await sleep(20);
  }
}

// A reference client subscribed to /doblab/plant: the samples it decodes, in arrival order.
function plantClient({ FoxgloveClient, WebSocket }, url) {
  const c = { info: null, channels: [], samples: [], closed: null };
  const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  const subs = new Map();
  client.on("serverInfo", (i) => (c.info = i));
  client.on("advertise", (channels) => {
    c.channels.push(...channels);
    const plant = channels.find((ch) => ch.topic === "/doblab/plant");
    if (plant) subs.set(client.subscribe(plant.id), plant);
  });
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    if (!subs.has(subscriptionId)) return;
    const m = JSON.parse(new TextDecoder().decode(data));
    c.samples.push({ ...m, ns: timestamp });
  });
  client.on("close", (e) => (c.closed = e.code ?? true));
  c.client = client;
  return c;
}

// A raw client: subscribes to everything, then sends `then` (or stops reading).
function rawClient({ WebSocket }, url, then) {
  const c = { closed: null, code: null, received: 0 };
  const ws = new WebSocket(url, ["foxglove.websocket.v1"]);
  c.ws = ws;
  ws.on("message", (data, binary) => {
    c.received += binary ? 1 : 0;
    if (binary) return;
    const m = JSON.parse(data.toString());
    if (m.op !== "advertise") return;
    ws.send(JSON.stringify({ op: "subscribe", subscriptions: m.channels.map((ch, i) => ({ id: i, channelId: ch.id })) }));
    then(ws);
  });
  ws.on("close", (code) => { c.closed = true; c.code = code; });
  ws.on("error", () => {});
  return c;
}

function trajectory(file) {
  const lines = fs.readFileSync(file, "utf8").trim().split("\n");
  const h = lines[0].split(",");
  return lines.slice(1).map((l) => Object.fromEntries(l.split(",").map((v, i) => [h[i], Number(v)])));
}

async function main() {
  const libs = loadClient();
  const dir = path.join(work, "run");
  const domain = 60 + (process.pid % 100);
  const run = spawn(doblab, ["run", config, "--out", dir, "--foxglove", "0", "--set", `network.domain=${domain}`,
                             "--set", "mode=realtime", "--set", "sample_time=0.0005", "--set", "duration=6"],
                    { stdio: ["ignore", "pipe", "pipe"] });
  let out = "";
  run.stdout.on("data", (d) => (out += d));
  run.stderr.on("data", (d) => (out += d));
  const exited = new Promise((r) => run.on("exit", (code) => r(code)));
  const bound = setTimeout(() => run.kill("SIGTERM"), 90000);
  try {
    await waitFor(() => /foxglove at ws:\/\/\S+/.test(out), 30000, "the monitor's foxglove URL");
    const url = out.match(/foxglove at (ws:\/\/\S+)/)[1];
    check(url.startsWith("ws://127.0.0.1:"), "the feed binds 127.0.0.1 by default", url);
    const a = plantClient(libs, url);
    const stalled = rawClient(libs, url, (ws) => ws._socket.pause());  // stops reading (2 kHz: ~0.7 MB/s)
    const bad = rawClient(libs, url, (ws) => ws.send("not json"));
    const big = rawClient(libs, url, (ws) => ws.send(JSON.stringify({ op: "subscribe", pad: "x".repeat(100000) })));
    await waitFor(() => a.samples.length > 100, 30000, "samples on /doblab/plant");
    check(a.info && a.info.name === "doblab" && Array.isArray(a.info.capabilities) && a.info.capabilities.length === 0,
          "serverInfo: read-only, no capabilities", JSON.stringify(a.info));
    const topics = a.channels.map((ch) => ch.topic).sort();
    check(JSON.stringify(topics) === JSON.stringify(["/doblab/controller", "/doblab/events", "/doblab/plant"]) &&
          a.channels.every((ch) => ch.encoding === "json" && ch.schemaEncoding === "jsonschema" && JSON.parse(ch.schema).type === "object"),
          "advertised: the MCAP export's channels, JSON with JSON Schema", JSON.stringify(topics));
    await waitFor(() => bad.closed && big.closed, 10000, "the bad clients closed");
    check(bad.code === 1008, "a malformed text message closes that client (1008)", String(bad.code));
    check(big.code === 1009, "an oversize message closes that client (1009)", String(big.code));
    const code = await exited;
    check(code === 0, "the run completes", `exit ${code}: ${out.split("\n").slice(-5).join(" | ")}`);
    // The stalled client reads again only now: what the server sent before it dropped it, then the close.
    stalled.ws._socket.resume();
    await waitFor(() => stalled.closed, 15000, "the stalled client's close");
    const record = JSON.parse(fs.readFileSync(path.join(dir, "summary.json"), "utf8"));
    check(stalled.received < a.samples.length && record.foxglove && record.foxglove.clients_dropped === 3,
          "a client that stops reading is dropped mid-run (and the two bad ones)",
          `it got ${stalled.received} messages, the reading client ${a.samples.length} plant samples; ${JSON.stringify(record.foxglove)}`);
    await waitFor(() => a.closed !== null, 5000, "the feed closed at the run's end").catch(() => {});
    const ks = a.samples.map((s) => s.k);
    check(ks.every((k, i) => i === 0 || k > ks[i - 1]), "k strictly increases", `${ks.length} samples`);
    const rows = trajectory(path.join(dir, "trajectory.csv"));
    check(ks.length === rows.length, "the reading client got every recorded sample (it kept receiving)", `${ks.length} of ${rows.length}`);
    const byK = new Map(rows.map((r) => [r.k, r]));
    const tail = a.samples.slice(-20);
    const same = tail.filter((s) => byK.has(s.k) && ["t", "q", "qdot", "current_applied", "tau_dis"].every((f) => s[f] === byK.get(s.k)[f]));
    check(same.length === tail.length && tail.every((s) => s.ns === BigInt(Math.round(s.t * 1e9))),
          "the last samples equal trajectory.csv bit for bit, log time t_k", `${same.length} of ${tail.length}`);
  } finally {
    clearTimeout(bound);
    if (run.exitCode === null) run.kill("SIGTERM");
  }
  process.exit(summary());
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
