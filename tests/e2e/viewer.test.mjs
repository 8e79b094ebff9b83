// The mission viewer in a real headless Chromium against the real server on
// a free loopback port. Screenshots go to test-output/ at the project root.
//
//   cargo test --no-run && (cd tests/e2e && npm ci && npm test)
//
// AUV_PLANNER_BIN selects the server binary (default target/debug/auv-planner);
// CHROMIUM the browser (default /usr/bin/chromium).

import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { mkdirSync, readFileSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { launchBrowser, near, pixelAtCell, root, startServer, streamText, viewerPage } from "./helpers.mjs";

const out = join(root, "test-output");
mkdirSync(out, { recursive: true });

let server, base, browser;

before(async () => {
  ({ child: server, base } = await startServer());
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  server?.kill("SIGTERM");
});

async function openViewer(at = base) {
  return viewerPage(browser, at);
}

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
  for (const [key, digits] of [["expanded_nodes", 0], ["path_length_m", 2], ["turning_points", 0], ["turning_angle_deg", 2], ["travel_time_s", 1], ["energy_kj", 2]]) {
    for (const r of api.results) {
      // The cell holds the API's number, and shows it rounded in its unit.
      const cell = page.locator(`#metrics tr[data-metric="${key}"] td[data-planner="${r.planner}"]`);
      assert.equal(Number(await cell.getAttribute("data-value")), r.metrics[key], `${key} of ${r.planner}`);
      assert.ok((await cell.innerText()).startsWith(r.metrics[key].toFixed(digits)), `${key} of ${r.planner} reads ${await cell.innerText()}`);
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
  const lengths = await page.locator('#metrics tr[data-metric="path_length_m"] td[data-planner]').evaluateAll((els) => els.map((e) => Number(e.dataset.value)));
  assert.ok(Math.abs(lengths[0] - lengths[1]) < 1e-9, `${lengths}`);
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
  // The band is the server's configuration space, asked for once planned.
  await page.waitForFunction(() => {
    const b = window.viewer.S.band;
    return b.builtFor === `${b.version}:${b.clearance_m}`;
  });
  const { pixels, ppc, clearance } = await page.evaluate(() => {
    const { pixels, ppc, clearance_m } = window.viewer.S.band;
    return { pixels, ppc, clearance: clearance_m };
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
      recoveries: s.events.filter((e) => e.kind === "recovery_started").length, band: window.viewer.S.band.clearance_m };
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
  // A hull larger than the server allows (its limits: 32 cells of 1 m) is
  // bounded by the input and refused before anything is sent.
  await page.evaluate(() => { window.viewer.S.goal = { x: 5, y: 3 }; });
  assert.equal(await page.getAttribute("#hull-radius", "max"), "32");
  await page.fill("#hull-radius", "50");
  await page.click("#plan");
  await page.waitForFunction(() => /Hull radius must be/.test(document.getElementById("status").innerText));
  assert.match(await page.locator("#status").innerText(), /Hull radius must be from 0 to 32 \(the server plans for a hull and margin of at most 32 cells together: 32 m on this map\); it is 50\./);
  // A server refusal shows its problem document, with the pointer: a
  // request whose current is faster than the server takes.
  await page.fill("#hull-radius", "0");
  await page.evaluate(() => window.viewer.loadRequest({ grid: { rows: ["......", "......"] }, start: { x: 0, y: 0 }, goal: { x: 5, y: 1 }, current: { uniform: { x: 9, y: 0 } } }));
  await page.click("#plan");
  await page.waitForFunction(() => /\/current/.test(document.getElementById("status").innerText));
  assert.match(await page.locator("#status").innerText(), /at \/current/);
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

// ---------- the operator's console ----------

/** Whether a start or goal marker shows at its cell: its colour on a ring around the label. */
async function markerVisible(page, cell, hex) {
  const samples = await page.evaluate(([cx, cy]) => {
    const { S } = window.viewer;
    const g = document.getElementById("map").getContext("2d");
    const x = S.view.ox + (cx + 0.5) * S.view.scale, y = S.view.oy + (cy + 0.5) * S.view.scale;
    // Inside the disc (radius max(0.45 cell, 5 px)), outside the letter.
    const r = 0.8 * Math.max(0.45 * S.view.scale, 5);
    return [...Array(8).keys()].map((i) => Array.from(g.getImageData(Math.round(x + r * Math.cos(i * Math.PI / 4)), Math.round(y + r * Math.sin(i * Math.PI / 4)), 1, 1).data.slice(0, 3)));
  }, [cell.x, cell.y]);
  return samples.filter((rgb) => near(rgb, hex)).length >= 3;
}

/** Waits until the live mission has its plan and at least `n` states. */
async function missionUnderway(page, n = 3) {
  await page.waitForFunction((k) => {
    const s = window.viewer.S.session;
    return s && s.plan && s.samples.length >= k;
  }, n, { timeout: 30000 });
}

test("the heading plot stays continuous across ±π, and every plot has axes or says it is waiting", async () => {
  const { page, errors } = await openViewer();
  // Before any mission: every plot says so.
  for (const id of ["heading-plot", "cte-plot", "speed-plot"]) {
    assert.equal(await page.getAttribute(`#${id}`, "data-state"), "empty", id);
  }
  // Heading west along a corridor: the raw heading flips between +π and −π.
  const rows = [];
  for (let y = 0; y < 9; y++) rows.push(y === 0 || y === 8 ? "@".repeat(40) : "." .repeat(40));
  await page.evaluate((r) => window.viewer.loadRequest({ grid: { rows: r }, start: { x: 37, y: 4 }, goal: { x: 2, y: 4 }, start_heading_rad: 3.0 }), rows);
  await page.selectOption("#speed", "0");
  await page.click("#simulate");
  await page.waitForFunction(() => window.viewer.S.session && window.viewer.S.session.summary, null, { timeout: 60000 });
  const r = await page.evaluate(() => {
    const s = window.viewer.S.session;
    const samples = s.samples.all();
    const raw = samples.map((p) => p.heading_rad);
    const { actual, planned } = window.viewer.headingSeries(samples);
    const jump = (xs) => Math.max(...xs.slice(1).map((v, i) => Math.abs(v - xs[i])));
    return { positive: raw.some((h) => h > 3), negative: raw.some((h) => h < -3), rawJump: jump(raw), actualJump: jump(actual),
      plannedJump: jump(planned), gap: Math.max(...actual.map((a, i) => Math.abs(a - planned[i]))) };
  });
  assert.ok(r.positive && r.negative, `the raw heading crosses ±π: ${JSON.stringify(r)}`);
  assert.ok(r.rawJump > 6, "the raw series jumps by 2π");
  assert.ok(r.actualJump < 0.5 && r.plannedJump < 0.5, `plotted series are continuous: ${JSON.stringify(r)}`);
  assert.ok(r.gap < 0.5, `planned and actual stay side by side: ${r.gap}`);
  for (const id of ["heading-plot", "cte-plot", "speed-plot"]) {
    assert.equal(await page.getAttribute(`#${id}`, "data-state"), "drawn", id);
  }
  assert.deepEqual(errors, []);
  await page.close();
});

test("moving obstacles carry their ids, hover shows their details, and one out of view gets an edge marker", async () => {
  const { page, errors } = await openViewer();
  await page.selectOption("#scenario", "crossing-port");
  await page.waitForFunction(() => window.viewer.S.scenario && window.viewer.S.width === 40);
  await page.selectOption("#speed", "1");
  await page.click("#simulate");
  await missionUnderway(page);
  // Zoom in on the vehicle's corner so that the crosser, coming from afar, is out of view.
  await page.evaluate(() => {
    const { S } = window.viewer;
    S.view.scale *= 6; S.view.ox = 0; S.view.oy = -S.view.scale * 6;
    window.viewer.redraw();
  });
  await page.waitForFunction(() => (window.viewer.S.drawnObstacles || []).some((o) => o.id === "crosser-1" && o.onScreen === false));
  const edge = await page.evaluate(() => {
    const o = window.viewer.S.drawnObstacles.find((x) => x.id === "crosser-1");
    const c = document.getElementById("map");
    const px = c.getContext("2d").getImageData(Math.round(o.edge.x), Math.round(o.edge.y), 1, 1).data;
    return { x: o.edge.x, y: o.edge.y, w: c.width, h: c.height, rgb: Array.from(px.slice(0, 3)) };
  });
  assert.ok(edge.x >= 0 && edge.y >= 0 && edge.x <= edge.w && edge.y <= edge.h, `marker inside the canvas: ${JSON.stringify(edge)}`);
  assert.ok(near(edge.rgb, "#ff5964"), `the edge marker is drawn in the obstacle colour: ${edge.rgb}`);
  // Back to the whole map: the obstacle is on screen, labelled, and hovering it tells its details.
  await page.keyboard.press("0");
  await page.waitForFunction(() => window.viewer.S.drawnObstacles.some((o) => o.id === "crosser-1" && o.onScreen));
  const at = await page.evaluate(() => {
    const o = window.viewer.S.drawnObstacles.find((x) => x.id === "crosser-1");
    const r = document.getElementById("map").getBoundingClientRect();
    return { x: r.left + o.screen.x / devicePixelRatio, y: r.top + o.screen.y / devicePixelRatio };
  });
  await page.click('input[name=mode][value=pan]');
  await page.mouse.move(at.x, at.y);
  await page.waitForFunction(() => !document.getElementById("tip").hidden);
  const tip = await page.locator("#tip").innerText();
  assert.match(tip, /crosser-1/);
  assert.match(tip, /speed 0\.50 m\/s, course \d+°/);
  assert.deepEqual(errors, []);
  await page.close();
});

test("a server that stops is explained in plain words, during a plan and during a mission, with a retry", async () => {
  for (const during of ["plan", "mission"]) {
    const own = await startServer();
    const { page, errors } = await openViewer(own.base);
    if (during === "mission") {
      await page.selectOption("#speed", "1");
      await page.click("#simulate");
      await missionUnderway(page);
    }
    const exited = new Promise((r) => own.child.once("exit", r));
    own.child.kill("SIGTERM");
    if (during === "plan") {
      await exited;
      await page.click("#plan");
      await page.waitForFunction(() => /Cannot reach the server to plan/.test(document.getElementById("status").innerText));
    } else {
      await page.waitForFunction(() => /server is shutting down|server stopped the mission|connection to the server was lost/
        .test(document.getElementById("status").innerText), null, { timeout: 20000 });
      assert.doesNotMatch(await page.locator("#status").innerText(), /^Stopped at/);
      await exited;
    }
    assert.equal(await page.locator("#retry").isVisible(), true, `retry offered (${during})`);
    assert.ok(await page.locator("#status").evaluate((e) => e.classList.contains("error")));
    assert.deepEqual(errors, [], `no uncaught error (${during})`);
    await page.close();
  }
});

test("Space pauses after a click on an edit mode or a checkbox, and S asks before restarting", async () => {
  const { page, errors } = await openViewer();
  await page.selectOption("#speed", "1");
  await page.click("#simulate");
  await missionUnderway(page);
  await page.click('input[name=mode][value=paint]');
  await page.keyboard.press(" ");
  await page.waitForFunction(() => window.viewer.S.session.paused === true);
  assert.equal(await page.locator("#paused-banner").isVisible(), true);
  assert.equal(await page.isChecked('input[name=mode][value=paint]'), true, "the mode stays chosen");
  await page.click("#show-raw");
  const raw = await page.isChecked("#show-raw");
  await page.keyboard.press(" ");
  await page.waitForFunction(() => window.viewer.S.session.paused === false);
  assert.equal(await page.isChecked("#show-raw"), raw, "Space did not toggle the checkbox");
  assert.equal(await page.locator("#paused-banner").isVisible(), false);
  // S during a run asks first; the session goes on.
  const id = await page.evaluate(() => window.viewer.S.session.id);
  await page.keyboard.press("s");
  assert.match(await page.locator("#status").innerText(), /press S again within 3 s to restart/);
  assert.equal(await page.evaluate(() => window.viewer.S.session.id), id);
  assert.deepEqual(errors, []);
  await page.close();
});

test("loading a scenario mid-run leaves nothing of the old one on screen", async () => {
  const { page, errors } = await openViewer();
  await page.selectOption("#speed", "1");
  await page.click("#simulate");
  await missionUnderway(page);
  await page.waitForFunction(() => document.querySelectorAll("#log li").length > 0 || document.getElementById("mode-badge").innerText);
  assert.notEqual(await page.locator("#mode-badge").innerText(), "");
  // Choosing a scenario loads it at once.
  await page.selectOption("#scenario", "overtaking");
  await page.waitForFunction(() => window.viewer.S.scenario && window.viewer.S.width === 40 && window.viewer.S.height === 20);
  assert.equal(await page.evaluate(() => window.viewer.S.session), null);
  assert.equal(await page.locator("#log li").count(), 0);
  assert.equal(await page.locator("#mode-badge").innerText(), "");
  assert.equal(await page.locator("#summary tbody tr").count(), 0);
  for (const id of ["#export-json", "#export-csv", "#export-events", "#pause", "#stop"]) {
    assert.equal(await page.isDisabled(id), true, `${id} disabled`);
  }
  assert.equal(await page.getAttribute("#heading-plot", "data-state"), "empty");
  // A map file's name replaces the scenario's in the picker.
  const file = join(out, "picker.map");
  writeFileSync(file, "type octile\nheight 3\nwidth 5\nmap\n.....\n.@@@.\n.....\n");
  await page.setInputFiles("#file", file);
  await page.waitForFunction(() => window.viewer.S.width === 5);
  assert.equal(await page.locator("#scenario option:checked").innerText(), "picker.map");
  // A .scen file is named as what it is not.
  const scen = join(out, "queries.scen");
  writeFileSync(scen, "version 1\n0\tmaze.map\t512\t512\t1\t2\t3\t4\t5.0\n");
  await page.setInputFiles("#file", scen);
  await page.waitForFunction(() => /Cannot read queries\.scen/.test(document.getElementById("status").innerText));
  assert.match(await page.locator("#status").innerText(), /MovingAI \.map file, a ROS map \(\.yaml with its image\), a bathymetry \(\.asc\), a plan or simulation request/);
  assert.deepEqual(errors, []);
  await page.close();
});

test("exports: both CSV files parse, and the JSON record replays through /api/v1/simulate to the same summary", async () => {
  const { parse } = await import("csv-parse/sync");
  const { page, errors } = await openViewer();
  await page.selectOption("#scenario", "overtaking");
  await page.waitForFunction(() => window.viewer.S.scenario && window.viewer.S.height === 20);
  await page.selectOption("#speed", "1");
  await page.click("#simulate");
  await missionUnderway(page, 5);
  // The operator's changes: a moving obstacle and a static cell, then full speed to the end.
  await page.evaluate(() => {
    const { S } = window.viewer;
    const send = (m) => S.session.ws.send(JSON.stringify(m)) || true;
    S.session.injected.push({ id: "op-1", position_m: { x: 30.5, y: 4.25 }, velocity_mps: { x: -0.3, y: 0.35 }, radius_m: 0.5, appear_at_s: null });
    send({ type: "add_obstacle", id: "op-1", position_m: { x: 30.5, y: 4.25 }, velocity_mps: { x: -0.3, y: 0.35 }, radius_m: 0.5 });
    S.session.dropped.push({ cells: [{ x: 30, y: 15 }], at_s: null, applied: [] });
    send({ type: "add_static", cells: [{ x: 30, y: 15 }] });
    send({ type: "set_time_scale", time_scale: 0 });
  });
  await page.waitForFunction(() => window.viewer.S.session.summary, null, { timeout: 60000 });
  const { record, trajectory, events } = await page.evaluate(() => {
    const s = window.viewer.S.session;
    return { record: window.viewer.missionRecord(s), trajectory: window.viewer.trajectoryCsv(s), events: window.viewer.eventsCsv(s) };
  });
  const t = parse(trajectory, { columns: true });
  assert.equal(t.length, record.trajectory.length);
  assert.deepEqual(Object.keys(t[0]).slice(0, 3), ["t_s", "x_m", "y_m"]);
  assert.ok(t.every((row) => Number.isFinite(Number(row.x_m)) && !/e-|\.\d{7,}/.test(row.x_m)), "numbers rounded to 6 decimals");
  const e = parse(events, { columns: true });
  assert.equal(e.length, record.events.length);
  assert.ok(e.some((row) => row.kind === "obstacle_added" && row.obstacle_id === "op-1"));
  assert.ok(e.some((row) => row.kind === "static_added" && row.cells === "30:15"));
  assert.ok(e.filter((row) => row.kind === "encounter").every((row) => row.encounter_kind && Number(row.cpa_distance_m) >= 0));
  // The record holds what a replay needs.
  for (const key of ["request", "plan", "parameters", "trajectory", "obstacle_tracks", "events", "summary"]) assert.ok(key in record, key);
  assert.ok(record.request.obstacles.some((o) => o.id === "op-1" && o.appear_at_s > 0));
  assert.ok(record.request.static_events.some((x) => x.cells.some((c) => c.x === 30 && c.y === 15)));
  const res = await fetch(base + "/api/v1/simulate", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(record.request) });
  assert.equal(res.status, 200, await res.clone().text());
  const replay = await res.json();
  const r6 = (v) => Math.round(v * 1e6) / 1e6;
  for (const key of ["total_time_s", "distance_travelled_m", "min_clearance_m", "max_cross_track_error_m", "turning_angle_deg"]) {
    assert.equal(r6(replay.summary[key]), record.summary[key], key);
  }
  for (const key of ["encounters", "replans", "stalls", "end_reason", "reached_goal"]) assert.equal(replay.summary[key], record.summary[key], key);
  assert.deepEqual(errors, []);
  await page.close();
});

test("the legend never covers start or goal, at 600, 1024 and 1920 px; screenshots", async () => {
  for (const [width, height] of [[600, 900], [1024, 700], [1280, 800], [1920, 1080]]) {
    const page = await browser.newPage({ viewport: { width, height } });
    const errors = [];
    page.on("pageerror", (e) => errors.push(e.message));
    await page.goto(base + "/");
    await page.waitForFunction(() => window.viewer && window.viewer.S.width > 0, null, { timeout: 15000 });
    const boxes = await page.evaluate(() => {
      const r = (id) => document.getElementById(id).getBoundingClientRect().toJSON();
      return { map: r("map"), legend: r("legend"), tracking: r("heading-plot") };
    });
    const overlap = !(boxes.legend.top >= boxes.map.bottom || boxes.legend.bottom <= boxes.map.top ||
      boxes.legend.left >= boxes.map.right || boxes.legend.right <= boxes.map.left);
    assert.equal(overlap, false, `legend outside the map at ${width}: ${JSON.stringify(boxes)}`);
    const { S } = { S: await page.evaluate(() => ({ start: window.viewer.S.start, goal: window.viewer.S.goal })) };
    assert.ok(await markerVisible(page, S.start, "#3ddc97"), `start visible at ${width}`);
    assert.ok(await markerVisible(page, S.goal, "#ff9f1c"), `goal visible at ${width}`);
    if (width <= 600) assert.ok(boxes.map.height >= 420, `the map is ${boxes.map.height} px tall at ${width}`);
    if (width >= 1920) assert.ok(boxes.tracking.bottom <= height, `tracking plots above the fold at ${width}: ${boxes.tracking.bottom}`);
    if ([600, 1280, 1920].includes(width)) await page.screenshot({ path: join(out, `viewer-${width}.png`) });
    assert.deepEqual(errors, []);
    await page.close();
  }
});

test("no path: the metrics table says so and why, without a change column", async () => {
  const { page, errors } = await openViewer();
  await page.selectOption("#scenario", "paper-20x20");
  await page.waitForFunction(() => window.viewer.S.scenario && window.viewer.S.width === 20);
  await page.fill("#hull-radius", "2.5");
  await page.click("#plan");
  await page.waitForFunction(() => window.viewer.S.plan);
  const cells = await page.locator("#metrics td.nopath").allInnerTexts();
  assert.equal(cells.length, 2, cells.join(" | "));
  for (const c of cells) assert.match(c, /^no path \(too narrow for the hull: /);
  assert.equal(await page.locator("#metrics th", { hasText: "change" }).count(), 0);
  assert.equal(await page.locator("#metrics td", { hasText: "%" }).count(), 0);
  // Both planners with the very same path: said under the table.
  await page.fill("#hull-radius", "0");
  await page.evaluate(() => window.viewer.loadRequest({ grid: { rows: [".........."] }, start: { x: 0, y: 0 }, goal: { x: 9, y: 0 } }));
  await page.click("#plan");
  await page.waitForFunction(() => window.viewer.S.plan, null, { timeout: 5000 }).catch(async (e) => {
    throw new Error(`${e.message}; status: ${await page.locator("#status").innerText()}`);
  });
  assert.match(await page.locator("#same-path").innerText(), /classic A\* and improved A\* found the same path/);
  // Planning time is not judged better or worse.
  assert.equal(await page.locator('#metrics tr[data-metric="planning_time_ms"] td.better, #metrics tr[data-metric="planning_time_ms"] td.worse').count(), 0);
  assert.deepEqual(errors, []);
  await page.close();
});

test("charts: a bathymetry shades depth with a colour bar, the cursor reads position and depth, a zone drawn by clicking is gone around, and the route exports as GeoJSON and QGC", async () => {
  const { page, errors } = await openViewer();
  const asc = join(root, "tests", "data", "bathymetry", "aegean_etopo5.asc");
  await page.fill("#min-depth", "50");
  await page.fill("#chart-resolution", "4000");
  await page.setInputFiles("#file", asc);
  await page.waitForFunction(() => window.viewer.S.chart && window.viewer.S.chart.depth);
  const info = await page.evaluate(() => {
    const { S } = window.viewer;
    return { w: S.width, h: S.height, res: S.resolution, georef: S.chart.georef, max: S.chart.maxDepth };
  });
  assert.equal(info.res, 4000);
  assert.equal(info.georef.projection, "transverse_mercator");
  assert.ok(info.max > 2000, `deepest ${info.max} m`);
  assert.equal(await page.locator("#depth-bar").isVisible(), true);
  assert.equal(await page.locator("#depth-min").innerText(), "50 m");
  // Land is tan, deep water dark blue: find a land cell and the deepest one.
  const cells = await page.evaluate(() => {
    const { S } = window.viewer, d = S.chart.depth;
    let land = -1, deep = 0;
    // The deepest cell away from the edges, where the scale bar and labels are.
    const middle = (i) => { const x = i % S.width, y = Math.floor(i / S.width); return x > S.width / 4 && x < S.width * 3 / 4 && y > S.height / 4 && y < S.height * 3 / 4; };
    for (let i = 0; i < d.length; i++) { if (land < 0 && d[i] < -200 && middle(i)) land = i; if (middle(i) && !(d[i] <= d[deep])) deep = i; }
    return { land: { x: land % S.width, y: Math.floor(land / S.width) }, deep: { x: deep % S.width, y: Math.floor(deep / S.width) } };
  });
  assert.ok(near(await pixelAtCell(page, cells.land.x, cells.land.y), "#b59a6a"), "land is tan");
  const deepRgb = await pixelAtCell(page, cells.deep.x, cells.deep.y);
  assert.ok(deepRgb[2] > deepRgb[0] + 60, `deep water is blue: ${deepRgb}`);
  // The cursor over Athens's cell reads its position (within a cell) and says it is land.
  const athens = await page.evaluate(() => {
    const { S, geoAt } = window.viewer;
    // Search the cell whose centre's position is nearest Athens (37.98 N, 23.73 E).
    let best = null;
    for (let y = 0; y < S.height; y++) for (let x = 0; x < S.width; x++) {
      const g = geoAt({ x: x + 0.5, y: y + 0.5 });
      const d = Math.hypot(g.lat - 37.98, (g.lon - 23.73) * Math.cos(0.663));
      if (!best || d < best.d) best = { x, y, d };
    }
    return best;
  });
  assert.ok(athens.d < 0.04, `nearest cell centre ${athens.d}° away`);
  const box = await page.locator("#map").boundingBox();
  const screen = await page.evaluate(([x, y]) => window.viewer.toScreen({ x: x + 0.5, y: y + 0.5 }), [athens.x, athens.y]);
  const dpr = await page.evaluate(() => devicePixelRatio);
  await page.mouse.move(box.x + screen.x / dpr, box.y + screen.y / dpr);
  const readout = await page.locator("#cursor").innerText();
  assert.match(readout, /3[78]\.\d{5}° N, 23\.\d{5}° E · land \d+ m high/);
  assert.match(readout, /x \d+\.\d{2} m, y \d+\.\d{2} m/);
  // The scale bar is in kilometres on a 1000 km map.
  assert.ok((await page.evaluate(() => window.viewer.S.scaleBar.metres)) >= 1000);
  // Start in the Saronic Gulf's deep water, goal north of Heraklion, then plan.
  const ends = await page.evaluate(() => {
    const { S, geoAt } = window.viewer;
    const nearest = (lat, lon) => {
      let best = null;
      for (let y = 0; y < S.height; y++) for (let x = 0; x < S.width; x++) {
        if (S.blocked[y * S.width + x]) continue;
        const g = geoAt({ x: x + 0.5, y: y + 0.5 });
        const d = Math.hypot(g.lat - lat, g.lon - lon);
        if (!best || d < best.d) best = { x, y, d };
      }
      return { x: best.x, y: best.y };
    };
    S.start = nearest(37.7, 23.6); S.goal = nearest(35.45, 25.15);
    return { start: S.start, goal: S.goal };
  });
  await page.check("#planner-improved_astar").catch(() => {});
  await page.click("#plan");
  await page.waitForFunction(() => window.viewer.S.plan && /Planned/.test(document.getElementById("status").innerText));
  const direct = await page.evaluate(() => window.viewer.S.plan.results.map((r) => r.geodesic_length_m));
  assert.ok(direct.every((l) => l > 250000 && l < 400000), `${direct}`);
  // Draw a no-go zone across the middle of the route by clicking its corners.
  await page.check("input[name=mode][value=zone]");
  const mid = { x: (ends.start.x + ends.goal.x) / 2, y: (ends.start.y + ends.goal.y) / 2 };
  const corner = async (dx, dy, dbl = false) => {
    const p = await page.evaluate(([x, y]) => window.viewer.toScreen({ x, y }), [mid.x + dx, mid.y + dy]);
    const at = [box.x + p.x / dpr, box.y + p.y / dpr];
    if (dbl) await page.mouse.dblclick(...at); else await page.mouse.click(...at);
  };
  await corner(-6, -6); await corner(6, -6); await corner(6, 6); await corner(-6, 6, true);
  assert.equal(await page.evaluate(() => window.viewer.S.zones.length), 1);
  assert.equal(await page.evaluate(() => window.viewer.S.zones[0].length), 4);
  const request = await page.evaluate(() => window.viewer.planRequest());
  assert.equal(request.no_go.type, "MultiPolygon");
  const ring = request.no_go.coordinates[0][0];
  assert.equal(ring.length, 5);
  assert.deepEqual(ring[0], ring[4]);
  assert.ok(ring.every(([lon, lat]) => lon > 22 && lon < 28.5 && lat > 35 && lat < 41), "positions are [lon, lat]");
  assert.ok(request.grid.georef && request.grid.rows.length === info.h);
  await page.click("#plan");
  await page.waitForFunction(() => window.viewer.S.plan && /Planned/.test(document.getElementById("status").innerText));
  // No waypoint and no leg of any route enters the zone (in cells, on screen).
  const inZone = await page.evaluate(() => {
    const { S } = window.viewer, ring = S.zones[0];
    const inside = (p) => {
      let c = false;
      for (let i = 0, j = ring.length - 1; i < ring.length; j = i++) {
        const a = ring[i], b = ring[j];
        if ((a.y > p.y) !== (b.y > p.y) && p.x < a.x + ((p.y - a.y) / (b.y - a.y)) * (b.x - a.x)) c = !c;
      }
      return c;
    };
    let hits = 0;
    for (const r of S.plan.results) {
      for (let k = 0; k + 1 < r.path.length; k++) {
        const a = r.path[k], b = r.path[k + 1];
        for (let t = 0; t <= 1; t += 0.01) if (inside({ x: a.x + 0.5 + (b.x - a.x) * t, y: a.y + 0.5 + (b.y - a.y) * t })) hits++;
      }
    }
    return hits;
  });
  assert.equal(inZone, 0);
  const around = await page.evaluate(() => window.viewer.S.plan.results.map((r) => r.geodesic_length_m));
  around.forEach((l, i) => assert.ok(l > direct[i], `${l} > ${direct[i]}`));
  await page.screenshot({ path: join(out, "viewer-bathymetry.png") });
  // Exports: GeoJSON and a QGC mission at 20 m.
  assert.equal(await page.locator("#export-geojson").isEnabled(), true);
  const [geo] = await Promise.all([page.waitForEvent("download"), page.click("#export-geojson")]);
  const fc = JSON.parse(await streamText(await geo.createReadStream()));
  assert.equal(fc.type, "FeatureCollection");
  assert.equal(fc.features[0].geometry.type, "LineString");
  const [lon0, lat0] = fc.features[0].geometry.coordinates[0];
  assert.ok(lon0 > 23 && lon0 < 24 && lat0 > 37 && lat0 < 38, `${lon0}, ${lat0}`);
  await page.fill("#qgc-depth", "20");
  const [qgc] = await Promise.all([page.waitForEvent("download"), page.click("#export-qgc")]);
  assert.match(qgc.suggestedFilename(), /\.plan$/);
  const mission = JSON.parse(await streamText(await qgc.createReadStream()));
  assert.equal(mission.fileType, "Plan");
  assert.ok(mission.mission.items.every((it) => it.command === 16 && it.frame === 3 && it.params[6] === -20));
  assert.deepEqual(errors, []);
  await page.close();
});

test("charts: a ROS map opens from its YAML and image together, and the cursor reads map-frame metres", async () => {
  const { page, errors } = await openViewer();
  const dir = join(root, "tests", "data", "ros");
  await page.setInputFiles("#file", [join(dir, "tb3_sandbox.yaml"), join(dir, "tb3_sandbox.pgm")]);
  await page.waitForFunction(() => window.viewer.S.chart && window.viewer.S.chart.kind === "ros_map");
  const s = await page.evaluate(() => ({ w: window.viewer.S.width, h: window.viewer.S.height, res: window.viewer.S.resolution, origin: window.viewer.S.chart.origin_m }));
  assert.equal(s.res, 0.05);
  assert.deepEqual([s.w, s.h], [384, 384]);
  // The south-west corner of the image is the YAML's origin.
  const yaml = readFileSync(join(dir, "tb3_sandbox.yaml"), "utf8");
  const origin = yaml.match(/origin:\s*\[([^\]]+)\]/)[1].split(",").map(Number);
  assert.ok(Math.abs(s.origin.x_m - origin[0]) < 1e-9 && Math.abs(s.origin.y_m - origin[1]) < 1e-9);
  // The cursor at the centre of cell (10, 383) (the bottom row) reads origin + (10.5, 0.5) cells.
  const box = await page.locator("#map").boundingBox();
  const dpr = await page.evaluate(() => devicePixelRatio);
  const p = await page.evaluate(() => window.viewer.toScreen({ x: 10.5, y: 383.5 }));
  await page.mouse.move(box.x + p.x / dpr, box.y + p.y / dpr);
  const readout = await page.locator("#cursor").innerText();
  const m = readout.match(/cell \((\d+), (\d+)\) · x (-?\d+\.\d+) m, y (-?\d+\.\d+) m/);
  assert.ok(m, readout);
  const [cx, cy] = [Number(m[1]), Number(m[2])];
  assert.ok(Math.abs(Number(m[3]) - (origin[0] + (cx + 0.5) * 0.05)) <= 0.05 && Math.abs(Number(m[4]) - (origin[1] + (383 - cy + 0.5) * 0.05)) <= 0.05, readout);
  // A YAML alone says what is missing.
  await page.setInputFiles("#file", join(dir, "tb3_sandbox.yaml"));
  await page.waitForFunction(() => /choose the YAML and the image together/.test(document.getElementById("status").innerText));
  assert.deepEqual(errors, []);
  await page.close();
});

test("charts: a request with a bathymetry and a no-go zone opens with its zone drawn, and plans with it", async () => {
  const { page, errors } = await openViewer();
  const esri = readFileSync(join(root, "tests", "data", "bathymetry", "aegean_etopo5.asc"), "utf8");
  const zone = { type: "Polygon", coordinates: [[[24.0, 36.3], [24.7, 36.3], [24.7, 36.9], [24.0, 36.9], [24.0, 36.3]]] };
  const file = join(out, "aegean-request.json");
  writeFileSync(file, JSON.stringify({
    grid: { bathymetry: { esri_ascii: esri, min_depth_m: 50, resolution_m: 4000 } },
    start: { lat: 37.2, lon: 24.3 }, goal: { lat: 36.0, lon: 24.4 }, no_go: zone,
  }));
  await page.setInputFiles("#file", file);
  await page.waitForFunction(() => window.viewer.S.chart && (window.viewer.S.loadedZoneRings || []).length === 1);
  // The zone's corners land where the lattice puts those positions, and back.
  const check = await page.evaluate(() => {
    const { S, geoAt } = window.viewer;
    return S.loadedZoneRings[0].map((p) => geoAt(p));
  });
  zone.coordinates[0].forEach(([lon, lat], i) => {
    assert.ok(Math.abs(check[i].lat - lat) < 1e-6 && Math.abs(check[i].lon - lon) < 1e-6, `${i}: ${JSON.stringify(check[i])}`);
  });
  // Endpoints given as positions sit on the cells under them.
  const ends = await page.evaluate(() => [window.viewer.S.start, window.viewer.S.goal].map((c) => window.viewer.geoAt({ x: c.x + 0.5, y: c.y + 0.5 })));
  const res = 4000 / 111000;
  assert.ok(Math.abs(ends[0].lat - 37.2) < res && Math.abs(ends[0].lon - 24.3) < res * 1.3, JSON.stringify(ends[0]));
  assert.ok(Math.abs(ends[1].lat - 36.0) < res && Math.abs(ends[1].lon - 24.4) < res * 1.3, JSON.stringify(ends[1]));
  const request = await page.evaluate(() => window.viewer.planRequest());
  assert.deepEqual(request.no_go, zone);
  await page.click("#plan");
  await page.waitForFunction(() => window.viewer.S.plan && /Planned|No path/.test(document.getElementById("status").innerText));
  assert.match(await page.locator("#status").innerText(), /Planned/);
  // The straight line from start to goal crosses the zone; every route goes round it.
  const crossings = await page.evaluate(() => {
    const { S, geoAt } = window.viewer;
    const inside = ({ lat, lon }) => lon > 24.0 && lon < 24.7 && lat > 36.3 && lat < 36.9;
    return S.plan.results.map((r) => {
      let hits = 0;
      for (let k = 0; k + 1 < r.path.length; k++) {
        const a = r.path[k], b = r.path[k + 1];
        for (let t = 0; t <= 1; t += 0.01) if (inside(geoAt({ x: a.x + 0.5 + (b.x - a.x) * t, y: a.y + 0.5 + (b.y - a.y) * t }))) hits++;
      }
      return hits;
    });
  });
  assert.deepEqual(crossings, [0, 0]);
  assert.deepEqual(errors, []);
  await page.close();
});

test("currents: a scenario's current is drawn as arrows thinned to the zoom with a speed scale, and the plan minimises time in it", async () => {
  const { page, errors } = await openViewer();
  await page.selectOption("#scenario", "channel-crossing");
  await page.waitForFunction(() => window.viewer.S.current && window.viewer.S.width === 60);
  assert.equal(await page.locator("#current-bar").isVisible(), true);
  assert.equal(await page.locator("#current-max").innerText(), "0.80 m/s");
  assert.equal(await page.locator("#objective").inputValue(), "time");
  // Arrows only in the band (columns 24..36 carry the current; bilinear
  // ramps one cell wide beyond them), fewer when zoomed out.
  const counts = await page.evaluate(() => {
    const { S, redraw } = window.viewer;
    const at = [];
    for (const scale of [S.view.scale, S.view.scale / 2]) {
      S.view.scale = scale;
      redraw();
      at.push(S.drawnArrows);
    }
    return at;
  });
  assert.ok(counts[0] > 0 && counts[1] > 0 && counts[1] < counts[0], JSON.stringify(counts));
  await page.screenshot({ path: join(out, "viewer-currents.png") });
  // The plan request carries the current and the objective; travel times
  // and energies fill the metrics table.
  const request = await page.evaluate(() => window.viewer.planRequest());
  assert.equal(request.options.objective, "time");
  assert.ok(request.current && request.current.grid, JSON.stringify(Object.keys(request)));
  await page.click("#plan");
  await page.waitForFunction(() => window.viewer.S.plan && /Planned/.test(document.getElementById("status").innerText));
  const timed = await page.evaluate(() => window.viewer.S.plan.results.map((r) => r.metrics.travel_time_s));
  for (const r of await page.evaluate(() => window.viewer.S.plan.results)) {
    const shown = await page.locator(`#metrics tr[data-metric="travel_time_s"] td[data-planner="${r.planner}"]`).getAttribute("data-value");
    assert.equal(Number(shown), r.metrics.travel_time_s);
  }
  // The distance objective's routes take longer in this current.
  await page.selectOption("#objective", "distance");
  await page.click("#plan");
  await page.waitForFunction((t) => window.viewer.S.plan && window.viewer.S.plan.results[0].metrics.travel_time_s !== t[0], timed);
  const straight = await page.evaluate(() => window.viewer.S.plan.results.map((r) => r.metrics.travel_time_s));
  straight.forEach((t, i) => assert.ok(t > timed[i], `${t} s against ${timed[i]} s`));
  assert.deepEqual(errors, []);
  await page.close();
});

test("an hour-long mission at top speed keeps the page's buffers and heap bounded, and the page responsive", async () => {
  const { page, errors } = await openViewer();
  await page.evaluate(() => {
    // A vehicle too slow to arrive, sixteen still obstacles far off: an
    // hour at 10 Hz is 36 000 states, as fast as the server makes them,
    // each listing the sixteen (a page that cannot keep up is sent fewer:
    // the server drops states for a slow reader, never events).
    const rows = Array.from({ length: 30 }, () => ".".repeat(60));
    const obstacles = Array.from({ length: 16 }, (_, i) => ({
      id: `far-${i}`, position_m: { x: 57.5, y: 1.5 + 1.75 * i }, velocity_mps: { x: 0, y: 0 }, radius_m: 0.3 }));
    return window.viewer.loadRequest({ grid: { rows }, start: { x: 1, y: 15 }, goal: { x: 50, y: 15 },
      vehicle: { max_surge_mps: 0.001 }, obstacles, max_time_s: 3600, stall_time_s: 3600 });
  });
  await page.selectOption("#speed", "0");
  await page.click("#simulate");
  // The longest gap between animation frames while the states pour in.
  await page.evaluate(() => {
    window.frameGaps = [];
    let last = performance.now();
    const frame = (t) => {
      window.frameGaps.push(t - last);
      last = t;
      if (!(window.viewer.S.session && window.viewer.S.session.summary)) requestAnimationFrame(frame);
    };
    requestAnimationFrame(frame);
  });
  await page.waitForFunction(() => window.viewer.S.session && window.viewer.S.session.summary, null, { timeout: 180000 }).catch(async (e) => {
    throw new Error(`${e.message}: ${JSON.stringify(await page.evaluate(() => ({ t: window.viewer.S.session && window.viewer.S.session.t_s, status: document.getElementById("status").innerText })))} ${errors}`);
  });
  const r = await page.evaluate(() => {
    const s = window.viewer.S.session;
    // What the page holds, not what the collector has yet to free.
    window.gc();
    return {
      end: s.summary.end_reason, total: s.summary.total_time_s, newest: s.vehicle.t_s, states: s.states, samples: s.samples.length, trail: s.trail.length,
      track: s.obstacleTrack.length, firstT: s.samples.col("t_s", 0), lastT: s.samples.col("t_s", s.samples.length - 1),
      heap: performance.memory.usedJSHeapSize, gap: Math.max(...window.frameGaps),
    };
  });
  console.log(`long mission: ${r.states} states; kept ${r.samples} samples, ${r.trail} trail points, ` +
    `${r.track} obstacle points; heap ${(r.heap / 1048576).toFixed(1)} MiB; longest frame gap ${r.gap.toFixed(0)} ms`);
  assert.equal(r.end, "timeout");
  // Every state is kept (in columns: an hour at 10 Hz is 36 000 samples),
  // the trail and the obstacle tracks stay within their bounds.
  assert.ok(r.states > 20000, `${r.states} states`);
  assert.equal(r.samples, r.states);
  assert.ok(r.trail <= 20000 && r.track <= 50000, JSON.stringify(r));
  // Thinned, not cut: the kept samples run from the first state to the
  // newest, at the end of the hour.
  assert.ok(r.total > 3599, `mission of ${r.total} s`);
  assert.equal(r.firstT, 0);
  assert.equal(r.lastT, r.newest);
  assert.ok(r.lastT > 3500, `last sample at ${r.lastT} s`);
  // Kept whole, the obstacle tracks alone (576 000 points) would
  // take about 60 MB.
  assert.ok(r.heap < 24 * 1048576, `heap ${r.heap} bytes`);
  assert.ok(r.gap < 1500, `the page froze for ${r.gap} ms`);
  assert.deepEqual(errors, []);
  await page.close();
});

