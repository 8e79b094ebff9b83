// The viewer as an operator's console, in headless Chromium against the real
// server: each defect found by driving it (a route not flown, a ghost
// mission, three frames, a page that silently lost states, planners that
// broke a scenario, a misleading table, a maths angle, an export of the
// wrong route, stale state after the server died, a layout that hid things)
// reproduced and checked, and the console features done as a person does
// them, with clicks and keys.

import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { mkdirSync, writeFileSync } from "node:fs";
import { join } from "node:path";
import { launchBrowser, near, pixelAtCell, root, startServer, streamText, viewerPage } from "./helpers.mjs";

let server, base, browser;

before(async () => {
  ({ child: server, base } = await startServer());
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  server?.kill("SIGTERM");
});

/** Loads a scenario by picking it, as a person does, and waits for it. */
async function load(page, id) {
  await page.selectOption("#scenario", id);
  await page.waitForFunction((i) => document.getElementById("status").innerText.startsWith(`Loaded ${i}:`) && window.viewer.S.loadedId === i, id);
}

/** Screen position (CSS pixels on the page) of a point in cell units. */
async function screenAt(page, p) {
  const box = await page.locator("#map").boundingBox();
  const s = await page.evaluate((q) => window.viewer.toScreen(q), p);
  const dpr = await page.evaluate(() => devicePixelRatio);
  return [box.x + s.x / dpr, box.y + s.y / dpr];
}

const running = (page) => page.waitForFunction(() => window.viewer.S.session && window.viewer.S.session.phase === "running" && window.viewer.S.session.samples.length > 2, null, { timeout: 15000 });
const ended = (page, timeout = 120000) => page.waitForFunction(() => window.viewer.S.session && window.viewer.S.session.summary, null, { timeout });

test("defect 1: a running session draws its own route, and the plan made before it is marked as not flown", async () => {
  const { page, errors } = await viewerPage(browser, base);
  await load(page, "paper-30x30-lateral");
  await page.click("#plan");
  await page.waitForFunction(() => window.viewer.S.plan && /Planned/.test(document.getElementById("status").innerText));
  await page.click("#simulate");
  await running(page);
  await page.keyboard.press(" "); // hold it still
  const r = await page.evaluate(() => {
    const { S } = window.viewer;
    return { session: S.session.plan.path, planner: S.session.plan.planner, old: S.plan.results.map((x) => ({ planner: x.planner, path: x.path })), stale: S.plan.stale };
  });
  assert.equal(r.stale, true);
  assert.equal(await page.isVisible("#legend-stale"), true);
  assert.match(await page.locator("#metrics caption").innerText(), /made before the mission started/);
  // Midpoints of the session route's segments that the old plans do not pass
  // near: the session's colour is drawn there, at full strength.
  const distToPath = (p, path) => Math.min(...path.slice(1).map((b, i) => {
    const a = path[i], dx = b.x - a.x, dy = b.y - a.y, L = dx * dx + dy * dy;
    const t = L ? Math.max(0, Math.min(1, ((p.x - a.x) * dx + (p.y - a.y) * dy) / L)) : 0;
    return Math.hypot(p.x - a.x - t * dx, p.y - a.y - t * dy);
  }));
  const own = r.session.slice(1).map((b, i) => ({ x: (r.session[i].x + b.x) / 2, y: (r.session[i].y + b.y) / 2 }))
    .filter((m) => r.old.every((o) => distToPath(m, o.path) > 1.5));
  assert.ok(own.length >= 1, "the session's route differs from the point-robot plan somewhere");
  for (const m of own) {
    const rgb = await pixelAtCell(page, m.x, m.y);
    assert.ok(near(rgb, "#c04cfd"), `the session's route is drawn at (${m.x}, ${m.y}): ${rgb}`);
  }
  // The old plans' own stretches are faint, not in their planner's full colour.
  const colours = { astar: "#f5b700", improved_astar: "#c04cfd" };
  for (const o of r.old) {
    const mids = o.path.slice(1).map((b, i) => ({ x: (o.path[i].x + b.x) / 2, y: (o.path[i].y + b.y) / 2 }))
      .filter((m) => distToPath(m, r.session) > 1.5);
    for (const m of mids) assert.ok(!near(await pixelAtCell(page, m.x, m.y), colours[o.planner]), `${o.planner}'s old route is not drawn as if flown`);
  }
  assert.deepEqual(errors, []);
  await page.close();
});

