// Charts: ROS maps and bathymetry decoded by the server (POST /api/v1/grid),
// their depths and positions, no-go zones drawn on them, and the route's
// exports as GeoJSON and as a QGroundControl mission.

import { $, S, status, problemText, unreachableText } from "./state.js";
import { api } from "./api.js";
import { cellOfMap, mapOfCell } from "./frame.js";

/** Reads a file as base64 (standard alphabet, padded). */
async function base64Of(file) {
  const bytes = new Uint8Array(await file.arrayBuffer());
  let text = "";
  for (let i = 0; i < bytes.length; i += 0x8000) text += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(text);
}

/** The grid form for the chosen files: an `.asc` bathymetry, or a ROS YAML and its image. */
export async function chartForm(files) {
  const byExt = (exts) => files.find((f) => exts.some((e) => f.name.toLowerCase().endsWith(e)));
  const asc = byExt([".asc"]);
  if (asc) {
    const min = Number($("min-depth").value);
    const res = Number($("chart-resolution").value);
    const bathymetry = { esri_ascii: await asc.text(), min_depth_m: Number.isFinite(min) ? min : 0 };
    if (res > 0) bathymetry.resolution_m = res;
    return { form: { bathymetry }, name: asc.name, kind: "bathymetry" };
  }
  const yaml = byExt([".yaml", ".yml"]);
  if (!yaml) return null;
  const text = await yaml.text();
  const named = (text.match(/^\s*image\s*:\s*["']?([^"'\n#]+?)["']?\s*(#.*)?$/m) || [])[1];
  const image = files.find((f) => f !== yaml && (!named || f.name === named.split("/").pop())) || byExt([".pgm", ".png"]);
  if (!image) {
    throw new Error(`${yaml.name} names its image${named ? ` ${named}` : ""}: choose the YAML and the image together`);
  }
  return { form: { ros_map: { yaml: text, image_base64: await base64Of(image) } }, name: `${yaml.name} + ${image.name}`, kind: "ros_map" };
}

/** Asks the server to decode a grid form; resolves to the decoded grid, or null after saying why. */
export async function decode(form, name) {
  status(`Reading ${name}…`);
  let res;
  try {
    res = await api("/api/v1/grid", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify({ grid: form }) });
  } catch {
    status(unreachableText(`read ${name}`), true);
    return null;
  }
  if (!res.ok) { status(`Cannot read ${name}: ${await problemText(res)}`, true); return null; }
  return res.json();
}

/** Keeps what a decoded grid says of where it lies, and its depths. */
export function setChart(decoded, name, kind) {
  const depth = decoded.depth_m ? Float32Array.from(decoded.depth_m, (d) => (d == null ? NaN : d)) : null;
  let maxDepth = 0;
  if (depth) for (const d of depth) if (d > maxDepth) maxDepth = d;
  S.chart = {
    name, kind, georef: decoded.georef || null, lattice: decoded.lattice || null,
    origin_m: decoded.origin_m, depth, maxDepth,
    minDepth: kind === "bathymetry" ? Number($("min-depth").value) || 0 : null,
  };
  S.zones = []; S.zoneDraft = null; S.loadedNoGo = null; S.loadedZoneRings = [];
  renderDepthBar();
}

/** Shows a request's own no-go zones, which go with its plans as they are. */
export function setLoadedZones(noGo) {
  S.loadedNoGo = noGo || null;
  S.loadedZoneRings = noGo ? zoneRings(noGo) : [];
}

/** Forgets the chart (a scenario or a plain map was loaded). */
export function clearChart() {
  S.chart = null; S.zones = []; S.zoneDraft = null; S.loadedNoGo = null; S.loadedZoneRings = [];
  renderDepthBar();
}

// ---------- colours ----------
const LAND = [181, 154, 106], NODATA = [34, 38, 44], SHALLOW = [92, 112, 124];

/** The colour of cell `i` on a bathymetry: deep water darker, land tan. */
export function depthColour(i) {
  const c = S.chart, d = c.depth[i];
  if (!Number.isFinite(d)) return NODATA;
  if (d <= 0) return LAND;
  if (S.blocked[i]) return SHALLOW;
  const t = Math.min(1, Math.sqrt(d / Math.max(1, c.maxDepth)));
  return [Math.round(170 - 150 * t), Math.round(215 - 160 * t), Math.round(240 - 110 * t)];
}

const css = (rgb) => `rgb(${rgb.join(",")})`;

function renderDepthBar() {
  const bar = $("depth-bar");
  const c = S.chart;
  if (!c || !c.depth) { bar.hidden = true; return; }
  bar.hidden = false;
  const stops = [0, 0.25, 0.5, 0.75, 1].map((t) => {
    const rgb = [Math.round(170 - 150 * t), Math.round(215 - 160 * t), Math.round(240 - 110 * t)];
    return `${css(rgb)} ${t * 100}%`;
  });
  $("depth-ramp").style.background = `linear-gradient(to right, ${stops.join(", ")})`;
  $("depth-min").textContent = `${c.minDepth} m`;
  $("depth-max").textContent = `${Math.round(c.maxDepth)} m`;
  $("swatch-land").style.background = css(LAND);
  $("swatch-shallow").style.background = css(SHALLOW);
}

// ---------- positions ----------

/** The position of a point in cell units, interpolated on the server's lattice; null off a georeferenced grid. */
export function geoAt(p) {
  const L = S.chart && S.chart.lattice;
  if (!L) return null;
  const stopsX = [], stopsY = [];
  for (let x = 0; x < S.width; x += L.step_cells) stopsX.push(x);
  stopsX.push(S.width);
  for (let y = 0; y < S.height; y += L.step_cells) stopsY.push(y);
  stopsY.push(S.height);
  const cell = (stops, v) => {
    let i = Math.min(stops.length - 2, Math.max(0, Math.floor(v / L.step_cells)));
    const t = (v - stops[i]) / (stops[i + 1] - stops[i]);
    return [i, t];
  };
  const [i, tx] = cell(stopsX, Math.min(S.width, Math.max(0, p.x)));
  const [j, ty] = cell(stopsY, Math.min(S.height, Math.max(0, p.y)));
  const at = (arr, a, b) => arr[b * L.columns + a];
  const mix = (arr) => (at(arr, i, j) * (1 - tx) + at(arr, i + 1, j) * tx) * (1 - ty)
    + (at(arr, i, j + 1) * (1 - tx) + at(arr, i + 1, j + 1) * tx) * ty;
  return { lat: mix(L.lat), lon: mix(L.lon) };
}

/** The point in cell units of a position (the lattice's interpolation inverted by Newton's method). */
export function cellAtGeo(lat, lon) {
  let p = { x: S.width / 2, y: S.height / 2 };
  for (let k = 0; k < 30; k++) {
    const g = geoAt(p), h = 1e-3;
    const gx = geoAt({ x: p.x + h, y: p.y }), gy = geoAt({ x: p.x, y: p.y + h });
    const a = (gx.lon - g.lon) / h, b = (gy.lon - g.lon) / h, c = (gx.lat - g.lat) / h, d = (gy.lat - g.lat) / h;
    const det = a * d - b * c, rl = lon - g.lon, rt = lat - g.lat;
    const dx = (d * rl - b * rt) / det, dy = (a * rt - c * rl) / det;
    p = { x: p.x + dx, y: p.y + dy };
    if (Math.hypot(dx, dy) < 1e-6) break;
  }
  return p;
}

/** The rings of a GeoJSON Polygon, MultiPolygon or FeatureCollection in cell units. */
export function zoneRings(geojson) {
  const polygons = [];
  const take = (g) => {
    if (!g) return;
    if (g.type === "Polygon") polygons.push(g.coordinates);
    else if (g.type === "MultiPolygon") polygons.push(...g.coordinates);
    else if (g.type === "FeatureCollection") (g.features || []).forEach((f) => take(f.geometry));
  };
  take(geojson);
  const toCell = ([a, b]) => (S.chart && S.chart.lattice ? cellAtGeo(b, a) : cellOfMap({ x_m: a, y_m: b }));
  return polygons.flatMap((rings) => rings.map((ring) => ring.map(toCell)));
}

/** What the cursor readout says of a point in cell units. */
export function describePoint(p) {
  const cell = { x: Math.floor(p.x), y: Math.floor(p.y) };
  const m = mapOfCell(p);
  let text = `cell (${cell.x}, ${cell.y}) · x ${m.x_m.toFixed(2)} m, y ${m.y_m.toFixed(2)} m`;
  const g = geoAt(p);
  if (g) text += ` · ${Math.abs(g.lat).toFixed(5)}° ${g.lat >= 0 ? "N" : "S"}, ${Math.abs(g.lon).toFixed(5)}° ${g.lon >= 0 ? "E" : "W"}`;
  const c = S.chart;
  if (c && c.depth) {
    const d = c.depth[cell.y * S.width + cell.x];
    text += !Number.isFinite(d) ? " · no data" : d <= 0 ? ` · land ${(-d).toFixed(0)} m high` : ` · depth ${d.toFixed(0)} m`;
  }
  return text;
}

// ---------- the request's grid, zones and exports ----------
/** The grid of a request: the cells on screen, on the Earth when the chart is. */
export function gridBody(rows) {
  const g = S.chart && S.chart.georef;
  if (!g) return { grid: { rows }, resolution_m: S.resolution };
  return { grid: { rows, georef: { origin: g.origin, resolution_m: g.resolution_m, central_meridian_deg: g.central_meridian_deg } } };
}

/** The zones drawn, as a GeoJSON MultiPolygon: [lon, lat] on the Earth, map-frame metres otherwise. */
export function noGoBody() {
  const loaded = S.loadedNoGo;
  const drawn = drawnNoGo();
  if (loaded && drawn) return { type: "FeatureCollection", features: [loaded, drawn].flatMap(asFeatures) };
  return loaded || drawn;
}

/** A zone object as Features of a FeatureCollection. */
const asFeatures = (g) => (g.type === "FeatureCollection" ? g.features : [{ type: "Feature", geometry: g, properties: {} }]);

function drawnNoGo() {
  if (!S.zones || !S.zones.length) return null;
  const position = (p) => {
    const g = geoAt(p);
    if (g) return [g.lon, g.lat];
    const m = mapOfCell(p);
    return [m.x_m, m.y_m];
  };
  return {
    type: "MultiPolygon",
    coordinates: S.zones.map((ring) => [[...ring, ring[0]].map(position)]),
  };
}

/** Adds a corner to the zone being drawn. */
export function addZonePoint(p) {
  if (!S.zoneDraft) S.zoneDraft = [];
  S.zoneDraft.push(p);
  status(`No-go zone: ${S.zoneDraft.length} corner${S.zoneDraft.length > 1 ? "s" : ""}; double-click or Enter closes it, Esc drops it.`);
}

/** Closes the zone being drawn (three corners or more). */
export function closeZone() {
  const d = S.zoneDraft;
  S.zoneDraft = null;
  if (!d || d.length < 3) { status("A no-go zone needs three corners or more: click them on the map.", true); return false; }
  S.zones.push(d);
  S.plan = null;
  status(`${S.zones.length} no-go zone${S.zones.length > 1 ? "s" : ""}: every cell a zone touches is blocked when planning.`);
  return true;
}

export function clearZones() {
  S.zones = []; S.zoneDraft = null; S.plan = null; S.loadedNoGo = null; S.loadedZoneRings = [];
  status("No-go zones cleared.");
}

/** Downloads a file made in the page. */
export function download(name, text, type) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  document.body.appendChild(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

/** Asks the server for the current plan in another format and downloads it. */
export async function exportRoute(format, body, query = "") {
  if (!S.chart || !S.chart.georef) { status("Exports need a map on the Earth: open a bathymetry (.asc).", true); return; }
  const what = format === "qgc" ? "QGroundControl plan" : "GeoJSON";
  let res;
  try {
    res = await api(`/api/v1/plan?format=${format}${query}`, { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
  } catch {
    status(unreachableText(`export the ${what}`), true);
    return;
  }
  if (!res.ok) { status(`Cannot export the ${what}: ${await problemText(res)}`, true); return; }
  const text = await res.text();
  const stem = (S.chart.name || "route").replace(/\.[^.]+$/, "");
  download(format === "qgc" ? `${stem}.plan` : `${stem}.geojson`, text, format === "qgc" ? "application/json" : "application/geo+json");
  status(`Exported the route as a ${what}.`);
}
