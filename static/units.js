// Numbers as an operator reads them: units that scale with the magnitude.

/** A length: metres below 1 km, kilometres from it. */
export function lengthText(m, digits = 2) {
  if (m === null || m === undefined || !Number.isFinite(m)) return "–";
  return Math.abs(m) >= 1000 ? `${(m / 1000).toFixed(2)} km` : `${m.toFixed(digits)} m`;
}

/** A duration: seconds below a minute, then min:ss, then h:mm:ss. */
export function durationText(s, digits = 1) {
  if (s === null || s === undefined || !Number.isFinite(s)) return "–";
  if (Math.abs(s) < 60) return `${s.toFixed(digits)} s`;
  const total = Math.round(s), sign = total < 0 ? "−" : "", t = Math.abs(total);
  const h = Math.floor(t / 3600), min = Math.floor((t % 3600) / 60), sec = t % 60;
  const two = (v) => String(v).padStart(2, "0");
  return h > 0 ? `${sign}${h}:${two(min)}:${two(sec)} h` : `${sign}${min}:${two(sec)} min`;
}

/** An energy: kJ below 1 MJ, MJ from it. */
export function energyText(kj, digits = 2) {
  if (kj === null || kj === undefined || !Number.isFinite(kj)) return "–";
  return Math.abs(kj) >= 1000 ? `${(kj / 1000).toFixed(2)} MJ` : `${kj.toFixed(digits)} kJ`;
}