test("defect 2: a start the server refuses leaves no mission behind, and the inputs are bounded by the server's limits", async () => {
  const strict = await startServer(["--max-obstacles", "0"]);
  try {
    const { page, errors } = await viewerPage(browser, strict.base);
    await load(page, "paper-30x30-lateral");
    const limits = await (await fetch(strict.base + "/api/v1/limits")).json();
    assert.equal(await page.getAttribute("#vehicle-radius", "max"), String(limits.max_clearance_cells * 1));
    assert.equal(await page.getAttribute("#max-time", "max"), String(limits.max_offline_mission_s));
    // Longer than a live mission: Start says so, and points to Run offline.
    await page.fill("#max-time", String(limits.max_mission_s + 1));
    await page.click("#simulate");
    assert.match(await page.locator("#status").innerText(), /A live mission lasts at most 1:00:00 h; .* Run offline/);
    assert.equal(await page.evaluate(() => window.viewer.S.session), null);
    await page.fill("#max-time", "600");
    // Past the bound: said at once, nothing sent, no mission.
    await page.fill("#vehicle-radius", "100");
    await page.click("#simulate");
    assert.match(await page.locator("#status").innerText(), /Vehicle radius must be from 0\.05 to 32 .*; it is 100\./);
    assert.equal(await page.evaluate(() => window.viewer.S.session), null);
    await page.fill("#vehicle-radius", "");
    // The scenario's obstacles are more than this server takes: it refuses.
    await page.click("#simulate");
    await page.waitForFunction(() => document.getElementById("status").classList.contains("error") && /obstacle/.test(document.getElementById("status").innerText));
    assert.equal(await page.isDisabled("#pause"), true);
    assert.equal(await page.isDisabled("#stop"), true);
    await page.keyboard.press(" ");
    assert.equal(await page.isVisible("#paused-banner"), false);
    assert.equal(await page.evaluate(() => window.viewer.S.session), null);
    // The next Start starts at once (no "a mission is running").
    await page.click("#simulate");
    await page.waitForFunction(() => document.getElementById("status").classList.contains("error") && /obstacle/.test(document.getElementById("status").innerText));
    assert.doesNotMatch(await page.locator("#status").innerText(), /mission is running/);
    assert.equal(await page.locator("#alerts li.refused").count() >= 2, true);
    assert.deepEqual(errors, []);
    await page.close();
  } finally { strict.child.kill("SIGTERM"); }
});

test("defect 3: one frame on the page: the axes, the cursor, the trajectory and the exports all count y north from the map's origin", async () => {
  const { page, errors } = await viewerPage(browser, base);
  await load(page, "paper-30x30");
  // Over S at cell (1, 1): 1.5 m east, 28.5 m north of the bottom-left corner.
  await page.mouse.move(...await screenAt(page, { x: 1.5, y: 1.5 }));
  assert.match(await page.locator("#cursor").innerText(), /cell \(1, 1\) · x 1\.50 m, y 28\.50 m/);
  // The y axis's ticks count up from the bottom edge.
  const axes = await page.evaluate(() => ({ ...window.viewer.S.axes, oy: window.viewer.S.view.oy, scale: window.viewer.S.view.scale }));
  assert.equal(axes.frame, "map");
  for (const t of axes.yTicks) assert.ok(Math.abs(t.px - (axes.oy + (30 - t.m) * axes.scale)) < 0.5, `y tick ${t.m} m at ${t.px}`);
  assert.ok(axes.yTicks.length >= 2);
  // The trajectory as exported, from the first sample.
  await page.selectOption("#speed", "0");
  await page.click("#simulate");
  await ended(page);
  const [download] = await Promise.all([page.waitForEvent("download"), page.click("#export-csv")]);
  const csv = (await streamText(await download.createReadStream())).trim().split("\n").map((l) => l.split(","));
  const head = csv[0], first = Object.fromEntries(head.map((h, i) => [h, csv[1][i]]));
  assert.equal(first.frame, "map");
  assert.deepEqual([Number(first.x_m), Number(first.y_m)], [1.5, 28.5]);
  const wire = await page.evaluate(() => window.viewer.S.session.samples.at(0));
  assert.ok(Math.abs(Number(first.heading_rad) + wire.heading_rad) <= 1e-6, `${first.heading_rad} against ${wire.heading_rad}`);
  const [json] = await Promise.all([page.waitForEvent("download"), page.click("#export-json")]);
  const record = JSON.parse(await streamText(await json.createReadStream()));
  assert.match(record.frames.trajectory, /^map: x east, y north/);
  assert.deepEqual([record.trajectory[0].x_m, record.trajectory[0].y_m], [1.5, 28.5]);
  assert.deepEqual(errors, []);
  await page.close();
});

/** The Aegean chart, start in the Saronic Gulf and goal north of Heraklion, typed as positions. */
async function aegean(page) {
  await page.fill("#min-depth", "50");
  await page.setInputFiles("#file", join(root, "tests", "data", "bathymetry", "aegean_etopo5.asc"));
  await page.waitForFunction(() => window.viewer.S.chart && window.viewer.S.chart.depth);
  const ends = await page.evaluate(() => {
    const { S, geoAt } = window.viewer;
    const nearest = (lat, lon) => {
      let best = null;
      for (let y = 0; y < S.height; y++) for (let x = 0; x < S.width; x++) {
        if (S.blocked[y * S.width + x]) continue;
        const g = geoAt({ x: x + 0.5, y: y + 0.5 });
        const d = Math.hypot(g.lat - lat, g.lon - lon);
        if (!best || d < best.d) best = { ...g, d };
      }
      return `${best.lat.toFixed(5)}, ${best.lon.toFixed(5)}`;
    };
    return [nearest(37.7, 23.6), nearest(35.45, 25.15)];
  });
  await page.fill("#start-at", ends[0]);
  await page.fill("#goal-at", ends[1]);
  await page.click("#set-endpoints");
  await page.waitForFunction(() => /Start and goal set/.test(document.getElementById("status").innerText));
}

