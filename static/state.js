// The viewer's shared state: the page's elements, everything it shows (S),
// and the status line.

export const $ = (id) => document.getElementById(id);
export const canvas = $("map");
export const ctx = canvas.getContext("2d");

/** Everything the page shows. */
export const S = {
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
export function status(text, isError = false) {
  const el = $("status");
  el.textContent = text;
  el.classList.toggle("error", isError);
}

/** Turns a failed response into plain words (problem+json detail). */
export async function problemText(res) {
  try {
    const p = await res.json();
    const where = p.pointer ? ` (at ${p.pointer})` : "";
    return `${p.title || res.statusText}: ${p.detail || ""}${where}`;
  } catch {
    return `${res.status} ${res.statusText}`;
  }
}
