// The grid as the viewer holds it: its cells, their image, and the hull's
// no-go band as the server's configuration space has it.

import { S } from "./state.js";
import { depthColour } from "./chart.js";
import { api } from "./api.js";

export function rows() {
  const out = [];
  for (let y = 0; y < S.height; y++) {
    let r = "";
    for (let x = 0; x < S.width; x++) r += S.blocked[y * S.width + x] ? "@" : ".";
    out.push(r);
  }
  return out;
}

/** The grid as an image, one pixel per cell: fast for 1024×1024 maps. */
export function rebuildImage() {
  const img = document.createElement("canvas");
  img.width = S.width; img.height = S.height;
  const g = img.getContext("2d");
  const data = g.createImageData(S.width, S.height);
  for (let i = 0; i < S.blocked.length; i++) {
    const v = cellColour(i);
    data.data.set([v[0], v[1], v[2], 255], i * 4);
  }
  g.putImageData(data, 0, 0);
  S.image = img;
  S.imageVersion = (S.imageVersion || 0) + 1;
}

/** A cell's colour: painted cells dark; on a bathymetry, its depth. */
function cellColour(i) {
  if (S.chart && S.chart.depth && !S.painted.has(i)) return depthColour(i);
  return S.blocked[i] ? [40, 52, 64] : [214, 226, 236];
}

export function setCell(x, y, blocked) {
  if (x < 0 || y < 0 || x >= S.width || y >= S.height) return;
  const i = y * S.width + x;
  if (S.blocked[i] !== (blocked ? 1 : 0)) S.band.version++;
  S.blocked[i] = blocked ? 1 : 0;
  if (blocked) S.painted.add(i); else S.painted.delete(i);
  const g = S.image.getContext("2d");
  g.fillStyle = `rgb(${cellColour(i).join(",")})`;
  g.fillRect(x, y, 1, 1);
  S.imageVersion = (S.imageVersion || 0) + 1;
}

/**
 * The hull's no-go band for the grid as it is now: where its centre may not
 * go, as the planners' configuration space has it, sampled by the server
 * (POST /api/v1/grid with `clearance_m`). Nothing is
 * drawn for a grid or clearance the server has not answered for yet; when
 * its answer comes, `redraw` shows it.
 */
export function bandImage(redraw) {
  const b = S.band;
  if (!(b.clearance_m > 0)) return null;
  if (b.builtFor !== bandKey()) { requestBand(redraw); return null; }
  return b.image;
}

const bandKey = () => `${S.band.version}:${S.band.clearance_m}`;

async function requestBand(redraw) {
  const b = S.band, key = bandKey();
  if (b.asked === key) return;
  b.asked = key;
  const body = { grid: { rows: rows() }, resolution_m: S.resolution, clearance_m: b.clearance_m };
  let decoded = null;
  try {
    const res = await api("/api/v1/grid", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
    if (res.ok) decoded = await res.json();
  } catch { /* the server is unreachable: no band is shown */ }
  if (bandKey() !== key || !decoded || !decoded.hull_band) return;
  const band = decoded.hull_band, ppc = band.samples_per_cell;
  const img = document.createElement("canvas");
  img.width = S.width * ppc; img.height = S.height * ppc;
  const g = img.getContext("2d"), data = g.createImageData(img.width, img.height);
  let pixels = 0;
  band.rows.forEach((row, y) => {
    for (let x = 0; x < row.length; x++) {
      if (row[x] !== "o") continue;
      pixels++;
      data.data.set([255, 159, 28, 120], (y * img.width + x) * 4);
    }
  });
  g.putImageData(data, 0, 0);
  Object.assign(b, { image: img, pixels, ppc, builtFor: key });
  redraw();
}

export function firstFree(fromEnd = false) {
  const n = S.width * S.height;
  for (let k = 0; k < n; k++) {
    const i = fromEnd ? n - 1 - k : k;
    if (!S.blocked[i]) return { x: i % S.width, y: Math.floor(i / S.width) };
  }
  return { x: 0, y: 0 };
}
