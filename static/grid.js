// The grid as the viewer holds it: its cells, their image, the hull's
// no-go band, and MovingAI text.

import { S } from "./state.js";
import { depthColour } from "./chart.js";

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
}

/** A cell's colour: painted cells dark; on a bathymetry, its depth. */
function cellColour(i) {
  if (S.chart && S.chart.depth && !S.painted.has(i)) return depthColour(i);
  return S.blocked[i] ? [40, 52, 64] : [214, 226, 236];
}

export function setCell(x, y, blocked) {
  if (x < 0 || y < 0 || x >= S.width || y >= S.height) return;
  const i = y * S.width + x;
  if (S.blocked[i] !== (blocked ? 1 : 0)) S.band.dirty = true;
  S.blocked[i] = blocked ? 1 : 0;
  if (blocked) S.painted.add(i); else S.painted.delete(i);
  const g = S.image.getContext("2d");
  g.fillStyle = `rgb(${cellColour(i).join(",")})`;
  g.fillRect(x, y, 1, 1);
}

/**
 * Where the hull's centre may not go: the points closer than `r` cells to a
 * blocked square or to the map's edge (the configuration-space obstacles),
 * sampled at `ppc` pixels a cell side. The planner's traversable cells are
 * those whose centre lies outside it. Each blocked cell next to a free one
 * marks the pixels around it; the edge is a strip of its own.
 */
export function hullBand(r, ppc) {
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
export function bandImage() {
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
export function parseMovingAi(text) {
  const lines = text.split("\n").map((l) => l.replace(/\r$/, ""));
  const at = lines.findIndex((l) => l.trim() === "map");
  if (!lines[0].startsWith("type") || at < 0) throw new Error("not a MovingAI map: the header needs `type`, `height`, `width` and `map` lines");
  const h = Number((lines.find((l) => l.startsWith("height")) || "").split(/\s+/)[1]);
  const w = Number((lines.find((l) => l.startsWith("width")) || "").split(/\s+/)[1]);
  const r = lines.slice(at + 1, at + 1 + h);
  if (r.length !== h || r.some((row) => row.length !== w)) throw new Error(`the map should have ${h} rows of ${w} cells`);
  return r;
}

export function firstFree(fromEnd = false) {
  const n = S.width * S.height;
  for (let k = 0; k < n; k++) {
    const i = fromEnd ? n - 1 - k : k;
    if (!S.blocked[i]) return { x: i % S.width, y: Math.floor(i / S.width) };
  }
  return { x: 0, y: 0 };
}