test("defects 4, 5 and 9: an hour at top speed on a chart stays above 30 fps and its record is complete or says where not; units scale; QGC takes the chosen route and the zones", async () => {
  const { page, errors } = await viewerPage(browser, base);
  await aegean(page);
  await page.click("#plan");
  await page.waitForFunction(() => window.viewer.S.plan && /Planned/.test(document.getElementById("status").innerText));
  // Hundreds of kilometres read in km, hours in h:mm:ss.
  assert.match(await page.locator('#metrics tr[data-metric="path_length_m"] td[data-planner="improved_astar"]').innerText(), /^\d+\.\d{2} km/);
  assert.match(await page.locator('#metrics tr[data-metric="travel_time_s"] td[data-planner="improved_astar"]').innerText(), /^\d+:\d{2}:\d{2} h/);
  // QGC: the improved route by default, the zones as the fence.
  const mid = await page.evaluate(() => { const p = window.viewer.S.plan.results[1].path; return p[Math.floor(p.length / 2)]; });
  await page.check("input[name=mode][value=zone]");
  for (const [dx, dy] of [[-3, -3], [3, -3], [3, 3], [-3, 3]]) await page.mouse.click(...await screenAt(page, { x: mid.x + dx, y: mid.y + dy }));
  await page.keyboard.press("Enter");
  await page.click("#plan");
  await page.waitForFunction(() => window.viewer.S.plan && /Planned/.test(document.getElementById("status").innerText));
  assert.equal(await page.inputValue("#export-route"), "improved_astar");
  const [qgc] = await Promise.all([page.waitForEvent("download"), page.click("#export-qgc")]);
  const mission = JSON.parse(await streamText(await qgc.createReadStream()));
  const improved = await page.evaluate(() => window.viewer.S.plan.results.find((r) => r.planner === "improved_astar").path_geo);
  assert.equal(mission.mission.items.length, improved.length);
  assert.equal(mission.geoFence.polygons.length, 1);
  assert.equal(mission.geoFence.polygons[0].polygon.length, 4);
  assert.equal(mission.geoFence.polygons[0].inclusion, false);
  // An hour at top speed, frames counted while it runs.
  await page.fill("#max-time", "3600");
  await page.selectOption("#speed", "0");
  await page.evaluate(() => {
    window.frames_ = 0; window.t0_ = performance.now();
    const tick = () => { window.frames_++; if (!(window.viewer.S.session && window.viewer.S.session.summary)) requestAnimationFrame(tick); else window.t1_ = performance.now(); };
    requestAnimationFrame(tick);
  });
  await page.click("#simulate");
  await ended(page, 300000);
  const r = await page.evaluate(() => {
    const s = window.viewer.S.session, st = s.samples, n = st.length, every = s.stateEvery;
    const first = st.ticks[0], last = st.ticks[n - 1];
    const expected = Math.floor(last / every) - Math.ceil(first / every) + 1 + (last % every ? 1 : 0);
    return { fps: window.frames_ / ((window.t1_ - window.t0_) / 1000), n, missing: st.missing(), expected, lastT: st.col("t_s", n - 1), total: s.summary.total_time_s, gaps: st.gaps.length };
  });
  console.log(`hour on the Aegean: ${r.fps.toFixed(1)} fps, ${r.n} samples kept, ${r.missing} dropped in ${r.gaps} gaps`);
  assert.ok(r.fps >= 30, `${r.fps.toFixed(1)} fps`);
  assert.equal(r.n + r.missing, r.expected, "every state is kept or counted in a gap");
  assert.equal(r.lastT, r.total, "the record reaches the mission's end");
  const [csvDl] = await Promise.all([page.waitForEvent("download"), page.click("#export-csv")]);
  const lines = (await streamText(await csvDl.createReadStream())).trim().split("\n");
  const missingCol = lines[0].split(",").indexOf("states_missing_before"), rows = lines.slice(1);
  assert.equal(rows.length + rows.reduce((sum, l) => sum + Number(l.split(",")[missingCol]), 0), r.expected);
  if (r.missing) assert.match(await page.locator("#status").innerText(), /dropped \d+ of its states/);
  assert.deepEqual(errors, []);
  await page.close();
});

