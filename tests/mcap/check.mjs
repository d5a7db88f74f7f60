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
  return { mcap: req("@mcap/core"), crc: req("@foxglove/crc") };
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

async function verify(name, dir, file, { mcap, crc }) {
  const bytes = fs.readFileSync(file);
  const magic = Buffer.from([0x89, 0x4d, 0x43, 0x41, 0x50, 0x30, 0x0d, 0x0a]);
  check(bytes.subarray(0, 8).equals(magic) && bytes.subarray(bytes.length - 8).equals(magic), `${name}: magic at both ends`);
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  };
  const reader = await mcap.McapIndexedReader.Initialize({ readable });  // checks the summary CRC
  check(reader.chunkIndexes.length > 0, `${name}: chunk index`, `${reader.chunkIndexes.length} chunks`);
  const dataCrc = crc.crc32(bytes.subarray(0, Number(reader.dataEndOffset)));
  check(reader.dataSectionCrc === dataCrc, `${name}: data section CRC`, `${reader.dataSectionCrc} vs ${dataCrc}`);
  const stream = new mcap.McapStreamReader({ validateCrcs: true });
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
    if (ex.status === 0) await verify(name, dir, file, libs);
  }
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
