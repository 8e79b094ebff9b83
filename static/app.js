// auv-planner mission viewer: draws the grid, both planners' paths and a
// live DWA session; talks to the REST API and the WebSocket of this server.

const $ = (id) => document.getElementById(id);
const canvas = $("map");
const ctx = canvas.getContext("2d");

/** Everything the page shows. */
const S = {
  width: 0, height: 0, resolution: 1,
  blocked: null,          // Uint8Array, 1 = blocked
  start: null, goal: null, // {x, y} cells
  scenario: null,         // the loaded scenario body (obstacles, static events...)
  plan: null,             // the last /plan response
  view: { scale: 10, ox: 0, oy: 0 },
  session: null,          // live session state
  image: null,            // offscreen canvas with one pixel per cell
  band: { clearance: 0, image: null, pixels: 0, ppc: 1, dirty: true }, // the hull's no-go band
};

// ---------- status and errors ----------
function status(text, isError = false) {
  const el = $("status");
  el.textContent = text;
  el.classList.toggle("error", isError);
}

/** Turns a failed response into plain words (problem+json detail). */
async function problemText(res) {
  try {
    const p = await res.json();
    const where = p.pointer ? ` (at ${p.pointer})` : "";
    return `${p.title || res.statusText}: ${p.detail || ""}${where}`;
  } catch {
    return `${res.status} ${res.statusText}`;
  }
}

// ---------- grid ----------
function setGrid(rows, start, goal, resolution = 1) {
  S.height = rows.length;
  S.width = rows[0].length;
  S.resolution = resolution;
  S.blocked = new Uint8Array(S.width * S.height);
  rows.forEach((row, y) => {
    for (let x = 0; x < S.width; x++) S.blocked[y * S.width + x] = "@OTW#".includes(row[x]) ? 1 : 0;
  });
  S.start = start; S.goal = goal; S.plan = null;
  S.band.clearance = 0; S.band.dirty = true;
  endSession();
  rebuildImage();
  fitView();
  renderMetrics();
  draw();
}

function rows() {
  const out = [];
  for (let y = 0; y < S.height; y++) {
    let r = "";
    for (let x = 0; x < S.width; x++) r += S.blocked[y * S.width + x] ? "@" : ".";
    out.push(r);
  }
  return out;
}

/** The grid as an image, one pixel per cell: fast for 1024×1024 maps. */
function rebuildImage() {
  const img = document.createElement("canvas");
  img.width = S.width; img.height = S.height;
  const g = img.getContext("2d");
  const data = g.createImageData(S.width, S.height);
  for (let i = 0; i < S.blocked.length; i++) {
    const v = S.blocked[i] ? [40, 52, 64] : [214, 226, 236];
    data.data.set([v[0], v[1], v[2], 255], i * 4);
  }
  g.putImageData(data, 0, 0);
  S.image = img;
}

function setCell(x, y, blocked) {
  if (x < 0 || y < 0 || x >= S.width || y >= S.height) return;
  if (S.blocked[y * S.width + x] !== (blocked ? 1 : 0)) S.band.dirty = true;
  S.blocked[y * S.width + x] = blocked ? 1 : 0;
  const g = S.image.getContext("2d");
  g.fillStyle = blocked ? "rgb(40,52,64)" : "rgb(214,226,236)";
  g.fillRect(x, y, 1, 1);
}

// ---------- the hull's no-go band ----------
/**
 * Where the hull's centre may not go: the points closer than `r` cells to a
 * blocked square or to the map's edge (the configuration-space obstacles),
 * sampled at `ppc` pixels a cell side. The planner's traversable cells are
 * those whose centre lies outside it. Each blocked cell next to a free one
 * marks the pixels around it; the edge is a strip of its own.
 */
function hullBand(r, ppc) {
  const W = S.width, H = S.height, PW = W * ppc, band = new Uint8Array(PW * H * ppc);
  if (!(r > 0)) return band;
  const freeCell = (x, y) => x >= 0 && y >= 0 && x < W && y < H && !S.blocked[y * W + x];
  const mark = (px, py) => {
    if (freeCell(Math.floor(px / ppc), Math.floor(py / ppc))) band[py * PW + px] = 1;
  };
  // The edge: pixels whose centre is within r of it.
  const e = Math.min(Math.ceil(r * ppc), Math.max(PW, H * ppc));
  for (let py = 0; py < H * ppc; py++) {
    for (let px = 0; px < PW; px++) {
      const inStrip = px < e || py < e || px >= PW - e || py >= H * ppc - e;
      if (!inStrip) { px = PW - e - 1; continue; }
      const cx = (px + 0.5) / ppc, cy = (py + 0.5) / ppc;
      if (Math.min(cx, cy, W - cx, H - cy) < r) mark(px, py);
    }
  }
  const reach = Math.ceil(r * ppc);
  for (let y = 0; y < H; y++) {
    for (let x = 0; x < W; x++) {
      if (!S.blocked[y * W + x]) continue;
      let exposed = false;
      for (let dy = -1; dy <= 1 && !exposed; dy++) for (let dx = -1; dx <= 1; dx++) if (freeCell(x + dx, y + dy)) { exposed = true; break; }
      if (!exposed) continue;
      const x0 = Math.max(0, x * ppc - reach), x1 = Math.min(PW - 1, (x + 1) * ppc + reach);
      const y0 = Math.max(0, y * ppc - reach), y1 = Math.min(H * ppc - 1, (y + 1) * ppc + reach);
      for (let py = y0; py <= y1; py++) {
        const cy = (py + 0.5) / ppc, dy = Math.max(y - cy, cy - y - 1, 0);
        for (let px = x0; px <= x1; px++) {
          const cx = (px + 0.5) / ppc, dx = Math.max(x - cx, cx - x - 1, 0);
          if (dx * dx + dy * dy < r * r) mark(px, py);
        }
      }
    }
  }
  return band;
}