test("defect 4: states the server drops are marked as gaps on the trail, the plots and the exports, and said", async () => {
  // A queue of one frame: at top speed the server drops states even for a fast page.
  const narrow = await startServer(["--session-queue-frames", "1"]);
  try {
    const { page, errors } = await viewerPage(browser, narrow.base);
    await load(page, "paper-30x30");
    await page.fill("#max-time", "600");
    await page.selectOption("#speed", "0");
    await page.click("#simulate");
    await ended(page);
    const r = await page.evaluate(() => {
      const s = window.viewer.S.session, st = s.samples, n = st.length, every = s.stateEvery;
      const first = st.ticks[0], last = st.ticks[n - 1];
      // Independent of the store's own count: the states of the ticks it spans.
      const expected = Math.floor(last / every) - Math.ceil(first / every) + 1 + (last % every ? 1 : 0);
      let tickGaps = 0, tickMissing = 0;
      for (let i = 1; i < n; i++) if (st.ticks[i] - st.ticks[i - 1] > every) { tickGaps++; tickMissing += Math.floor((st.ticks[i] - st.ticks[i - 1] - 1) / every); }
      return { n, expected, tickGaps, tickMissing, gaps: st.gaps.length, missing: st.missing(), breaks: s.trail.filter((p) => p === null).length,
        plotted: document.getElementById("cte-plot").dataset.gaps };
    });
    console.log(`narrow queue: ${r.n} states kept of ${r.expected}, ${r.gaps} gaps`);
    assert.ok(r.tickGaps > 0, "the server dropped states");
    assert.equal(r.gaps, r.tickGaps);
    assert.equal(r.missing, r.tickMissing);
    assert.equal(r.n + r.missing, r.expected);
    assert.equal(r.plotted, String(r.gaps));
    assert.ok(r.breaks >= 1, "the trail is broken where states are missing");
    assert.match(await page.locator("#status").innerText(), new RegExp(`dropped ${r.missing} of its states: the trail and the trajectory exports have ${r.gaps} gaps?, marked`));
    const [json] = await Promise.all([page.waitForEvent("download"), page.click("#export-json")]);
    const record = JSON.parse(await streamText(await json.createReadStream()));
    assert.equal(record.complete, false);
    assert.equal(record.gaps.length, r.gaps);
    assert.equal(record.gaps.reduce((a, g) => a + g.missing, 0), r.missing);
    assert.deepEqual(errors, []);
    await page.close();
  } finally { narrow.child.kill("SIGTERM"); }
});

test("defect 5: the 296 km Aegean transit runs offline to the goal, and reads in km and hours", async () => {
  // Its run takes longer than the default 30 s deadline on a test build.
  const patient = await startServer(["--simulate-deadline-ms", "180000"]);
  try {
    const { page, errors } = await viewerPage(browser, patient.base);
    await page.fill("#chart-resolution", "4000");
    await aegean(page);
    await page.fill("#max-time", "400000");
    await page.click("#simulate");
    assert.match(await page.locator("#status").innerText(), /A live mission lasts at most 1:00:00 h/);
    await page.click("#run-offline");
    await page.waitForFunction(() => /^Offline: /.test(document.getElementById("status").innerText), null, { timeout: 200000 });
    const status = await page.locator("#status").innerText();
    console.log(status);
    assert.match(status, /^Offline: reached the goal after \d+:\d\d:\d\d h and (29\d|30\d)\.\d\d km \(\d+ % of the ticks on held commands\)\.$/);
    const r = await page.evaluate(() => {
      const s = window.viewer.S.session, st = s.samples;
      return { last: st.col("t_s", st.length - 1), total: s.summary.total_time_s, n: st.length, trail: s.trail.length };
    });
    assert.equal(r.last, r.total);
    assert.ok(r.n > 1000 && r.n <= 20001, `${r.n} samples`);
    assert.match(await page.locator("#summary").innerText(), /Distance travelled\s+29\d\.\d\d km/);
    assert.equal(await page.isDisabled("#export-csv"), false);
    assert.equal(await page.getAttribute("#cte-plot", "data-state"), "drawn");
    assert.deepEqual(errors, []);
    await page.close();
  } finally { patient.child.kill("SIGTERM"); }
});

test("defect 6: planners that cannot serve a currents scenario are turned off with the server's reason, and the rest plan", async () => {
  const { page, errors } = await viewerPage(browser, base);
  await page.check('#planners input[data-planner="jps"]');
  await page.check('#planners input[data-planner="theta_star"]');
  await load(page, "vortex");
  assert.equal(await page.inputValue("#objective"), "time");
  assert.equal(await page.isDisabled('#planners input[data-planner="jps"]'), true);
  assert.match(await page.getAttribute('#planners label:has(input[data-planner="jps"])', "title"), /uniform step costs/);
  await page.click("#plan");
  await page.waitForFunction(() => window.viewer.S.plan && /Planned/.test(document.getElementById("status").innerText));
  assert.deepEqual(await page.evaluate(() => window.viewer.S.plan.results.map((r) => r.planner)), ["astar", "improved_astar", "theta_star"]);
  // Back to distance: JPS plans again.
  await page.selectOption("#objective", "distance");
  assert.equal(await page.isDisabled('#planners input[data-planner="jps"]'), false);
  assert.deepEqual(errors, []);
  await page.close();
});

