//! The grid as bit rows, for block-based scans: one bit a cell (1 =
//! blocked), rows of 64-bit words, and a transposed copy so that a column
//! scans like a row. A border of blocked cells on every side means a scan
//! never leaves the map.
//!
//! [`BitGrid::scan`] walks a line 64 cells at a time and stops at the
//! first cell that is blocked or that has a *forced neighbour*: a side cell
//! that is free where the side cell one step back is blocked. That is the
//! straight jump of Jump Point Search without corner cutting.

/// A bit-packed occupancy map and its transpose.
#[derive(Debug, Clone)]
pub struct BitGrid {
    width: u32,
    height: u32,
    /// Rows `-1..=height` of bits `-1..=width`, 1 = blocked.
    rows: Lines,
    /// Columns `-1..=width` of bits `-1..=height`.
    columns: Lines,
}

/// Lines of bits, each `words` 64-bit words long; bit `i + 1` of a line is
/// cell `i` (bit 0 and the bits past the end are the blocked border).
#[derive(Debug, Clone)]
struct Lines {
    words: usize,
    bits: Vec<u64>,
}

impl Lines {
    fn new(lines: usize, len: usize, blocked: impl Fn(usize, usize) -> bool) -> Self {
        // One border bit at each end.
        let words = (len + 2).div_ceil(64);
        let mut bits = vec![u64::MAX; words * (lines + 2)];
        for line in 0..lines {
            let row = &mut bits[(line + 1) * words..(line + 2) * words];
            for i in 0..len {
                if !blocked(line, i) {
                    let b = i + 1;
                    row[b / 64] &= !(1u64 << (b % 64));
                }
            }
        }
        Self { words, bits }
    }

    /// Line `line` (−1 and the one past the end are all blocked).
    fn line(&self, line: i64) -> &[u64] {
        let i = (line + 1) as usize;
        &self.bits[i * self.words..(i + 1) * self.words]
    }

    fn get(&self, line: i64, i: i64) -> bool {
        let b = (i + 1) as usize;
        self.line(line)[b / 64] >> (b % 64) & 1 == 1
    }
}

/// The 64 bits of `line` from bit `start` up (bit 0 of the result is bit
/// `start`); past the end, blocked.
fn window(line: &[u64], start: usize) -> u64 {
    let (w, off) = (start / 64, start % 64);
    let lo = line.get(w).copied().unwrap_or(u64::MAX) >> off;
    if off == 0 {
        return lo;
    }
    let hi = line.get(w + 1).copied().unwrap_or(u64::MAX) << (64 - off);
    lo | hi
}

/// The 64 bits of `line` up to bit `end` (bit 63 of the result is bit
/// `end`); before the start, blocked.
fn window_ending(line: &[u64], end: usize) -> u64 {
    if end >= 63 {
        window(line, end - 63)
    } else {
        let missing = 63 - end;
        (window(line, 0) << missing) | ((1u64 << missing) - 1)
    }
}

/// Where a straight scan stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scan {
    /// At this free cell, which has a forced neighbour.
    Forced(i64),
    /// Before this blocked cell (the last free one is one step back).
    Blocked(i64),
}

