// `doblab export RUN_DIR --mcap FILE` read back by the reference reader (@mcap/core, pinned by
// package-lock.json; installed next to the work directory by `npm ci` when missing):
// magic at both ends, the summary CRC (McapIndexedReader), every chunk's CRC (readMessages and
// McapStreamReader with validateCrcs), the data section CRC recomputed here, the index (the
// reader seeks through chunk and message indexes), and every sample of trajectory.csv in it with
// the same values (the CSV's 17-digit text and the message's JSON number compared as doubles),
// every event, the metadata; for a single-axis simulate, a scenario with faults, a lockstep run
// with timing.csv, and a two-link arm simulated and run over DDS. Bad input: a missing and a torn run directory exit 2
// naming the file.
// usage: node check.mjs --doblab BIN --work DIR
import fs from "node:fs";
import path from "node:path";
import { spawnSync } from "node:child_process";
import { fileURLToPath } from "node:url";
import { arg, checker, pinnedRequire } from "../node/support.mjs";

const here = path.dirname(fileURLToPath(import.meta.url));
const doblab = arg("--doblab");
const work = arg("--work");
fs.rmSync(work, { recursive: true, force: true });
fs.mkdirSync(work, { recursive: true });
const { check, summary: summarize } = checker();

function loadMcap() {
  const req = pinnedRequire(here, path.join(path.dirname(work), "mcap-node"), "@mcap/core");
  const fzstd = req("fzstd");  // zstd chunks (--compression zstd): a decoder independent of libzstd
  const decompressHandlers = { zstd: (data, size) => { const out = fzstd.decompress(data); if (BigInt(out.length) !== size) throw new Error(`zstd: ${out.length} bytes, ${size} declared`); return out; } };
  return { mcap: req("@mcap/core"), crc: req("@foxglove/crc"), decompressHandlers };
}

function doblabRun(args, seconds = 120) {
  return spawnSync(doblab, args, { encoding: "utf8", timeout: seconds * 1000, cwd: work });
}

// trajectory.csv rows as {axis, k, fields: {name: number}} in file order.
function readTrajectory(file) {
  const lines = fs.readFileSync(file, "utf8").split("\n").filter((l) => l.length);
  const header = lines[0].split(",");
  return lines.slice(1).map((l) => {
    const v = l.split(",");
    const row = { axis: 0, fields: {} };
    header.forEach((h, i) => {
      if (h === "axis") row.axis = Number(v[i]);
      else row.fields[h] = Number(v[i]);
    });
    return row;
  });
}

const kPlant = ["t", "q", "qdot", "q_meas", "v_meas", "current_applied", "tau_dis"];
const kController = ["t", "q_ref", "current", "tau_dis_hat", "qdd_des"];