test("defect 7: with four planners each is compared with a chosen baseline, and the table fits at 1280 and 1920", async () => {
  const { page, errors } = await viewerPage(browser, base);
  await load(page, "paper-30x30");
  await page.check('#planners input[data-planner="jps"]');
  await page.check('#planners input[data-planner="theta_star"]');
  await page.click("#plan");
  await page.waitForFunction(() => window.viewer.S.plan && window.viewer.S.plan.results.length === 4);
  const change = async (planner) => page.locator(`#metrics tr[data-metric="path_length_m"] td[data-planner="${planner}"] .change`).innerText();
  const len = await page.evaluate(() => Object.fromEntries(window.viewer.S.plan.results.map((r) => [r.planner, r.metrics.path_length_m])));
  const pct = (a, b) => `${a > b ? "+" : ""}${(((a - b) / b) * 100).toFixed(1)} %`;
  assert.equal(await page.inputValue("#baseline"), "astar");
  assert.equal(await change("theta_star"), pct(len.theta_star, len.astar));
  await page.selectOption("#baseline", "jps");
  assert.equal(await change("theta_star"), pct(len.theta_star, len.jps));
  assert.equal(await change("astar"), pct(len.astar, len.jps));
  assert.equal(await page.locator('#metrics th[data-planner="jps"] .change').innerText(), "baseline");
  for (const width of [1280, 1920]) {
    await page.setViewportSize({ width, height: 900 });
    const fit = await page.evaluate(() => { const t = document.getElementById("metrics"); return t.scrollWidth <= t.parentElement.clientWidth + 1; });
    assert.ok(fit, `the table fits at ${width}`);
  }
  assert.deepEqual(errors, []);
  await page.close();
});

test("defect 8: an obstacle dragged north has course 000°, as a compass reads it", async () => {
  const { page, errors } = await viewerPage(browser, base);
  await load(page, "paper-30x30");
  await page.click("#simulate");
  await running(page);
  await page.keyboard.press(" ");
  await page.check("input[name=mode][value=inject]");
  await page.mouse.move(...await screenAt(page, { x: 25.5, y: 20.5 }));
  await page.mouse.down();
  await page.mouse.move(...await screenAt(page, { x: 25.5, y: 16.5 }), { steps: 4 });
  await page.mouse.up();
  await page.keyboard.press(" ");
  await page.waitForFunction(() => window.viewer.S.session.obstacles.some((o) => o.id === "user-1"));
  await page.keyboard.press(" ");
  // Drawn where it is now (the frame after the pause).
  await page.waitForFunction(() => (window.viewer.S.drawnObstacles || []).some((o) => o.id === "user-1"));
  const o = await page.evaluate(() => window.viewer.S.drawnObstacles.find((x) => x.id === "user-1").screen);
  const box = await page.locator("#map").boundingBox(), dpr = await page.evaluate(() => devicePixelRatio);
  await page.mouse.move(box.x + o.x / dpr, box.y + o.y / dpr);
  assert.match(await page.locator("#tip").innerText(), /speed \d\.\d\d m\/s, course 000° N/);
  assert.deepEqual(errors, []);
  await page.close();
});

test("defect 10: a killed server shows the link lost, no stale values, and the page reconnects and retries by itself", async () => {
  const first = await startServer();
  const addr = first.base.replace("http://", "");
  let second = null;
  try {
    const { page } = await viewerPage(browser, first.base);
    await load(page, "paper-30x30");
    await page.click("#simulate");
    await running(page);
    first.child.kill("SIGKILL");
    await page.waitForFunction(() => document.getElementById("link").dataset.state !== "live", null, { timeout: 15000 });
    assert.match(await page.locator("#link").innerText(), /link lost since \d\d:\d\d:\d\d/);
    assert.match(await page.locator("#mode-badge").innerText(), /link lost at t = .*state is unknown/);
    assert.doesNotMatch(await page.locator("#mode-badge").innerText(), /tracking/);
    // A load that fails while it is down: the picker keeps what is loaded.
    await page.selectOption("#scenario", "paper-20x20");
    await page.waitForFunction(() => /Cannot reach the server to load paper-20x20/.test(document.getElementById("status").innerText));
    assert.equal(await page.inputValue("#scenario"), "paper-30x30");
    second = await startServer([], addr);
    // Back by itself (no Retry pressed), and the failed load is done.
    await page.waitForFunction(() => document.getElementById("link").dataset.state === "live", null, { timeout: 40000 });
    await page.waitForFunction(() => window.viewer.S.loadedId === "paper-20x20" && window.viewer.S.width === 20, null, { timeout: 10000 });
    await page.close();
  } finally { first.child.kill("SIGKILL"); second?.child.kill("SIGTERM"); }
});