/** The band for clearance `r` (cells) as an image, rebuilt when the grid or `r` changes. */
function bandImage() {
  const b = S.band;
  if (!(b.clearance > 0)) return null;
  if (b.dirty || b.builtFor !== b.clearance) {
    // Up to 8 pixels a cell side, and no more than about 4 million pixels.
    const ppc = Math.max(1, Math.min(8, Math.floor(Math.sqrt(4e6 / (S.width * S.height)))));
    const band = hullBand(b.clearance, ppc);
    const img = document.createElement("canvas");
    img.width = S.width * ppc; img.height = S.height * ppc;
    const g = img.getContext("2d"), data = g.createImageData(img.width, img.height);
    let pixels = 0;
    for (let i = 0; i < band.length; i++) {
      if (!band[i]) continue;
      pixels++;
      data.data.set([255, 159, 28, 120], i * 4);
    }
    g.putImageData(data, 0, 0);
    Object.assign(b, { image: img, pixels, ppc, dirty: false, builtFor: b.clearance });
  }
  return b.image;
}

/** MovingAI .map text to rows. */
function parseMovingAi(text) {
  const lines = text.split("\n").map((l) => l.replace(/\r$/, ""));
  const at = lines.findIndex((l) => l.trim() === "map");
  if (!lines[0].startsWith("type") || at < 0) throw new Error("not a MovingAI map: the header needs `type`, `height`, `width` and `map` lines");
  const h = Number((lines.find((l) => l.startsWith("height")) || "").split(/\s+/)[1]);
  const w = Number((lines.find((l) => l.startsWith("width")) || "").split(/\s+/)[1]);
  const r = lines.slice(at + 1, at + 1 + h);
  if (r.length !== h || r.some((row) => row.length !== w)) throw new Error(`the map should have ${h} rows of ${w} cells`);
  return r;
}

function firstFree(fromEnd = false) {
  const n = S.width * S.height;
  for (let k = 0; k < n; k++) {
    const i = fromEnd ? n - 1 - k : k;
    if (!S.blocked[i]) return { x: i % S.width, y: Math.floor(i / S.width) };
  }
  return { x: 0, y: 0 };
}

// ---------- view: zoom, pan, coordinates ----------
function resize() {
  const r = canvas.getBoundingClientRect();
  canvas.width = Math.max(1, Math.round(r.width * devicePixelRatio));
  canvas.height = Math.max(1, Math.round(r.height * devicePixelRatio));
  draw();
}

function fitView() {
  if (!S.width) return;
  const s = Math.min(canvas.width / S.width, canvas.height / S.height) * 0.95;
  S.view = { scale: s, ox: (canvas.width - s * S.width) / 2, oy: (canvas.height - s * S.height) / 2 };
}

function toCell(ev) {
  const r = canvas.getBoundingClientRect();
  const px = (ev.clientX - r.left) * devicePixelRatio, py = (ev.clientY - r.top) * devicePixelRatio;
  return { x: (px - S.view.ox) / S.view.scale, y: (py - S.view.oy) / S.view.scale };
}

// ---------- drawing ----------
const COLORS = { astar: "#f5b700", improved_astar: "#c04cfd", raw: "#5bc0eb", trail: "#3ddc97", obstacle: "#ff5964" };
// Planners beyond the paper's two take these colours in registry order.
const PLANNER_PALETTE = ["#ff70a6", "#00a6a6", "#e07a00", "#6a4c93", "#2a9d8f"];
// The server's planners (`GET /api/v1/planners`): name, description, default, optimal.
let PLANNERS = [
  { name: "astar", description: "classic A*", default: true },
  { name: "improved_astar", description: "improved A*", default: true },
];
const PLANNER_LABELS = { astar: "classic A*", improved_astar: "improved A*", jps: "JPS", theta_star: "Theta*" };
const plannerLabel = (name) => PLANNER_LABELS[name] || name;
function plannerColour(name) {
  if (COLORS[name]) return COLORS[name];
  const others = PLANNERS.map((p) => p.name).filter((n) => !(n in COLORS));
  const i = Math.max(0, others.indexOf(name));
  return PLANNER_PALETTE[i % PLANNER_PALETTE.length];
}
const hexToRgba = (hex, a) => `rgba(${[1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16)).join(",")},${a})`;

