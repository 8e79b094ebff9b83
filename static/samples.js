// A mission's record on the page: every trajectory sample the server sent,
// in columns (typed arrays: an hour at 10 Hz is 36 000 samples, 3.5 MB),
// the gaps where the server dropped states for a page that fell behind,
// and a trail for the map thinned to what the screen can show.

/** The numeric columns of a trajectory sample, as the wire names them. */
export const COLUMNS = ["t_s", "x_m", "y_m", "heading_rad", "surge_mps", "yaw_rate_radps", "commanded_surge_mps",
  "commanded_yaw_rate_radps", "planned_heading_rad", "cross_track_error_m"];
/** Columns the store adds: the headings unwrapped (continuous through ±π), planned kept within π of actual. */
const DERIVED = ["heading_unwrapped_rad", "planned_unwrapped_rad"];
const ALL = [...COLUMNS, ...DERIVED];
const TWO_PI = 2 * Math.PI;

/** Most samples kept; past it the older half thins out, and the record says so. */
export const MAX_SAMPLES = 200000;

export class SampleStore {
  constructor(max = MAX_SAMPLES) {
    this.max = max;
    this.length = 0;
    this.cols = Object.fromEntries(ALL.map((c) => [c, new Float64Array(1024)]));
    this.modes = [];      // the mode of each sample (strings repeat: cheap)
    this.ticks = new Float64Array(1024);
    this.gaps = [];       // {after_t_s, before_t_s, missing}: states the server dropped
    this.thinned = null;  // {before_t_s, kept}: past `max`, every other older sample went
    this.lastTick = null;
  }

  /** Adds the sample of a state at `tick`; `every` is the session's state_every. */
  push(sample, tick, every) {
    if (this.lastTick !== null && tick - this.lastTick > every) {
      const missing = Math.floor((tick - this.lastTick - 1) / every);
      if (missing > 0) this.gaps.push({ after_t_s: this.col("t_s", this.length - 1), before_t_s: sample.t_s, missing });
    }
    this.lastTick = tick;
    if (this.length === this.ticks.length) this.grow();
    const n = this.length;
    for (const c of COLUMNS) this.cols[c][n] = sample[c];
    const h = sample.heading_rad, prev = n ? this.cols.heading_unwrapped_rad[n - 1] : h;
    const u = h + TWO_PI * Math.round((prev - h) / TWO_PI), p = sample.planned_heading_rad;
    this.cols.heading_unwrapped_rad[n] = u;
    this.cols.planned_unwrapped_rad[n] = p + TWO_PI * Math.round((u - p) / TWO_PI);
    this.ticks[this.length] = tick;
    this.modes[this.length] = sample.mode;
    this.length++;
    if (this.length > this.max) this.thin();
  }

  grow() {
    const n = this.ticks.length * 2;
    for (const c of ALL) { const a = new Float64Array(n); a.set(this.cols[c]); this.cols[c] = a; }
    const t = new Float64Array(n); t.set(this.ticks); this.ticks = t;
  }

  /** Keeps every other sample of the older half. */
  thin() {
    const half = this.length >> 1;
    const keep = [];
    for (let i = 0; i < half; i += 2) keep.push(i);
    for (let i = half; i < this.length; i++) keep.push(i);
    for (const c of ALL) { const a = this.cols[c]; keep.forEach((j, w) => { a[w] = a[j]; }); }
    keep.forEach((j, w) => { this.ticks[w] = this.ticks[j]; this.modes[w] = this.modes[j]; });
    this.modes.length = keep.length;
    this.thinned = { before_t_s: this.col("t_s", half), every: 2 };
    this.length = keep.length;
  }

  col(name, i) { return this.cols[name][i]; }

  /** Sample `i` as the wire has it. */
  at(i) {
    const out = {};
    for (const c of COLUMNS) out[c] = this.cols[c][i];
    out.mode = this.modes[i];
    return out;
  }

  /** Every sample, as the wire has them. */
  all() {
    const out = new Array(this.length);
    for (let i = 0; i < this.length; i++) out[i] = this.at(i);
    return out;
  }

  /** States missing in all. */
  missing() { return this.gaps.reduce((n, g) => n + g.missing, 0); }

  /**
   * Indices to plot `n` samples in about `buckets` columns: in each bucket
   * its first, its smallest and its largest of `name` (so a spike shows).
   */
  decimated(name, buckets) {
    if (this.length <= buckets * 3) return Array.from({ length: this.length }, (_, i) => i);
    const a = this.cols[name], per = this.length / buckets, out = [];
    for (let b = 0; b < buckets; b++) {
      const i0 = Math.floor(b * per), i1 = Math.min(this.length, Math.floor((b + 1) * per));
      let lo = i0, hi = i0;
      for (let i = i0 + 1; i < i1; i++) { if (a[i] < a[lo]) lo = i; if (a[i] > a[hi]) hi = i; }
      out.push(...[...new Set([i0, lo, hi])].sort((x, y) => x - y));
    }
    if (out[out.length - 1] !== this.length - 1) out.push(this.length - 1);
    return out;
  }
}

/** Most trail points kept; past it the older half thins out. */
export const MAX_TRAIL_POINTS = 20000;

/**
 * The map's trail in cell units: a point only once the vehicle has moved a
 * fifth of a cell (a chart's 296 km transit is then a few thousand points
 * however long it runs), and a break (null) where states are missing.
 */
export function trailPush(trail, p, gap) {
  if (gap && trail.length) trail.push(null);
  const last = trail[trail.length - 1];
  if (last && Math.hypot(p.x - last.x, p.y - last.y) < 0.2) { trail.lastRaw = p; return; }
  trail.push(p);
  trail.lastRaw = null;
  if (trail.length > MAX_TRAIL_POINTS) {
    const half = trail.length >> 1;
    let w = 0;
    for (let i = 0; i < half; i++) if (i % 2 === 0 || trail[i] === null) trail[w++] = trail[i];
    for (let i = half; i < trail.length; i++) trail[w++] = trail[i];
    trail.length = w;
  }
}