test("defect 11: a long status keeps the legend on screen, the readout covers no axis, + zooms about the centre, and at 900×700 map and Start show together", async () => {
  const { page, errors } = await viewerPage(browser, base);
  await load(page, "paper-30x30");
  await page.evaluate(() => { document.getElementById("status").textContent = "A very long message. ".repeat(30); });
  const legend = await page.locator("#legend").boundingBox();
  assert.ok(legend.y + legend.height <= 800, `legend bottom at ${legend.y + legend.height}`);
  const map = await page.locator("#map").boundingBox(), readout = await page.locator("#readout").boundingBox();
  assert.ok(readout.y >= map.y + map.height - 0.5, "the readout is under the map, not on its axes");
  const centreCell = () => page.evaluate(() => { const { S } = window.viewer, c = document.getElementById("map"); return { x: (c.width / 2 - S.view.ox) / S.view.scale, y: (c.height / 2 - S.view.oy) / S.view.scale }; });
  const before = await centreCell();
  await page.focus("#map");
  await page.keyboard.press("+");
  const after = await centreCell();
  assert.ok(Math.hypot(after.x - before.x, after.y - before.y) < 1e-6, "+ zooms about the centre");
  await page.setViewportSize({ width: 900, height: 700 });
  const start = await page.locator("#simulate").boundingBox(), m = await page.locator("#map").boundingBox();
  assert.ok(start.y >= 0 && start.y + start.height <= 700 && start.x + start.width <= 900, "Start is on screen");
  assert.ok(m.y < 700 && m.height >= 300 && m.x + m.width <= 900, "the map is on screen");
  assert.deepEqual(errors, []);
  await page.close();
});

test("console: follow the vehicle, a ruler, typed endpoints, progress, alerts with acknowledgement, and words for every input", async () => {
  const { page, errors } = await viewerPage(browser, base);
  await load(page, "paper-30x30");
  // Typed endpoints, in map-frame metres.
  await page.fill("#start-at", "1.5, 28.5");
  await page.fill("#goal-at", "27.5, 2.5");
  await page.click("#set-endpoints");
  assert.deepEqual(await page.evaluate(() => [window.viewer.S.start, window.viewer.S.goal]), [{ x: 1, y: 1 }, { x: 27, y: 27 }]);
  await page.fill("#goal-at", "nowhere");
  await page.click("#set-endpoints");
  assert.match(await page.locator("#status").innerText(), /is not a position: type x, y in metres/);
  // A ruler: 10 m due east.
  await page.check("input[name=mode][value=ruler]");
  await page.mouse.move(...await screenAt(page, { x: 2.5, y: 2.5 }));
  await page.mouse.down();
  await page.mouse.move(...await screenAt(page, { x: 12.5, y: 2.5 }), { steps: 5 });
  await page.mouse.up();
  assert.equal(await page.locator("#ruler-readout").innerText(), "10.00 m, bearing 090° E");
  // Follow: the vehicle stays at the centre of the map.
  await page.check("input[name=mode][value=pan]");
  await page.click("#simulate");
  await running(page);
  await page.focus("#map");
  await page.keyboard.press("f");
  await page.waitForFunction(() => window.viewer.S.session.samples.length > 30);
  const off = await page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => {
    const { S, toScreen } = window.viewer, v = S.session.vehicle, c = document.getElementById("map");
    const p = toScreen({ x: v.x_m / S.resolution, y: v.y_m / S.resolution });
    resolve(Math.hypot(p.x - c.width / 2, p.y - c.height / 2));
  })));
  assert.ok(off < 3, `the vehicle is ${off} px from the centre`);
  // Progress: leg, distance to go, share done, ETA.
  const progress = await page.locator("#progress").innerText();
  assert.match(progress, /^leg \d+ of \d+ · \d+\.\d{2} m to go · \d+ % done · ETA /);
  await ended(page);
  await page.waitForFunction(() => /arrived/.test(document.getElementById("progress").innerText));
  assert.match(await page.locator("#progress").innerText(), /100 % done|9\d % done/);
  // Words for the inputs, and a log that speaks.
  assert.equal(await page.getByLabel("margin, metres").getAttribute("id"), "hull-margin");
  assert.equal(await page.getByLabel("hull radius, metres").getAttribute("id"), "hull-radius");
  assert.equal(await page.getAttribute("#log", "aria-live"), "polite");
  assert.equal(await page.getAttribute("#log", "role"), "log");
  assert.deepEqual(errors, []);
  await page.close();
});

test("console: an encounter is alerted until acknowledged, and an injected obstacle can be selected and removed", async () => {
  const { page, errors } = await viewerPage(browser, base);
  await load(page, "paper-30x30-lateral");
  await page.click("#simulate");
  await page.waitForFunction(() => document.querySelectorAll("#alerts li.encounter").length >= 1, null, { timeout: 60000 });
  const open = Number(await page.getAttribute("#alert-count", "data-open"));
  await page.locator("#alerts li.encounter button").first().click();
  assert.equal(Number(await page.getAttribute("#alert-count", "data-open")), open - 1);
  await page.waitForFunction(() => window.viewer.S.session.phase === "running");
  // Inject one, pick it with Select, remove it.
  await page.keyboard.press(" ");
  await page.check("input[name=mode][value=inject]");
  await page.mouse.move(...await screenAt(page, { x: 27.5, y: 27.5 }));
  await page.mouse.down();
  await page.mouse.move(...await screenAt(page, { x: 26.5, y: 27.5 }), { steps: 3 });
  await page.mouse.up();
  await page.keyboard.press(" ");
  await page.waitForFunction(() => window.viewer.S.session.obstacles.some((o) => o.id === "user-1"));
  await page.keyboard.press(" ");
  // Drawn where it is now (the frame after the pause).
  await page.waitForFunction(() => (window.viewer.S.drawnObstacles || []).some((o) => o.id === "user-1"));
  await page.check("input[name=mode][value=select]");
  const o = await page.evaluate(() => window.viewer.S.drawnObstacles.find((x) => x.id === "user-1").screen);
  const box = await page.locator("#map").boundingBox(), dpr = await page.evaluate(() => devicePixelRatio);
  await page.mouse.click(box.x + o.x / dpr, box.y + o.y / dpr);
  await page.click("#remove-obstacle");
  await page.keyboard.press(" ");
  await page.waitForFunction(() => window.viewer.S.session.events.some((e) => e.kind === "obstacle_removed" && e.obstacle_id === "user-1"));
  await page.waitForFunction(() => !window.viewer.S.session.obstacles.some((o) => o.id === "user-1"));
  assert.deepEqual(errors, []);
  await page.close();
});

