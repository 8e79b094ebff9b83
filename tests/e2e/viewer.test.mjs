// The mission viewer in a real headless Chromium against the real server on
// a free loopback port. Screenshots go to test-output/ at the project root.
//
//   cargo build && (cd tests/e2e && npm ci && npm test)
//
// AUV_PLANNER_BIN selects the server binary (default target/debug/auv-planner);
// CHROMIUM the browser (default /usr/bin/chromium).

import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { spawn } from "node:child_process";
import { mkdirSync, writeFileSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";

const root = join(dirname(fileURLToPath(import.meta.url)), "..", "..");
const out = join(root, "test-output");
mkdirSync(out, { recursive: true });

let server, base, browser;

/** Starts the server on port 0 and reads the address it bound from its log. */
function startServer(extra = []) {
  const bin = process.env.AUV_PLANNER_BIN || join(root, "target", "debug", "auv-planner");
  const child = spawn(bin, ["serve", "--addr", "127.0.0.1:0", ...extra], { env: { ...process.env, NO_COLOR: "1", RUST_LOG: "info" } });
  return new Promise((resolve, reject) => {
    let log = "";
    const timer = setTimeout(() => reject(new Error(`the server did not start:\n${log}`)), 15000);
    const onData = (chunk) => {
      log += chunk.toString();
      const m = log.replace(/\x1b\[[0-9;]*m/g, "").match(/listening addr=(127\.0\.0\.1:\d+)/);
      if (m) { clearTimeout(timer); resolve({ child, base: `http://${m[1]}` }); }
    };
    child.stdout.on("data", onData);
    child.stderr.on("data", onData);
    child.on("exit", (code) => reject(new Error(`the server exited with ${code}:\n${log}`)));
  });
}

before(async () => {
  ({ child: server, base } = await startServer());
  browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
});

after(async () => {
  await browser?.close();
  server?.kill("SIGTERM");
});

async function openViewer(at = base) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  await page.goto(at + "/");
  await page.waitForFunction(() => window.viewer && window.viewer.S.width > 0, null, { timeout: 15000 });
  return { page, errors };
}

/** The RGB of the map canvas at a cell centre. */
async function pixelAtCell(page, x, y) {
  return page.evaluate(([cx, cy]) => {
    const { S } = window.viewer;
    const c = document.getElementById("map");
    const px = Math.round(S.view.ox + (cx + 0.5) * S.view.scale), py = Math.round(S.view.oy + (cy + 0.5) * S.view.scale);
    return Array.from(c.getContext("2d").getImageData(px, py, 1, 1).data.slice(0, 3));
  }, [x, y]);
}

const near = (rgb, hex) => {
  const want = [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
  return rgb.every((v, i) => Math.abs(v - want[i]) <= 40);
};

test("a preset plans and the table shows the REST API's numbers; both paths are drawn", async () => {
  const { page, errors } = await openViewer();
  await page.selectOption("#scenario", "paper-30x30");
  await page.click("#load-scenario");
  await page.waitForFunction(() => window.viewer.S.scenario && window.viewer.S.width === 30);
  await page.click("#plan");
  await page.waitForFunction(() => window.viewer.S.plan);
  // The same request straight to the API.
  const body = await page.evaluate(async () => {
    const { S } = window.viewer;
    const rows = [];
    for (let y = 0; y < S.height; y++) { let r = ""; for (let x = 0; x < S.width; x++) r += S.blocked[y * S.width + x] ? "@" : "."; rows.push(r); }
    return { grid: { rows }, start: S.start, goal: S.goal, resolution_m: S.resolution, options: { allow_corner_cutting: false } };
  });
  const res = await fetch(base + "/api/v1/plan", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
  assert.equal(res.status, 200);
  const api = await res.json();
  for (const [key, digits] of [["expanded_nodes", 0], ["path_length_m", 2], ["turning_points", 0], ["turning_angle_deg", 2]]) {
    for (const r of api.results) {
      const shown = await page.locator(`#metrics tr[data-metric="${key}"] td[data-planner="${r.planner}"]`).innerText();
      assert.equal(shown, r.metrics[key].toFixed(digits), `${key} of ${r.planner}`);
    }
  }
  // Pixels on each path's interior cells carry the path's colour.
  const colours = { astar: "#f5b700", improved_astar: "#c04cfd" };
  for (const r of api.results) {
    const raw = r.path.length > 2 ? r.path : r.raw_path;
    const hits = [];
    for (const c of r.raw_path.slice(1, -1)) if (near(await pixelAtCell(page, c.x, c.y), colours[r.planner])) hits.push(c);
    if (r.planner === "astar") assert.ok(hits.length >= r.raw_path.length / 2, `classic A* drawn on ${hits.length} of ${r.raw_path.length} cells`);
    else {
      // The smoothed path runs between its waypoints: check the waypoint cells.
      let drawn = 0;
      for (const c of raw.slice(1, -1)) if (near(await pixelAtCell(page, c.x, c.y), colours[r.planner])) drawn++;
      assert.ok(drawn >= 1, "improved A* is drawn at its waypoints");
    }
  }
  await page.screenshot({ path: join(out, "planned.png") });
  assert.deepEqual(errors, []);
  await page.close();
});

test("the planners offered are the server's; each one chosen gets a column, a legend entry and its own colour", async () => {
  const { page, errors } = await openViewer();
  await page.selectOption("#scenario", "paper-30x30");
  await page.click("#load-scenario");
  await page.waitForFunction(() => window.viewer.S.scenario && window.viewer.S.width === 30);
  const listed = await (await fetch(base + "/api/v1/planners")).json();
  const offered = await page.locator("#planners input[data-planner]").evaluateAll((els) => els.map((e) => [e.dataset.planner, e.checked]));
  assert.deepEqual(offered, listed.planners.map((p) => [p.name, p.default]));
  await page.check('#planners input[data-planner="jps"]');
  await page.check('#planners input[data-planner="theta_star"]');
  await page.uncheck('#planners input[data-planner="improved_astar"]');
  await page.click("#plan");
  await page.waitForFunction(() => window.viewer.S.plan && /Planned with/.test(document.getElementById("status").textContent));
  const results = await page.evaluate(() => window.viewer.S.plan.results.map((r) => r.planner));
  assert.deepEqual(results, ["astar", "jps", "theta_star"]);
  const columns = await page.locator("#metrics thead th[data-planner]").evaluateAll((els) => els.map((e) => e.dataset.planner));
  assert.deepEqual(columns, results);
  const legend = await page.locator("#legend-planners [data-planner]").evaluateAll((els) => els.map((e) => e.dataset.planner));
  assert.deepEqual(legend, results);
  // JPS's optimal length equals classic A*'s, in the table.
  const lengths = await page.locator('#metrics tr[data-metric="path_length_m"] td[data-planner]').allInnerTexts();
  assert.equal(lengths[0], lengths[1]);
  // Theta*'s any-angle path is drawn in its own colour at its waypoints.
  const theta = await page.evaluate(() => window.viewer.S.plan.results[2].path);
  const swatch = await page.locator('#legend-planners [data-planner="theta_star"] i').evaluate((e) => getComputedStyle(e).backgroundColor);
  const rgb = swatch.match(/\d+/g).slice(0, 3).map(Number);
  const hex = "#" + rgb.map((v) => v.toString(16).padStart(2, "0")).join("");
  let drawn = 0;
  for (const c of theta.slice(1, -1)) if (near(await pixelAtCell(page, c.x, c.y), hex)) drawn++;
  assert.ok(theta.length <= 2 || drawn >= 1, `theta_star drawn at ${drawn} of ${theta.length - 2} waypoints`);
  await page.screenshot({ path: join(out, "planners.png") });
  assert.deepEqual(errors, []);
  await page.close();
});

test("a simulation runs to the goal and an obstacle injected by drag produces an encounter", async () => {
  const { page, errors } = await openViewer();
  await page.selectOption("#scenario", "crossing-port");
  await page.click("#load-scenario");
  await page.waitForFunction(() => window.viewer.S.width === 40);
  // No scenario obstacle: the encounter must come from the one injected here.
  await page.evaluate(() => { window.viewer.S.scenario.obstacles = []; });
  await page.selectOption("#speed", "10");
  await page.click("#simulate");
  await page.waitForFunction(() => window.viewer.S.session && window.viewer.S.session.vehicle, null, { timeout: 15000 });
  // Drag from a point on the path ahead of the vehicle, towards it (head-on).
  await page.check("input[name=mode][value=inject]");
  const at = await page.evaluate(() => {
    const { S } = window.viewer;
    const c = document.getElementById("map").getBoundingClientRect();
    const toPx = (x, y) => ({ x: c.left + (S.view.ox + x * S.view.scale) / devicePixelRatio, y: c.top + (S.view.oy + y * S.view.scale) / devicePixelRatio });
    const vx = S.session.vehicle.x_m;
    return { from: toPx(vx + 14, 10.5), to: toPx(vx + 12.8, 10.5) };
  });
  await page.mouse.move(at.from.x, at.from.y);
  await page.mouse.down();
  await page.mouse.move(at.to.x, at.to.y, { steps: 4 });
  await page.mouse.up();
  await page.waitForTimeout(1500);
  await page.screenshot({ path: join(out, "simulating.png") });
  await page.waitForFunction(() => window.viewer.S.session.summary, null, { timeout: 60000 });
  const log = await page.locator("#log").innerText();
  assert.match(log, /encounter with user-1: head-on/);
  assert.match(log, /goal reached/);
  assert.equal(await page.evaluate(() => window.viewer.S.session.summary.reached_goal), true);
  assert.match(await page.locator("#summary").innerText(), /Distance travelled/);
  await page.screenshot({ path: join(out, "simulated.png") });
  assert.deepEqual(errors, []);
  await page.close();
});

/**
 * Pixels (`ppc` a cell side) in free cells whose centre is nearer than `r`
 * cells to a blocked square or to the map's edge, by brute force.
 */
function bandOracle(rows, r, ppc) {
  const H = rows.length, W = rows[0].length, blocked = [];
  rows.forEach((row, y) => [...row].forEach((ch, x) => ch !== "." && blocked.push([x, y])));
  let n = 0;
  for (let py = 0; py < H * ppc; py++) {
    for (let px = 0; px < W * ppc; px++) {
      if (rows[Math.floor(py / ppc)][Math.floor(px / ppc)] !== ".") continue;
      const cx = (px + 0.5) / ppc, cy = (py + 0.5) / ppc;
      let d = Math.min(cx, cy, W - cx, H - cy);
      for (const [bx, by] of blocked) {
        const dx = Math.max(bx - cx, cx - bx - 1, 0), dy = Math.max(by - cy, cy - by - 1, 0);
        d = Math.min(d, Math.hypot(dx, dy));
      }
      if (d < r) n++;
    }
  }
  return n;
}

test("the hull's no-go band is shaded, a hull that does not fit is explained, and stalls are marked", async () => {
  const { page, errors } = await openViewer();
  await page.selectOption("#scenario", "rooms-and-doors");
  await page.click("#load-scenario");
  await page.waitForFunction(() => window.viewer.S.width === 40);
  // Plan for the default vehicle: radius 0.4 m, margin 0.1 m.
  await page.fill("#hull-radius", "0.4");
  await page.fill("#hull-margin", "0.1");
  await page.click("#plan");
  await page.waitForFunction(() => /Planned with both planners for a hull/.test(document.getElementById("status").textContent));
  const rows = await page.evaluate(() => window.viewer.S.scenario.grid.rows);
  const { pixels, ppc, clearance } = await page.evaluate(() => {
    const { pixels, ppc, clearance } = window.viewer.S.band;
    return { pixels, ppc, clearance };
  });
  assert.equal(clearance, 0.5);
  assert.equal(ppc, 8);
  assert.equal(pixels, bandOracle(rows, 0.5, ppc));
  await page.screenshot({ path: join(out, "hull-band.png") });
  // Half a metre along a wall is shaded, the middle of a room is not (looked
  // at with the paths hidden).
  const clear = await page.evaluate(() => window.viewer.S.plan.results.map((r) => r.metrics.min_clearance_m));
  await page.evaluate(() => { window.viewer.S.plan = null; window.viewer.redraw(); });
  const at = (x, y) => page.evaluate(([x, y]) => {
    const { S } = window.viewer;
    const c = document.getElementById("map");
    return Array.from(c.getContext("2d").getImageData(Math.round(S.view.ox + x * S.view.scale), Math.round(S.view.oy + y * S.view.scale), 1, 1).data.slice(0, 3));
  }, [x, y]);
  assert.equal(rows[2][9], ".");
  const beside = await at(9.75, 2.5), outside = await at(9.3, 2.5), open = await at(5.5, 5.5);
  assert.ok(near(open, "#d6e2ec"), `open water ${open}`);
  assert.ok(near(outside, "#d6e2ec"), `0.7 m from the wall ${outside}`);
  assert.ok(beside[2] < open[2] - 60 && beside[0] >= open[0], `0.25 m from the wall ${beside}`);
  // Both paths keep the hull clear.
  for (const c of clear) assert.ok(c >= 0.5 - 1e-9, `${c}`);
  // A 4 m wide hull fits no door: the page says why, in the server's words.
  await page.fill("#hull-radius", "2");
  await page.fill("#hull-margin", "0");
  await page.click("#plan");
  await page.waitForFunction(() => /No path for a hull of 2 m/.test(document.getElementById("status").textContent));
  assert.match(await page.locator("#status").innerText(), /too narrow for the hull: it needs 2\.00 m of clearance/);
  await page.screenshot({ path: join(out, "hull-too-narrow.png") });

  // A corridor blocked by a buoy that never moves: the vehicle stalls,
  // recovers once (the replan finds the same corridor), and ends stalled.
  const corridor = ["@".repeat(30), ".".repeat(30), ".".repeat(30), ".".repeat(30), "@".repeat(30)];
  await page.evaluate((rows) => {
    const { S } = window.viewer;
    window.viewer.loadRequest({
      grid: { rows }, start: { x: 2, y: 2 }, goal: { x: 27, y: 2 },
      obstacles: [{ id: "buoy", position_m: { x: 15, y: 2.5 }, velocity_mps: { x: 0, y: 0 }, radius_m: 1.5 }],
      stall_time_s: 3, max_recoveries: 1,
    });
    return S.width;
  }, corridor);
  await page.selectOption("#speed", "0");
  await page.click("#simulate");
  await page.waitForFunction(() => window.viewer.S.session && window.viewer.S.session.summary, null, { timeout: 30000 });
  const run = await page.evaluate(() => {
    const s = window.viewer.S.session;
    return { end: s.summary.end_reason, stalls: s.events.filter((e) => e.kind === "stalled").map((e) => e.position_m),
      recoveries: s.events.filter((e) => e.kind === "recovery_started").length, band: window.viewer.S.band.clearance };
  });
  assert.equal(run.end, "stalled");
  assert.equal(run.stalls.length, 2);
  assert.equal(run.recoveries, 1);
  assert.equal(run.band, 0.5); // the session's own hull: 0.4 m + the default 0.1 m margin
  assert.match(await page.locator("#status").innerText(), /Mission ended: stalled: less than 0\.5 m of progress/);
  assert.equal(await page.locator("#log li.stalled").count(), 2);
  assert.equal(await page.locator("#log li.recovery_started").count(), 1);
  // The marker is drawn where the vehicle stalled, in front of the buoy.
  assert.ok(run.stalls[0].x < 15 - 1.5 - 0.4, `stalled at ${run.stalls[0].x}`);
  await page.evaluate(() => window.viewer.redraw());
  const mark = await page.evaluate(([x, y]) => {
    const { S } = window.viewer;
    const c = document.getElementById("map");
    // Just below the triangle's tip, inside it.
    const px = Math.round(S.view.ox + x * S.view.scale), py = Math.round(S.view.oy + y * S.view.scale - 0.5 * Math.max(0.9, 12 / S.view.scale) * S.view.scale);
    return Array.from(c.getContext("2d").getImageData(px, py, 1, 1).data.slice(0, 3));
  }, [run.stalls[0].x, run.stalls[0].y]);
  assert.ok(near(mark, "#ff9f1c"), `stall marker ${mark}`);
  await page.screenshot({ path: join(out, "stalled.png") });
  assert.deepEqual(errors, []);
  await page.close();
});

test("a MovingAI map file loads, and an invalid request shows the server's error", async () => {
  const { page, errors } = await openViewer();
  const map = "type octile\nheight 4\nwidth 6\nmap\n......\n.@@@@.\n......\n@@@@..\n";
  const file = join(out, "small.map");
  writeFileSync(file, map);
  await page.setInputFiles("#file", file);
  await page.waitForFunction(() => window.viewer.S.width === 6 && window.viewer.S.height === 4);
  assert.match(await page.locator("#status").innerText(), /Loaded small\.map: 6×4/);
  // A goal on a blocked cell is refused before anything is sent.
  await page.evaluate(() => { window.viewer.S.goal = { x: 1, y: 1 }; });
  await page.click("#plan");
  await page.waitForFunction(() => document.getElementById("status").classList.contains("error"));
  assert.match(await page.locator("#status").innerText(), /The goal \(1, 1\) is on a blocked cell: move it to a free one/);
  // A hull larger than the server allows: its problem document, with the pointer.
  await page.evaluate(() => { window.viewer.S.goal = { x: 5, y: 3 }; });
  await page.fill("#hull-radius", "50");
  await page.click("#plan");
  await page.waitForFunction(() => /vehicle_radius_m/.test(document.getElementById("status").innerText));
  const shown = await page.locator("#status").innerText();
  assert.match(shown, /\/options\/vehicle_radius_m/);
  assert.deepEqual(errors, []);
  await page.close();
});

test("a full server says so in plain words, and the page still works on a narrow window", async () => {
  const full = await startServer(["--max-sessions", "0"]);
  try {
    const { page, errors } = await openViewer(full.base);
    await page.click("#simulate");
    await page.waitForFunction(() => /maximum of 0 sessions/.test(document.getElementById("status").textContent), null, { timeout: 15000 });
    assert.ok(await page.locator("#status.error").count());
    await page.setViewportSize({ width: 600, height: 900 });
    await page.click("#plan");
    await page.waitForFunction(() => window.viewer.S.plan);
    assert.ok(await page.locator("#metrics tbody tr").count() >= 5);
    await page.screenshot({ path: join(out, "narrow.png"), fullPage: true });
    assert.deepEqual(errors, []);
    await page.close();
  } finally {
    full.child.kill("SIGTERM");
  }
});

test("a server with a token: the page asks for it once, then plans and runs a live session", async () => {
  const secured = await startServer(["--token", "e2e-s3cret"]);
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    const errors = [];
    page.on("pageerror", (e) => errors.push(e.message));
    await page.goto(secured.base + "/");
    // The scenario list is refused with 401: the token dialog opens.
    await page.waitForSelector("#token-dialog[open]", { timeout: 15000 });
    await page.fill("#token", "wrong");
    await page.click("#token-ok");
    await page.waitForFunction(() => /refused that token/.test(document.getElementById("token-why").textContent), null, { timeout: 15000 });
    await page.fill("#token", "e2e-s3cret");
    await page.click("#token-ok");
    await page.waitForFunction(() => window.viewer && window.viewer.S.width > 0, null, { timeout: 15000 });
    await page.click("#plan");
    await page.waitForFunction(() => window.viewer.S.plan);
    // The session carries the token as a subprotocol and runs to its summary.
    await page.selectOption("#speed", "0");
    await page.click("#simulate");
    await page.waitForFunction(() => window.viewer.S.session && window.viewer.S.session.summary, null, { timeout: 60000 });
    assert.equal(await page.evaluate(() => window.viewer.S.session.ws.protocol), "auv-planner");
    assert.equal(await page.locator("#token-dialog[open]").count(), 0);
    assert.deepEqual(errors, []);
    await page.close();
  } finally {
    secured.child.kill("SIGTERM");
  }
});

test("keyboard planning, exports, and a 1024×1024 map that stays quick to draw", async () => {
  const { page, errors } = await openViewer();
  await page.focus("#map");
  await page.keyboard.press("p");
  await page.waitForFunction(() => window.viewer.S.plan);
  // A short run at full speed, then both exports.
  await page.selectOption("#speed", "0");
  await page.keyboard.press("s");
  await page.waitForFunction(() => window.viewer.S.session && window.viewer.S.session.summary, null, { timeout: 60000 });
  for (const [button, name, check] of [
    ["#export-json", "mission.json", (t) => { const j = JSON.parse(t); return j.trajectory.length > 10 && j.summary.reached_goal; }],
    ["#export-csv", "mission-trajectory.csv", (t) => t.startsWith("t_s,x_m,y_m,heading_rad") && !t.includes("goal_reached")],
    ["#export-events", "mission-events.csv", (t) => t.startsWith("t_s,kind,obstacle_id") && t.includes("goal_reached")],
  ]) {
    const [download] = await Promise.all([page.waitForEvent("download"), page.click(button)]);
    assert.equal(download.suggestedFilename(), name);
    const path = join(out, name);
    await download.saveAs(path);
    const { readFileSync } = await import("node:fs");
    assert.ok(check(readFileSync(path, "utf8")), `${name} content`);
  }
  // A 1024×1024 map from disk: loading and one full redraw.
  const rows = [];
  for (let y = 0; y < 1024; y++) {
    let r = "";
    for (let x = 0; x < 1024; x++) r += (x * 7 + y * 13) % 17 === 0 ? "@" : ".";
    rows.push(r);
  }
  const file = join(out, "big.json");
  writeFileSync(file, JSON.stringify({ grid: { rows }, start: { x: 1, y: 1 }, goal: { x: 1020, y: 1020 } }));
  const loading = Date.now();
  await page.setInputFiles("#file", file);
  await page.waitForFunction(() => window.viewer.S.width === 1024, null, { timeout: 30000 });
  const loadMs = Date.now() - loading;
  // Zooming redraws the whole map: ten wheel steps, each a full redraw, rendered.
  await page.mouse.move(400, 400); // over the map
  const scale = await page.evaluate(() => window.viewer.S.view.scale);
  const zooming = Date.now();
  for (let i = 0; i < 10; i++) await page.mouse.wheel(0, -100);
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => r())));
  const zoomMs = (Date.now() - zooming) / 10;
  assert.ok((await page.evaluate(() => window.viewer.S.view.scale)) > scale * 2, "the wheel zoomed in");
  console.log(`1024×1024 map: loaded in ${loadMs} ms, ${zoomMs.toFixed(1)} ms per zoom step`);
  assert.ok(loadMs < 10000 && zoomMs < 250, `load ${loadMs} ms, zoom step ${zoomMs} ms`);
  assert.deepEqual(errors, []);
  await page.close();
});