// opts: {compression: the chunks' ("" or "zstd"), linear: a run directory of the linear model
// simulated on its own, whose q every /doblab/predicted message must equal bit for bit}
async function verify(name, dir, file, { mcap, crc, decompressHandlers }, opts = {}) {
  const bytes = fs.readFileSync(file);
  const magic = Buffer.from([0x89, 0x4d, 0x43, 0x41, 0x50, 0x30, 0x0d, 0x0a]);
  check(bytes.subarray(0, 8).equals(magic) && bytes.subarray(bytes.length - 8).equals(magic), `${name}: magic at both ends`);
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  };
  const reader = await mcap.McapIndexedReader.Initialize({ readable, decompressHandlers });  // checks the summary CRC
  check(reader.chunkIndexes.length > 0, `${name}: chunk index`, `${reader.chunkIndexes.length} chunks`);
  const compression = opts.compression || "";
  check(reader.chunkIndexes.every((c) => c.compression === compression &&
                                  (compression === "" ? c.compressedSize === c.uncompressedSize : c.compressedSize < c.uncompressedSize)),
        `${name}: chunks ${compression || "uncompressed"}`, reader.chunkIndexes.map((c) => `${c.compression}:${c.compressedSize}/${c.uncompressedSize}`).slice(0, 3).join(" "));
  const dataCrc = crc.crc32(bytes.subarray(0, Number(reader.dataEndOffset)));
  check(reader.dataSectionCrc === dataCrc, `${name}: data section CRC`, `${reader.dataSectionCrc} vs ${dataCrc}`);
  const stream = new mcap.McapStreamReader({ validateCrcs: true, decompressHandlers });
  stream.append(bytes);
  let records = 0;
  for (let r; (r = stream.nextRecord()); ) records++;
  check(stream.done(), `${name}: the stream reader reads every record with valid CRCs`, `${records} records`);

  const byTopic = new Map();
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const topic = reader.channelsById.get(m.channelId).topic;
    if (!byTopic.has(topic)) byTopic.set(topic, []);
    byTopic.get(topic).push({ logTime: m.logTime, value: JSON.parse(new TextDecoder().decode(m.data)) });
  }
  const rows = readTrajectory(path.join(dir, "trajectory.csv"));
  const axes = Math.max(...rows.map((r) => r.axis)) + 1;
  let mismatches = 0, first = "";
  for (let a = 0; a < axes; a++) {
    const prefix = axes === 1 ? "/doblab/" : `/doblab/joint${a}/`;
    const mine = rows.filter((r) => r.axis === a);
    const plant = byTopic.get(prefix + "plant") || [], ctl = byTopic.get(prefix + "controller") || [];
    if (plant.length !== mine.length || ctl.length !== mine.length) {
      mismatches++;
      first ||= `${prefix}: ${plant.length}/${ctl.length} messages for ${mine.length} rows`;
      continue;
    }
    mine.forEach((r, i) => {
      const p = plant[i].value, c = ctl[i].value;
      const same = p.k === r.fields.k && c.k === r.fields.k && kPlant.every((f) => p[f] === r.fields[f]) &&
                   kController.every((f) => c[f] === r.fields[f]) &&
                   plant[i].logTime === BigInt(Math.round(r.fields.t * 1e9));
      if (!same) {
        mismatches++;
        first ||= `${prefix} k=${r.fields.k}: ${JSON.stringify(p)} ${JSON.stringify(c)}`;
      }
    });
  }
  check(mismatches === 0, `${name}: every sample of trajectory.csv, bit for bit`, first || `${rows.length} rows, ${axes} axis(es)`);
  const events = fs.readFileSync(path.join(dir, "events.jsonl"), "utf8").split("\n").filter((l) => l.length);
  const got = byTopic.get("/doblab/events") || [];
  // read back in log-time order, written in file order: compared as sorted sets of lines
  const want = events.map((l) => JSON.stringify(JSON.parse(l))).sort();
  const have = got.map((m) => JSON.stringify(m.value)).sort();
  check(have.length === want.length && have.every((l, i) => l === want[i]), `${name}: every event`,
        `${have.length} of ${want.length}`);
  if (fs.existsSync(path.join(dir, "timing.csv"))) {
    const timing = fs.readFileSync(path.join(dir, "timing.csv"), "utf8").split("\n").filter((l) => l.length).length - 1;
    check((byTopic.get("/doblab/timing") || []).length === timing, `${name}: every timing row`, `${timing}`);
  }
  check((byTopic.get(axes === 1 ? "/doblab/prediction" : "/doblab/joint0/prediction") || []).length === 1,
        `${name}: the prediction channel`);
  const predicted = byTopic.get("/doblab/predicted") || [];
  if (axes === 1) {
    // The linear model's response, every sample: k 0..n-1 at t_k, the same reference; its q is the
    // linear twin's (simulated on its own), bit for bit.
    const ok = predicted.length === rows.length && predicted.every((m, i) => m.value.k === i &&
        m.value.q_ref === rows[i].fields.q_ref && m.logTime === BigInt(Math.round(m.value.t * 1e9)));
    check(ok, `${name}: /doblab/predicted has every sample`, `${predicted.length} of ${rows.length}`);
    if (opts.linear) {
      const twin = readTrajectory(path.join(opts.linear, "trajectory.csv"));
      const bad = predicted.findIndex((m, i) => !twin[i] || m.value.q !== twin[i].fields.q);
      check(bad < 0 && twin.length === predicted.length, `${name}: /doblab/predicted.q is the linear model's q, bit for bit`,
            bad < 0 ? `${twin.length} samples` : `k=${bad}: ${predicted[bad].value.q} vs ${twin[bad] && twin[bad].fields.q}`);
      const differs = predicted.some((m, i) => m.value.q !== rows[i].fields.q);
      check(differs, `${name}: the prediction is not the observation (friction is outside the linear model)`);
    }
  } else {
    check(predicted.length === 0 && !byTopic.has("/doblab/joint0/predicted"), `${name}: no predicted response for a robot`);
  }
  const meta = new Map();
  for await (const m of reader.readMetadata()) meta.set(m.name, m.metadata);
  const summary = JSON.parse(fs.readFileSync(path.join(dir, "summary.json"), "utf8"));
  check(meta.has("doblab.run") && meta.has("doblab.scenario") &&
        JSON.stringify(JSON.parse(meta.get("doblab.summary").get("json"))) === JSON.stringify(summary),
        `${name}: metadata (run, scenario, summary)`);
  const run = JSON.parse(fs.readFileSync(path.join(dir, "run.json"), "utf8"));
  check(typeof run.scenario_digest === "string" && meta.get("doblab.run").get("scenario_digest") === run.scenario_digest &&
        meta.get("doblab.run").get("command") === run.command, `${name}: the run's identity in the metadata`,
        `${meta.get("doblab.run").get("scenario_digest")} vs ${run.scenario_digest}`);
}