test("console: zones are selected, reshaped and deleted, painting and zones undo and redo, and the keyboard pans, zooms and places start, goal and corners", async () => {
  const { page, errors } = await viewerPage(browser, base);
  await load(page, "paper-30x30");
  const S = (f) => page.evaluate(f);
  // Paint a stroke, undo it, redo it.
  await page.check("input[name=mode][value=paint]");
  await page.mouse.move(...await screenAt(page, { x: 20.5, y: 3.5 }));
  await page.mouse.down();
  await page.mouse.move(...await screenAt(page, { x: 23.5, y: 3.5 }), { steps: 6 });
  await page.mouse.up();
  const row = () => S(() => [20, 21, 22, 23].map((x) => window.viewer.S.blocked[3 * 30 + x]));
  assert.deepEqual(await row(), [1, 1, 1, 1]);
  await page.focus("#map");
  await page.keyboard.press("Control+z");
  assert.deepEqual(await row(), [0, 0, 0, 0]);
  await page.keyboard.press("Control+y");
  assert.deepEqual(await row(), [1, 1, 1, 1]);
  // A zone by clicks, selected, one corner dragged, deleted, brought back.
  await page.check("input[name=mode][value=zone]");
  for (const [x, y] of [[10, 10], [16, 10], [16, 16], [10, 16]]) await page.mouse.click(...await screenAt(page, { x, y }));
  await page.keyboard.press("Enter");
  assert.equal(await S(() => window.viewer.S.zones.length), 1);
  await page.check("input[name=mode][value=select]");
  await page.mouse.click(...await screenAt(page, { x: 13, y: 13 }));
  assert.equal(await page.isDisabled("#delete-zone"), false);
  await page.mouse.move(...await screenAt(page, { x: 16, y: 16 }));
  await page.mouse.down();
  await page.mouse.move(...await screenAt(page, { x: 19, y: 18 }), { steps: 4 });
  await page.mouse.up();
  const moved = await S(() => window.viewer.S.zones[0][2]);
  assert.ok(Math.abs(moved.x - 19) < 0.2 && Math.abs(moved.y - 18) < 0.2, JSON.stringify(moved));
  await page.focus("#map");
  await page.keyboard.press("Delete");
  assert.equal(await S(() => window.viewer.S.zones.length), 0);
  await page.click("#undo");
  assert.equal(await S(() => window.viewer.S.zones.length), 1);
  assert.ok(Math.abs((await S(() => window.viewer.S.zones[0][2])).x - 19) < 0.2);
  await page.click("#redo");
  assert.equal(await S(() => window.viewer.S.zones.length), 0);
  // Arrows pan by 60 px; + and − zoom about the centre.
  await page.focus("#map");
  const ox = await S(() => window.viewer.S.view.ox);
  await page.keyboard.press("ArrowLeft");
  const dpr = await S(() => devicePixelRatio);
  assert.ok(Math.abs((await S(() => window.viewer.S.view.ox)) - (ox + 60 * dpr)) < 1e-6);
  const scale = await S(() => window.viewer.S.view.scale);
  await page.keyboard.press("-");
  assert.ok(Math.abs((await S(() => window.viewer.S.view.scale)) - scale / 1.25) < 1e-9);
  // The keyboard cursor: the start one cell right, the goal two further,
  // then a zone's corners.
  const before = await S(() => window.viewer.S.start);
  await page.check("input[name=mode][value=start]");
  await page.focus("#map");
  await page.keyboard.press("k");
  await page.keyboard.press("ArrowRight");
  await page.keyboard.press("Enter");
  assert.deepEqual(await S(() => window.viewer.S.start), { x: before.x + 1, y: before.y });
  await page.check("input[name=mode][value=goal]");
  await page.focus("#map");
  for (let i = 0; i < 2; i++) await page.keyboard.press("ArrowRight");
  await page.keyboard.press("Enter");
  assert.deepEqual(await S(() => window.viewer.S.goal), { x: before.x + 3, y: before.y });
  await page.check("input[name=mode][value=zone]");
  await page.focus("#map");
  await page.keyboard.press("ArrowDown"); await page.keyboard.press("Shift+ArrowDown");
  await page.keyboard.press("Enter");
  for (let i = 0; i < 4; i++) await page.keyboard.press("ArrowRight");
  await page.keyboard.press("Enter");
  for (let i = 0; i < 4; i++) await page.keyboard.press("ArrowDown");
  await page.keyboard.press("Enter");
  await page.keyboard.press("z");
  assert.equal(await S(() => window.viewer.S.zones.length), 1);
  assert.equal(await S(() => window.viewer.S.zones[0].length), 3);
  assert.deepEqual(errors, []);
  await page.close();
});

