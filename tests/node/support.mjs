// What the node tests of tests/mcap and tests/foxglove share: their command-line arguments, the
// ok/FAIL lines they print, and their npm packages — pinned by each test's own package-lock.json
// and installed by `npm ci` into `prefix` when missing or when the lock file changed (never
// another version, never a download of a browser or a binary: --ignore-scripts).
import fs from "node:fs";
import path from "node:path";
import { spawnSync } from "node:child_process";
import { createRequire } from "node:module";

export function arg(name) {
  const i = process.argv.indexOf(name);
  if (i < 0 || i + 1 >= process.argv.length) throw new Error(`missing ${name}`);
  return process.argv[i + 1];
}

// check(ok, what, detail) prints one line and counts; summary() prints the totals and gives the exit code.
export function checker() {
  const c = { passed: 0, failed: 0 };
  c.check = (ok, what, detail = "") => {
    if (ok) c.passed++;
    else c.failed++;
    console.log(`${ok ? "ok  " : "FAIL"} ${what}${detail ? ": " + detail : ""}`);
  };
  c.summary = () => {
    console.log(`${c.passed} passed, ${c.failed} failed`);
    return c.failed ? 1 : 0;
  };
  return c;
}

// The test's packages (its directory `here`: package.json and package-lock.json) under `prefix`;
// `probe` is a path inside node_modules that exists once they are installed. Returns require().
export function pinnedRequire(here, prefix, probe) {
  const lock = fs.readFileSync(path.join(here, "package-lock.json"), "utf8");
  const stamp = path.join(prefix, ".lock-copy");
  if (!fs.existsSync(path.join(prefix, "node_modules", probe)) || !fs.existsSync(stamp) ||
      fs.readFileSync(stamp, "utf8") !== lock) {
    fs.mkdirSync(prefix, { recursive: true });
    for (const f of ["package.json", "package-lock.json"]) fs.copyFileSync(path.join(here, f), path.join(prefix, f));
    console.log(`installing ${probe} into ${prefix} (npm ci)`);
    const r = spawnSync("npm", ["ci", "--prefix", prefix, "--no-audit", "--no-fund", "--ignore-scripts"],
                        { stdio: "inherit", timeout: 300000 });
    if (r.status !== 0) throw new Error(`npm ci of ${probe} failed`);
    fs.writeFileSync(stamp, lock);
  }
  return createRequire(path.join(prefix, "package.json"));
}