// config/foxglove/*.json: every message path of every panel names a channel of a real export and
// a field of that channel's JSON Schema (the layout would otherwise draw an empty panel).
async function checkLayouts(single, withTiming, arm, { mcap, decompressHandlers }) {
  const channels = new Map();  // topic -> set of fields ("*" for a schema without properties)
  for (const file of [single, withTiming, arm]) {
    const bytes = fs.readFileSync(file);
    const readable = { size: async () => BigInt(bytes.length), read: async (o, l) => bytes.subarray(Number(o), Number(o + l)) };
    const reader = await mcap.McapIndexedReader.Initialize({ readable, decompressHandlers });
    for (const ch of reader.channelsById.values()) {
      const schema = JSON.parse(new TextDecoder().decode(reader.schemasById.get(ch.schemaId).data));
      channels.set(ch.topic, new Set(schema.properties ? Object.keys(schema.properties) : ["*"]));
    }
  }
  const dir = path.join(here, "..", "..", "config", "foxglove");
  const layouts = fs.readdirSync(dir).filter((f) => f.endsWith(".json"));
  check(layouts.includes("doblab.json") && layouts.includes("doblab_arm.json"), "config/foxglove has the layouts", layouts.join(" "));
  for (const f of layouts) {
    const l = JSON.parse(fs.readFileSync(path.join(dir, f), "utf8"));
    const panels = Object.keys(l.configById);
    const inTree = new Set();
    const walk = (n) => (typeof n === "string" ? inTree.add(n) : (walk(n.first), walk(n.second)));
    walk(l.layout);
    check(panels.every((p) => inTree.has(p)) && [...inTree].every((p) => panels.includes(p)),
          `${f}: every panel is in the layout tree and every leaf is a panel`, `${panels.length} panels`);
    const bad = [];
    for (const [id, cfg] of Object.entries(l.configById)) {
      const paths = (cfg.paths || []).map((p) => p.value).concat(cfg.topicPath ? [cfg.topicPath] : []);
      for (const v of paths) {
        const dot = v.indexOf(".", v.lastIndexOf("/"));
        const topic = dot < 0 ? v : v.slice(0, dot), field = dot < 0 ? null : v.slice(dot + 1);
        const fields = channels.get(topic);
        if (!fields || (field && !fields.has(field) && !fields.has("*"))) bad.push(`${id}: ${v}`);
      }
    }
    check(bad.length === 0, `${f}: every message path names an exported channel and field`, bad.join(", ") || "ok");
  }
}