/** Checkboxes for the planners, the paper's two ticked. */
function renderPlannerChoice() {
  $("planners").innerHTML = PLANNERS.map((p) =>
    `<label title="${p.description.replace(/"/g, "&quot;")}"><input type="checkbox" data-planner="${p.name}"${p.default ? " checked" : ""}>` +
    `<i class="sw" style="background:${plannerColour(p.name)}"></i>${plannerLabel(p.name)}</label>`).join("");
}

function chosenPlanners() {
  return [...$("planners").querySelectorAll("input[data-planner]")].filter((i) => i.checked).map((i) => i.dataset.planner);
}

/** Legend entries for the planners on screen. */
function renderPlannerLegend() {
  const names = S.plan ? S.plan.results.map((r) => r.planner) : ["astar", "improved_astar"];
  $("legend-planners").innerHTML = names.map((n) =>
    `<span data-planner="${n}"><i class="sw" style="background:${plannerColour(n)}"></i>${plannerLabel(n)}</span>`).join("");
}

function polyline(points, color, width, dash = []) {
  if (points.length < 2) return;
  ctx.strokeStyle = color; ctx.lineWidth = width / S.view.scale; ctx.setLineDash(dash.map((d) => d / S.view.scale));
  ctx.beginPath();
  points.forEach((p, i) => (i ? ctx.lineTo(p.x, p.y) : ctx.moveTo(p.x, p.y)));
  ctx.stroke();
  ctx.setLineDash([]);
}

const centre = (c) => ({ x: c.x + 0.5, y: c.y + 0.5 });

function marker(c, color, label) {
  const p = centre(c);
  ctx.fillStyle = color;
  ctx.beginPath(); ctx.arc(p.x, p.y, Math.max(0.45, 5 / S.view.scale), 0, 2 * Math.PI); ctx.fill();
  ctx.fillStyle = "#000"; ctx.font = `${Math.max(0.6, 9 / S.view.scale)}px sans-serif`;
  ctx.textAlign = "center"; ctx.textBaseline = "middle"; ctx.fillText(label, p.x, p.y);
}

function draw() {
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.fillStyle = "#071018"; ctx.fillRect(0, 0, canvas.width, canvas.height);
  if (!S.image) return;
  const v = S.view;
  ctx.setTransform(v.scale, 0, 0, v.scale, v.ox, v.oy);
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(S.image, 0, 0);
  const band = $("show-band").checked ? bandImage() : null;
  if (band) ctx.drawImage(band, 0, 0, S.width, S.height);
  const w = 3;
  if (S.plan && $("show-expanded").checked) {
    // Expanded cells, translucent in each planner's colour (improved on top).
    for (const r of S.plan.results) {
      if (!r.expanded) continue;
      ctx.fillStyle = hexToRgba(plannerColour(r.planner), r.planner === "astar" ? 0.28 : 0.35);
      for (const c of r.expanded) ctx.fillRect(c.x, c.y, 1, 1);
    }
  }
  if (S.plan) {
    for (const r of S.plan.results) {
      if ($("show-raw").checked) polyline(r.raw_path.map(centre), COLORS.raw, 1.5, [4, 3]);
      polyline(r.path.map(centre), plannerColour(r.planner), w);
    }
  }
  const s = S.session;
  if (s) {
    const k = 1 / S.resolution; // metres to cells
    // The session's own plan, unless the planners' comparison is shown.
    if (s.plan && !S.plan) polyline(s.plan.path.map(centre), COLORS.improved_astar, 2);
    for (const p of s.replans) polyline(p.map(centre), COLORS.improved_astar, 1.5, [2, 2]);
    polyline(s.trail.map((p) => ({ x: p.x * k, y: p.y * k })), COLORS.trail, 2.5);
    for (const o of s.obstacles) {
      const p = { x: o.position_m.x * k, y: o.position_m.y * k };
      ctx.fillStyle = "rgba(255,89,100,0.75)";
      ctx.beginPath(); ctx.arc(p.x, p.y, o.radius_m * k, 0, 2 * Math.PI); ctx.fill();
      polyline([p, { x: p.x + o.velocity_mps.x * k * 3, y: p.y + o.velocity_mps.y * k * 3 }], COLORS.obstacle, 2);
    }
    // Where the vehicle stalled, numbered as in the log.
    let n = 0;
    for (const e of s.events) {
      if (e.kind !== "stalled" || !e.position_m) continue;
      stallMarker({ x: e.position_m.x * k, y: e.position_m.y * k }, String(++n));
    }
    if (s.vehicle) drawVehicle(s.vehicle, s.radius * k, k);
  }
  // The narrowest place of the widest route when the hull does not fit.
  for (const r of S.plan ? S.plan.results : []) {
    if (r.no_path && r.no_path.narrowest) {
      const c = centre(r.no_path.narrowest);
      ctx.strokeStyle = COLORS.obstacle; ctx.lineWidth = 3 / S.view.scale;
      ctx.beginPath(); ctx.arc(c.x, c.y, Math.max(0.8, 8 / S.view.scale), 0, 2 * Math.PI); ctx.stroke();
    }
  }
  if (S.drag) polyline([S.drag.from, S.drag.to], COLORS.obstacle, 2, [3, 2]);
  if (S.start) marker(S.start, "#3ddc97", "S");
  if (S.goal) marker(S.goal, "#ff9f1c", "G");
}