impl BitGrid {
    /// `blocked(x, y)` for every cell of a `width` × `height` map.
    pub fn new(width: u32, height: u32, blocked: impl Fn(u32, u32) -> bool) -> Self {
        let (w, h) = (width as usize, height as usize);
        Self {
            width,
            height,
            rows: Lines::new(h, w, |y, x| blocked(x as u32, y as u32)),
            columns: Lines::new(w, h, |x, y| blocked(x as u32, y as u32)),
        }
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// Whether `(x, y)` is blocked; outside the map (one cell out) is.
    pub fn is_blocked(&self, x: i64, y: i64) -> bool {
        if x < -1 || y < -1 || x > i64::from(self.width) || y > i64::from(self.height) {
            return true;
        }
        self.rows.get(y, x)
    }

    /// Scans from `(x, y)` one cell at a time in direction `(dx, dy)` (one
    /// of them 0, the other ±1), not counting the start: the first cell
    /// that is blocked, or free with a forced neighbour.
    pub fn scan(&self, x: i64, y: i64, dx: i64, dy: i64) -> Scan {
        if dy == 0 {
            Self::scan_lines(&self.rows, y, x, dx > 0)
        } else {
            Self::scan_lines(&self.columns, x, y, dy > 0)
        }
    }

    /// The scan along line `line` of `lines` from position `from`.
    fn scan_lines(lines: &Lines, line: i64, from: i64, forward: bool) -> Scan {
        let (here, left, right) = (lines.line(line), lines.line(line - 1), lines.line(line + 1));
        // Bit positions are cell + 1.
        if forward {
            let mut pos = (from + 2) as usize;
            loop {
                let blocked = window(here, pos);
                let side = |s: &[u64]| window(s, pos - 1) & !window(s, pos);
                let forced = side(left) | side(right);
                let stop = blocked | forced;
                if stop != 0 {
                    let k = stop.trailing_zeros() as usize;
                    let cell = (pos + k) as i64 - 1;
                    return if blocked >> k & 1 == 1 {
                        Scan::Blocked(cell)
                    } else {
                        Scan::Forced(cell)
                    };
                }
                pos += 64;
            }
        } else {
            let mut pos = from as usize; // the bit of cell from − 1
            loop {
                let blocked = window_ending(here, pos);
                let side = |s: &[u64]| window_ending(s, pos + 1) & !window_ending(s, pos);
                let forced = side(left) | side(right);
                let stop = blocked | forced;
                if stop != 0 {
                    let k = stop.leading_zeros() as usize;
                    let cell = (pos - k) as i64 - 1;
                    return if blocked >> (63 - k) & 1 == 1 {
                        Scan::Blocked(cell)
                    } else {
                        Scan::Forced(cell)
                    };
                }
                // The border bit 0 is blocked, so the scan stops before
                // running past the start of the line.
                pos -= 64;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scan one cell at a time, from its definition.
    fn scan_by_cells(g: &BitGrid, x: i64, y: i64, dx: i64, dy: i64) -> Scan {
        let (sx, sy) = (dy.abs(), dx.abs()); // the side axis
        let (mut cx, mut cy) = (x, y);
        loop {
            let (px, py) = (cx, cy);
            cx += dx;
            cy += dy;
            let along = if dy == 0 { cx } else { cy };
            if g.is_blocked(cx, cy) {
                return Scan::Blocked(along);
            }
            for s in [-1, 1] {
                let side_here = g.is_blocked(cx + s * sx, cy + s * sy);
                let side_back = g.is_blocked(px + s * sx, py + s * sy);
                if side_back && !side_here {
                    return Scan::Forced(along);
                }
            }
        }
    }

    #[test]
    fn word_scans_match_the_cell_by_cell_definition() {
        // Sizes around the word boundaries, random obstacles, every start
        // and direction.
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for (w, h) in [
            (1, 1),
            (5, 3),
            (62, 4),
            (63, 3),
            (64, 5),
            (65, 2),
            (130, 7),
            (3, 140),
        ] {
            for density in [5, 25, 60] {
                let blocked: Vec<bool> = (0..w * h).map(|_| next() % 100 < density).collect();
                let g = BitGrid::new(w, h, |x, y| blocked[(y * w + x) as usize]);
                for y in 0..i64::from(h) {
                    for x in 0..i64::from(w) {
                        if g.is_blocked(x, y) {
                            continue;
                        }
                        for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                            assert_eq!(
                                g.scan(x, y, dx, dy),
                                scan_by_cells(&g, x, y, dx, dy),
                                "{w}×{h} at ({x}, {y}) towards ({dx}, {dy})"
                            );
                        }
                    }
                }
            }
        }
    }
}