test("a traffic case loads from its file and runs: each contact's role on the map, its estimate's 2σ ellipse, and the COLREG report", async () => {
  const { page, errors } = await viewerPage(browser, base);
  // A /simulate body as `evaluate traffic --dump` writes one: open water,
  // a sensed vessel crossing from starboard on a collision course (we
  // give way), its track ending past the meeting.
  const rows = Array.from({ length: 21 }, () => ".".repeat(60));
  const request = {
    grid: { rows }, start: { x: 2, y: 10 }, goal: { x: 57, y: 10 }, max_time_s: 200,
    obstacles: [{ id: "vessel-1", radius_m: 0.6,
      track: [{ t_s: 0, position_m: { x: 24, y: 35.5 } }, { t_s: 100, position_m: { x: 24, y: -64.5 } }],
      sensing: { position_sigma_m: 0.4, period_s: 1, seed: 5 } }],
  };
  mkdirSync(join(root, "test-output"), { recursive: true });
  const file = join(root, "test-output", "traffic-case-0001.json");
  writeFileSync(file, JSON.stringify(request));
  await page.setInputFiles("#file", file);
  await page.waitForFunction(() => window.viewer.S.width === 60);
  await page.selectOption("#speed", "10");
  await page.click("#simulate");
  // In the encounter: the label names the role, and the estimate's
  // ellipse is drawn where the server puts it.
  await page.waitForFunction(() => {
    const s = window.viewer.S.session;
    return s && s.obstacles.some((o) => o.role === "crossing_give_way" && o.estimate);
  }, null, { timeout: 60000 });
  // Paused, so that what is drawn is what the page holds.
  await page.click("#pause");
  await page.waitForTimeout(400);
  const seen = await page.evaluate(() => {
    const o = window.viewer.S.session.obstacles.find((x) => x.estimate);
    return { role: o.role, e: o.estimate, labels: window.viewer.S.drawnObstacles.map((d) => d.role) };
  });
  assert.equal(seen.role, "crossing_give_way");
  assert.ok(seen.labels.includes("crossing_give_way"), JSON.stringify(seen.labels));
  // Pixels on the ellipse (2σ on its axes about the estimate's centre;
  // metres are cells here) in its colour, about each end of its major
  // axis: over an arc of the curve longer than one of its dashes and the
  // gap after it, since a single point may fall in a gap.
  const [a, b] = [2 * seen.e.sigma_major_m, 2 * seen.e.sigma_minor_m];
  assert.ok(a > 0.3, `2σ = ${a}`);
  const [ca, sa] = [Math.cos(seen.e.sigma_angle_rad), Math.sin(seen.e.sigma_angle_rad)];
  const dashPeriodPx = 8;
  const scale = await page.evaluate(() => window.viewer.S.view.scale);
  // The arc's half-angle about an end: its length there is about b·t.
  const span = Math.min(1.2, (dashPeriodPx / scale / Math.max(b, 1e-3)) * 0.75);
  // The estimate's amber (#ffd166), anti-aliased over the dark water.
  const amber = ([r, g, bl]) => r >= 170 && g >= 140 && bl <= 130 && r - bl >= 70;
  for (const end of [0, Math.PI]) {
    const around = [];
    for (let i = 0; i <= 16; i++) {
      const t = end - span + (2 * span * i) / 16;
      const [u, v] = [a * Math.cos(t), b * Math.sin(t)];
      const x = seen.e.position_m.x + u * ca - v * sa;
      const y = seen.e.position_m.y + u * sa + v * ca;
      around.push(await pixelAtCell(page, x - 0.5, y - 0.5));
    }
    assert.ok(around.some(amber), `no ellipse pixel about its end at ${end} rad: ${JSON.stringify(around)}`);
  }
  await page.click("#pause");
  await ended(page);
  // The report: one row, the role and the verdict the summary carries.
  const summary = await page.evaluate(() => window.viewer.S.session.summary.colreg);
  assert.ok(summary.length >= 1);
  await page.waitForFunction(() => !document.getElementById("colreg").hidden);
  const rowsShown = await page.locator("#colreg tbody tr").allInnerTexts();
  assert.equal(rowsShown.length, summary.length);
  assert.match(rowsShown[0], /vessel-1/);
  assert.match(rowsShown[0], /crossing give way/i);
  assert.match(rowsShown[0], summary[0].complied ? /\byes\b/ : /\bno\b/);
  assert.deepEqual(errors, []);
  await page.close();
});