function stallMarker(p, label) {
  const h = Math.max(0.9, 12 / S.view.scale);
  ctx.fillStyle = "#ff9f1c"; ctx.strokeStyle = "#0d1b2a"; ctx.lineWidth = 1.5 / S.view.scale;
  ctx.beginPath(); ctx.moveTo(p.x, p.y - h); ctx.lineTo(p.x + h * 0.9, p.y + h * 0.6); ctx.lineTo(p.x - h * 0.9, p.y + h * 0.6); ctx.closePath();
  ctx.fill(); ctx.stroke();
  ctx.fillStyle = "#000"; ctx.font = `${h * 0.8}px sans-serif`; ctx.textAlign = "center"; ctx.textBaseline = "middle";
  ctx.fillText(label, p.x, p.y + h * 0.15);
}

function drawVehicle(veh, radius, k) {
  const x = veh.x_m * k, y = veh.y_m * k, h = veh.heading_rad;
  ctx.strokeStyle = "rgba(61,220,151,0.8)"; ctx.lineWidth = 1.5 / S.view.scale; ctx.setLineDash([3 / S.view.scale, 2 / S.view.scale]);
  ctx.beginPath(); ctx.arc(x, y, radius, 0, 2 * Math.PI); ctx.stroke(); ctx.setLineDash([]);
  // At least 14 screen pixels long, so the vehicle stays visible when zoomed out.
  const L = Math.max(radius * 1.4, 14 / S.view.scale), W = L * 0.55;
  ctx.save(); ctx.translate(x, y); ctx.rotate(h);
  ctx.fillStyle = "#ffffff"; ctx.strokeStyle = "#0d1b2a"; ctx.lineWidth = 2 / S.view.scale;
  ctx.beginPath(); ctx.moveTo(L, 0); ctx.lineTo(-L * 0.7, W); ctx.lineTo(-L * 0.4, 0); ctx.lineTo(-L * 0.7, -W); ctx.closePath();
  ctx.fill(); ctx.stroke(); ctx.restore();
}

// ---------- the API, with the token when the server wants one ----------
// A server started with a token answers /api/ requests without it with 401;
// the viewer then asks for the token once, keeps it for this tab only
// (sessionStorage) and sends it as a bearer header, and on the WebSocket as
// the subprotocol `auv-planner.bearer.<token>` (browsers cannot set headers
// on a WebSocket).
const TOKEN_KEY = "auv-planner-token";

function askToken(why) {
  const dialog = $("token-dialog");
  $("token-why").textContent = why;
  $("token").value = "";
  return new Promise((resolve) => {
    dialog.onclose = () => {
      const token = dialog.returnValue === "ok" ? $("token").value.trim() : "";
      if (token) sessionStorage.setItem(TOKEN_KEY, token);
      resolve(token);
    };
    dialog.showModal();
  });
}

async function api(url, options = {}) {
  for (let attempt = 0; ; attempt++) {
    const token = sessionStorage.getItem(TOKEN_KEY);
    const headers = { ...(options.headers || {}) };
    if (token) headers.authorization = `Bearer ${token}`;
    const res = await fetch(url, { ...options, headers });
    if (res.status !== 401 || attempt >= 3) return res;
    sessionStorage.removeItem(TOKEN_KEY);
    const why = token ? "The server refused that token. Enter it again." : "Enter the access token you were given for this planning service.";
    if (!(await askToken(why))) return res;
  }
}

function sessionProtocols() {
  const token = sessionStorage.getItem(TOKEN_KEY);
  return token ? ["auv-planner", `auv-planner.bearer.${token}`] : [];
}