async function main() {
  const libs = loadMcap();
  const cases = [
    ["fig6", ["simulate", "fig6_regulation", "--set", "duration=0.3"]],
    ["latency-spike", ["simulate", "latency_spike"]],
    ["lockstep-run", ["run", "fig5", "--set", "duration=0.2", "--set", `network.domain=${40 + (process.pid % 150)}`]],
    ["arm", ["simulate", "arm_pick_place"]],
    // the arm over DDS: per joint records, no timing.csv (each joint's timing is in summary.json)
    ["arm-run", ["run", "arm_pick_place", "--set", `network.domain=${40 + ((process.pid + 1) % 150)}`]],
    ["simulate-mcap", ["simulate", "fig5", "--set", "duration=0.2"], true],  // simulate --mcap, not export
  ];
  // fig6's linear part simulated on its own (dashboard/prediction.hpp: friction off; fig6 has no
  // current limit, encoder, jitter or loss): what /doblab/predicted must hold.
  const linear = path.join(work, "fig6-linear");
  const lin = doblabRun(["simulate", "fig6_regulation", "--set", "duration=0.3", "--set", "plant.disturbance.friction.coulomb=0",
                         "--set", "plant.disturbance.friction.viscous=0", "--out", linear]);
  check(lin.status === 0, "fig6's linear twin simulated", lin.stderr);
  for (const [name, args, inline] of cases) {
    const dir = path.join(work, name), file = path.join(work, `${name}.mcap`);
    const made = doblabRun([...args, "--out", dir, ...(inline ? ["--mcap", file] : [])], 180);
    if (made.status !== 0) {
      check(false, `${name}: doblab ${args[0]}`, made.stderr + made.stdout);
      continue;
    }
    const ex = inline ? made : doblabRun(["export", dir, "--mcap", file]);
    check(ex.status === 0 && fs.existsSync(file), `${name}: ${inline ? "simulate --mcap" : "doblab export"}`,
          ex.stderr.trim() || ex.stdout.trim().split("\n").pop());
    if (ex.status === 0) await verify(name, dir, file, libs, name === "fig6" ? { linear } : {});
  }
  // zstd chunks: read back through an independent decoder (fzstd), every check as above.
  const zfile = path.join(work, "fig6-zstd.mcap");
  const z = doblabRun(["export", path.join(work, "fig6"), "--mcap", zfile, "--compression", "zstd"]);
  check(z.status === 0, "fig6: doblab export --compression zstd", z.stderr.trim());
  if (z.status === 0) {
    await verify("fig6-zstd", path.join(work, "fig6"), zfile, libs, { compression: "zstd", linear });
    check(fs.statSync(zfile).size < fs.statSync(path.join(work, "fig6.mcap")).size / 2, "fig6: zstd at least halves the file",
          `${fs.statSync(zfile).size} vs ${fs.statSync(path.join(work, "fig6.mcap")).size} bytes`);
  }
  const badz = doblabRun(["export", path.join(work, "fig6"), "--mcap", zfile, "--compression", "lz5"]);
  check(badz.status === 2 && badz.stderr.includes("--compression"), "an unknown --compression exits 2 naming it", badz.stderr.trim());
  await checkLayouts(path.join(work, "fig6.mcap"), path.join(work, "lockstep-run.mcap"), path.join(work, "arm.mcap"), libs);
  const missing = doblabRun(["export", path.join(work, "nope"), "--mcap", path.join(work, "x.mcap")]);
  check(missing.status === 2 && missing.stderr.includes("nope: not a directory"), "a missing run exits 2 naming it",
        missing.stderr.trim());
  const torn = path.join(work, "torn");
  fs.cpSync(path.join(work, "fig6"), torn, { recursive: true });
  fs.appendFileSync(path.join(torn, "events.jsonl"), '{"k": 3, "kind": "fau');
  const t = doblabRun(["export", torn, "--mcap", path.join(work, "torn.mcap")]);
  check(t.status === 2 && t.stderr.includes("events.jsonl:") && t.stderr.includes("torn"), "a torn events.jsonl exits 2 naming it",
        t.stderr.trim());
  check(!fs.existsSync(path.join(work, "torn.mcap")), "a failed export leaves no file");
  process.exit(summarize());
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