// ---------- planning ----------
async function plan() {
  if (!S.width) return;
  status("Planning…");
  const radius = Number($("hull-radius").value) || 0, margin = Number($("hull-margin").value) || 0;
  const planners = chosenPlanners();
  if (!planners.length) { status("Choose at least one planner.", true); return; }
  const body = {
    grid: { rows: rows() }, start: S.start, goal: S.goal, resolution_m: S.resolution, planners,
    options: {
      allow_corner_cutting: $("corner").checked, return_expanded: $("show-expanded").checked,
      vehicle_radius_m: radius, safety_margin_m: margin,
    },
  };
  const res = await api("/api/v1/plan", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
  if (!res.ok) { status(await problemText(res), true); return; }
  S.plan = await res.json();
  S.band.clearance = (radius + margin) / S.resolution;
  renderMetrics();
  draw();
  const missing = S.plan.results.find((r) => !r.found);
  const hull = radius + margin > 0 ? ` for a hull of ${radius} m + ${margin} m margin` : "";
  const paper = planners.length === 2 && planners.includes("astar") && planners.includes("improved_astar");
  const which = paper ? "both planners" : planners.map(plannerLabel).join(", ");
  status(missing ? `No path${hull}: ${missing.no_path ? missing.no_path.detail : "start and goal are not connected"}.`
    : `Planned with ${which}${hull}.`, !!missing);
}

/** One column per planner in the answer, and the change of the last
 * against the first (the paper's improved A* against classic A*). */
function renderMetrics() {
  renderPlannerLegend();
  const table = $("metrics");
  const tbody = table.querySelector("tbody");
  tbody.innerHTML = "";
  if (!S.plan) return;
  const results = S.plan.results.filter((r) => r.found);
  table.querySelector("thead").innerHTML = "<tr><th></th>" +
    results.map((r) => `<th data-planner="${r.planner}">${plannerLabel(r.planner)}</th>`).join("") +
    (results.length > 1 ? "<th>change</th>" : "") + "</tr>";
  if (!results.length) return;
  const rowsDef = [
    ["Expanded nodes", "expanded_nodes", 0],
    ["Path length (m)", "path_length_m", 2],
    ["Turning points", "turning_points", 0],
    ["Turning angle (°)", "turning_angle_deg", 2],
    ["Planning time (ms)", "planning_time_ms", 3],
  ];
  const first = results[0], last = results[results.length - 1];
  for (const [label, key, d] of rowsDef) {
    const tr = document.createElement("tr");
    tr.dataset.metric = key;
    let html = `<td>${label}</td>` + results.map((r) => `<td data-planner="${r.planner}">${r.metrics[key].toFixed(d)}</td>`).join("");
    if (results.length > 1) {
      const x = first.metrics[key], y = last.metrics[key];
      const change = x === 0 ? 0 : ((y - x) / x) * 100;
      html += `<td class="${change < 0 ? "better" : change > 0 ? "worse" : ""}" title="${plannerLabel(last.planner)} against ${plannerLabel(first.planner)}">${change > 0 ? "+" : ""}${change.toFixed(1)} %</td>`;
    }
    tr.innerHTML = html;
    tbody.appendChild(tr);
  }
}

// ---------- simulation over the WebSocket ----------
function endSession() {
  const s = S.session;
  if (s && s.ws && s.ws.readyState <= 1) { s.closing = true; s.ws.close(); }
  S.session = null;
  for (const id of ["pause", "stop"]) $(id).disabled = true;
}

function simulate() {
  if (!S.width) return;
  endSession();
  $("log").innerHTML = ""; $("summary").querySelector("tbody").innerHTML = "";
  const proto = location.protocol === "https:" ? "wss" : "ws";
  const ws = new WebSocket(`${proto}://${location.host}/api/v1/sessions`, sessionProtocols());
  const s = { ws, plan: null, trail: [], samples: [], events: [], obstacles: [], replans: [], vehicle: null, radius: 0.4, paused: false, summary: null, closing: false };
  S.session = s;
  ws.onopen = () => {
    const sc = S.scenario || {};
    const body = {
      type: "start", grid: { rows: rows() }, start: S.start, goal: S.goal, resolution_m: S.resolution,
      time_scale: Number($("speed").value),
    };
    for (const k of ["vehicle", "dwa", "options", "obstacles", "static_events", "start_heading_rad", "max_time_s",
      "goal_tolerance_m", "encounter_horizon_s", "stall_time_s", "stall_progress_m", "max_recoveries"]) if (sc[k] !== undefined) body[k] = sc[k];
    ws.send(JSON.stringify(body));
    status("Session started.");
  };
  ws.onmessage = (m) => onServerMessage(s, JSON.parse(m.data));
  ws.onerror = () => {};
  ws.onclose = async (ev) => {
    if (S.session !== s || s.closing || s.summary) return;
    for (const id of ["pause", "stop"]) $(id).disabled = true;
    if (!s.id) {
      // Refused before it began: say why when the token is wrong or the server is full.
      try {
        if ((await api("/api/v1/presets")).ok && sessionProtocols().length && !s.retried) {
          status("The server needs the token for sessions too; it is set now. Press Start again.", true);
          return;
        }
        const r = await (await fetch("/readyz")).json();
        if (r.sessions_active >= r.sessions_max) {
          status(`The server is running its maximum of ${r.sessions_max} sessions; try again when one ends.`, true);
          return;
        }
      } catch { /* the server is gone: the message below says so */ }
    }
    const why = ev.reason ? `: ${ev.reason}` : "";
    status(`The connection to the server was lost${why}. Press Start to run again.`, true);
  };
  $("pause").disabled = false; $("stop").disabled = false; $("pause").firstChild.textContent = "Pause ";
}

function logLine(kind, text) {
  const li = document.createElement("li");
  li.className = kind; li.textContent = text;
  const log = $("log");
  log.appendChild(li);
  log.scrollTop = log.scrollHeight; // not scrollIntoView: that would scroll the whole panel

}

function describeEvent(e) {
  const t = `${e.t_s.toFixed(1)} s`;
  switch (e.kind) {
    case "encounter": {
      const x = e.encounter;
      const type = { head_on: "head-on", overtaking: "overtaking", crossing: "crossing (lateral)" }[x.kind];
      return `${t} encounter with ${e.obstacle_id}: ${type} from ${x.side}, closest ${x.cpa_distance_m.toFixed(2)} m in ${x.cpa_time_s.toFixed(1)} s`;
    }
    case "replanned": return `${t} replanned: ${e.detail}`;
    case "goal_reached": return `${t} goal reached`;
    case "collision": return `${t} collision: ${e.detail}`;
    default: return `${t} ${e.kind.replace(/_/g, " ")}${e.obstacle_id ? " " + e.obstacle_id : ""}${e.detail ? " (" + e.detail + ")" : ""}`;
  }
}

function onServerMessage(s, m) {
  if (S.session !== s) return;
  switch (m.type) {
    case "session":
      s.radius = m.parameters.vehicle.radius_m;
      s.plan = m.plan;
      s.id = m.id;
      // The session plans for its vehicle: show that hull's band.
      S.band.clearance = m.parameters.plan_required_clearance_m / S.resolution;
      status(m.plan.found ? `Session ${m.id}: planned ${m.plan.metrics.path_length_m.toFixed(2)} m for a hull of ${s.radius} m.`
        : `Session ${m.id}: no path${m.plan.no_path ? ": " + m.plan.no_path.detail : ""}.`, !m.plan.found);
      scheduleDraw();
      break;
    case "state":
      s.vehicle = m.vehicle; s.obstacles = m.obstacles;
      s.trail.push({ x: m.vehicle.x_m, y: m.vehicle.y_m });
      s.samples.push(m.vehicle);
      $("mode-badge").textContent = `t = ${m.t_s.toFixed(1)} s · ${m.mode} · ${m.vehicle.surge_mps.toFixed(2)} m/s`;
      scheduleDraw();
      break;
    case "event":
      s.events.push(m.event);
      if (m.event.replan) s.replans.push(m.event.replan.path);
      if (m.event.cells) for (const c of m.event.cells) if (m.event.kind === "static_added") setCell(c.x, c.y, true);
      logLine(m.event.kind, describeEvent(m.event));
      break;
    case "summary":
      s.summary = m.summary;
      renderSummary(m.summary);
      for (const id of ["pause", "stop"]) $(id).disabled = true;
      {
        // Why it ended, in the words of the event that ended it.
        const end = m.summary.end_reason;
        const ev = s.events.filter((e) => e.kind === end).pop();
        const words = { no_path: "No path", stalled: "Stalled", collision: "Collision", timeout: "Timed out", stopped: "Stopped" }[end] || end;
        status(m.summary.reached_goal ? "Goal reached." : `Mission ended. ${words}${ev && ev.detail ? ": " + ev.detail : ""}.`,
          !m.summary.reached_goal && end !== "stopped");
      }
      scheduleDraw();
      break;
    case "error":
      logLine("error", `error: ${m.message}${m.pointer ? " (at " + m.pointer + ")" : ""}`);
      status(m.message, true);
      break;
  }
  $("export-json").disabled = $("export-csv").disabled = s.samples.length === 0;
}

function renderSummary(sum) {
  const rowsDef = [
    ["Total time (s)", sum.total_time_s.toFixed(2)],
    ["Distance travelled (m)", sum.distance_travelled_m.toFixed(2)],
    ["Expanded nodes", sum.expanded_nodes],
    ["Turning points", sum.turning_points],
    ["Turning angle (°)", sum.turning_angle_deg.toFixed(2)],
    ["Planning time (ms)", sum.planning_time_ms.toFixed(3)],
    ["Min clearance (m)", sum.min_clearance_m.toFixed(2)],
    ["Max cross-track error (m)", sum.max_cross_track_error_m.toFixed(2)],
    ["Encounters", sum.encounters], ["Replans", sum.replans],
    ["Outcome", sum.end_reason],
  ];
  $("summary").querySelector("tbody").innerHTML = rowsDef.map(([k, v]) => `<tr><td>${k}</td><td>${v}</td></tr>`).join("");
}

function send(msg) {
  const s = S.session;
  if (s && s.ws.readyState === 1) s.ws.send(JSON.stringify(msg));
}

function togglePause() {
  const s = S.session;
  if (!s || s.summary) return;
  s.paused = !s.paused;
  send({ type: s.paused ? "pause" : "resume" });
  $("pause").firstChild.textContent = s.paused ? "Resume " : "Pause ";
}

// ---------- tracking curves ----------
function plot(id, series, unit) {
  const c = $(id), g = c.getContext("2d");
  const r = c.getBoundingClientRect();
  c.width = Math.round(r.width * devicePixelRatio); c.height = Math.round(r.height * devicePixelRatio);
  g.fillStyle = "#071018"; g.fillRect(0, 0, c.width, c.height);
  const s = S.session;
  if (!s || s.samples.length < 2) return;
  const t0 = s.samples[0].t_s, t1 = s.samples[s.samples.length - 1].t_s;
  let lo = Infinity, hi = -Infinity;
  for (const { get } of series) for (const p of s.samples) { const v = get(p); lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (hi - lo < 1e-6) { hi += 0.5; lo -= 0.5; }
  const X = (t) => 30 + ((t - t0) / Math.max(t1 - t0, 1e-9)) * (c.width - 36), Y = (v) => c.height - 14 - ((v - lo) / (hi - lo)) * (c.height - 24);
  g.font = `${10 * devicePixelRatio}px sans-serif`; g.fillStyle = "#9fb3c8";
  g.fillText(`${hi.toFixed(2)} ${unit}`, 2, 12 * devicePixelRatio); g.fillText(`${lo.toFixed(2)}`, 2, c.height - 16);
  g.fillText(`${t1.toFixed(0)} s`, c.width - 40 * devicePixelRatio, c.height - 2);
  series.forEach(({ get, color, label }, i) => {
    g.strokeStyle = color; g.lineWidth = 1.5 * devicePixelRatio; g.beginPath();
    s.samples.forEach((p, k) => (k ? g.lineTo(X(p.t_s), Y(get(p))) : g.moveTo(X(p.t_s), Y(get(p)))));
    g.stroke(); g.fillStyle = color; g.fillText(label, 60 * devicePixelRatio + i * 90 * devicePixelRatio, 12 * devicePixelRatio);
  });
}

function drawPlots() {
  plot("heading-plot", [
    { get: (p) => p.planned_heading_rad, color: COLORS.improved_astar, label: "planned heading" },
    { get: (p) => p.heading_rad, color: COLORS.trail, label: "actual heading" },
  ], "rad");
  plot("speed-plot", [
    { get: (p) => p.surge_mps, color: COLORS.raw, label: "surge (m/s)" },
    { get: (p) => p.yaw_rate_radps, color: COLORS.astar, label: "yaw rate (rad/s)" },
  ], "");
}

let drawPending = false;
function scheduleDraw() {
  if (drawPending) return;
  drawPending = true;
  requestAnimationFrame(() => { drawPending = false; draw(); drawPlots(); });
}

// ---------- export ----------
function download(name, type, text) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name; a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

function exportJson() {
  const s = S.session; if (!s) return;
  download("mission.json", "application/json", JSON.stringify({ trajectory: s.samples, events: s.events, summary: s.summary }, null, 2));
}

function exportCsv() {
  const s = S.session; if (!s) return;
  const cols = ["t_s", "x_m", "y_m", "heading_rad", "surge_mps", "yaw_rate_radps", "commanded_surge_mps", "commanded_yaw_rate_radps", "planned_heading_rad", "cross_track_error_m", "mode"];
  const lines = [cols.join(",")].concat(s.samples.map((p) => cols.map((c) => p[c]).join(",")));
  lines.push("", "event_t_s,kind,obstacle_id,detail");
  for (const e of s.events) lines.push([e.t_s, e.kind, e.obstacle_id || "", JSON.stringify(e.detail || "")].join(","));
  download("mission.csv", "text/csv", lines.join("\n"));
}

// ---------- input ----------
const mode = () => document.querySelector("input[name=mode]:checked").value;

canvas.addEventListener("mousedown", (ev) => {
  const c = toCell(ev), cell = { x: Math.floor(c.x), y: Math.floor(c.y) };
  const inside = cell.x >= 0 && cell.y >= 0 && cell.x < S.width && cell.y < S.height;
  const m = mode();
  if (m === "pan") { S.panning = { x: ev.clientX, y: ev.clientY, ox: S.view.ox, oy: S.view.oy }; return; }
  if (!inside) return;
  if (m === "start" || m === "goal") { S[m] = cell; S.plan = null; renderMetrics(); draw(); return; }
  if (m === "paint" || m === "erase") { S.painting = m === "paint"; setCell(cell.x, cell.y, S.painting); S.plan = null; draw(); return; }
  if (m === "static") {
    if (!S.session || S.session.summary) { status("Start a simulation first: static obstacles are dropped into a running mission.", true); return; }
    send({ type: "add_static", cells: [cell] });
    return;
  }
  if (m === "inject") {
    if (!S.session || S.session.summary) { status("Start a simulation first: moving obstacles join a running mission.", true); return; }
    S.drag = { from: c, to: c };
  }
});

canvas.addEventListener("mousemove", (ev) => {
  const c = toCell(ev);
  const cell = { x: Math.floor(c.x), y: Math.floor(c.y) };
  $("cursor").textContent = cell.x >= 0 && cell.y >= 0 && cell.x < S.width && cell.y < S.height
    ? `cell (${cell.x}, ${cell.y}) · ${(c.x * S.resolution).toFixed(2)}, ${(c.y * S.resolution).toFixed(2)} m` : "cell –";
  if (S.panning) {
    S.view.ox = S.panning.ox + (ev.clientX - S.panning.x) * devicePixelRatio;
    S.view.oy = S.panning.oy + (ev.clientY - S.panning.y) * devicePixelRatio;
    draw();
  } else if (S.painting !== undefined && ev.buttons === 1) {
    setCell(cell.x, cell.y, S.painting); draw();
  } else if (S.drag) {
    S.drag.to = c; draw();
  }
});

let obstacleCount = 0;
window.addEventListener("mouseup", () => {
  S.panning = null;
  S.painting = undefined;
  if (S.drag) {
    const { from, to } = S.drag;
    S.drag = null;
    // 1 cell of drag = 0.25 m/s.
    const r = S.resolution;
    send({
      type: "add_obstacle", id: `user-${++obstacleCount}`,
      position_m: { x: from.x * r, y: from.y * r },
      velocity_mps: { x: (to.x - from.x) * 0.25 * r, y: (to.y - from.y) * 0.25 * r },
      radius_m: 0.5 * r,
    });
    draw();
  }
});

canvas.addEventListener("wheel", (ev) => {
  ev.preventDefault();
  const r = canvas.getBoundingClientRect();
  const px = (ev.clientX - r.left) * devicePixelRatio, py = (ev.clientY - r.top) * devicePixelRatio;
  const f = Math.exp(-ev.deltaY * 0.0015);
  S.view.ox = px - (px - S.view.ox) * f; S.view.oy = py - (py - S.view.oy) * f; S.view.scale *= f;
  draw();
}, { passive: false });

document.addEventListener("keydown", (ev) => {
  if (ev.target.tagName === "INPUT" || ev.target.tagName === "SELECT") return;
  const key = ev.key.toLowerCase();
  if (key === "p") plan();
  else if (key === "s") simulate();
  else if (key === " ") { ev.preventDefault(); togglePause(); }
  else if (key === "0") { fitView(); draw(); }
  else if (key === "+" || key === "=") { S.view.scale *= 1.25; draw(); }
  else if (key === "-") { S.view.scale /= 1.25; draw(); }
});

// ---------- loading ----------
async function loadScenario(id) {
  status(`Loading ${id}…`);
  const res = await api(`/api/v1/scenarios/${encodeURIComponent(id)}`);
  if (!res.ok) { status(await problemText(res), true); return; }
  const body = await res.json();
  S.scenario = body;
  setGrid(body.grid.rows, body.start, body.goal, body.resolution_m || 1);
  status(`Loaded ${id}: ${S.width}×${S.height}.`);
}

/** Shows a plan or simulation request body: its grid, start, goal, and the rest for the next run. */
function loadRequest(body) {
  let r = body.grid && body.grid.rows;
  if (!r && body.grid && body.grid.movingai) r = parseMovingAi(body.grid.movingai);
  if (!r && body.grid && body.grid.occupancy) {
    const o = body.grid.occupancy, th = o.occupied_threshold || 65;
    r = [];
    for (let y = 0; y < o.height; y++) {
      let row = "";
      for (let x = 0; x < o.width; x++) { const v = o.data[y * o.width + x]; row += (v === -1 ? !o.unknown_is_free : v >= th) ? "@" : "."; }
      r.push(row);
    }
  }
  if (!r) throw new Error("the JSON has no grid (rows, occupancy or movingai)");
  S.scenario = body;
  setGrid(r, body.start, body.goal, body.resolution_m || 1);
}

async function loadFile(file) {
  const text = await file.text();
  try {
    if (file.name.endsWith(".map") || text.startsWith("type ")) {
      const r = parseMovingAi(text);
      S.scenario = null;
      setGrid(r, null, null);
      S.start = firstFree(false); S.goal = firstFree(true);
      draw();
      status(`Loaded ${file.name}: ${S.width}×${S.height}. Set start and goal, then plan.`);
      return;
    }
    loadRequest(JSON.parse(text));
    status(`Loaded ${file.name}.`);
  } catch (e) {
    status(`Cannot read ${file.name}: ${e.message}`, true);
  }
}

async function init() {
  window.addEventListener("resize", () => { resize(); fitView(); draw(); drawPlots(); });
  $("plan").onclick = plan;
  $("simulate").onclick = simulate;
  $("pause").onclick = togglePause;
  $("stop").onclick = () => send({ type: "stop" });
  $("speed").onchange = () => send({ type: "set_time_scale", time_scale: Number($("speed").value) });
  $("show-raw").onchange = draw;
  $("show-band").onchange = draw;
  // The cells come with a plan: plan again when they are asked for.
  $("show-expanded").onchange = () => (S.plan && $("show-expanded").checked ? plan() : draw());
  $("export-json").onclick = exportJson;
  $("export-csv").onclick = exportCsv;
  $("load-scenario").onclick = () => loadScenario($("scenario").value);
  $("file").onchange = (ev) => ev.target.files[0] && loadFile(ev.target.files[0]);
  resize();
  renderPlannerChoice();
  try {
    const listed = await api("/api/v1/planners");
    if (listed.ok) { PLANNERS = (await listed.json()).planners; renderPlannerChoice(); }
  } catch (e) { /* the scenarios request below reports a server that cannot be reached */ }
  try {
    const res = await api("/api/v1/scenarios");
    if (!res.ok) throw new Error(await problemText(res));
    const { scenarios } = await res.json();
    $("scenario").innerHTML = scenarios.map((s) => `<option value="${s.id}" title="${s.description}">${s.id}</option>`).join("");
    await loadScenario(scenarios[1] ? scenarios[1].id : scenarios[0].id);
    $("scenario").value = S.scenario ? (scenarios[1] || scenarios[0]).id : "";
  } catch (e) {
    status(`Cannot reach the server: ${e.message}`, true);
  }
}

window.viewer = { S, plan, simulate, loadScenario, loadFile, loadRequest, redraw: draw };
init();
