//! 4-connected component labelling, so that "no path" is answered without a
//! search that would exhaust the start's whole component first.
//!
//! The map is taken as runs of free cells, row by row; runs that overlap a
//! run of the row above are joined in a union-find. Runs are far fewer than
//! cells on real maps and are found by a linear scan, so labelling a
//! 512×512 map costs a fraction of a millisecond, and the labels take 12
//! bytes per run instead of 4 per cell.

use super::{Cell, Grid};

/// Bits of the north-west and north-east moves in a move mask.
const NW: usize = 5;
const NE: usize = 7;

/// A horizontal run of free cells `x0..x1` in one row.
#[derive(Debug, Clone, Copy)]
struct Run {
    x0: u32,
    x1: u32,
    /// Component number once labelling is done; a union-find parent before.
    label: u32,
}

/// The free cells' 4-connected components.
#[derive(Debug, Clone)]
pub(super) struct Components {
    runs: Vec<Run>,
    /// `row_start[y]..row_start[y + 1]` are row `y`'s runs, left to right.
    row_start: Vec<u32>,
}

impl Components {
    pub(super) fn label(grid: &Grid) -> Self {
        Self::label_with(grid, grid.blocked_padded(), None)
    }

    /// Components of the cells not in `blocked` (padded like the grid's).
    /// With `moves` (a legal-move mask per padded cell, bits in
    /// [`super::DIRECTIONS`] order), a diagonal move between
    /// two runs that do not touch joins them too: a hull may pass a
    /// diagonal whose orthogonal cells it cannot stand on.
    pub(super) fn label_with(grid: &Grid, blocked: &[bool], moves: Option<&[u8]>) -> Self {
        let (w, h) = (grid.width() as usize, grid.height() as usize);
        let stride = grid.stride();
        let mut runs: Vec<Run> = Vec::new();
        let mut row_start = Vec::with_capacity(h + 1);
        let mut parent: Vec<u32> = Vec::new();
        for y in 0..h {
            let row = &blocked[(y + 1) * stride + 1..][..w];
            let first = runs.len();
            row_start.push(first as u32);
            let mut x = 0;
            while x < w {
                match row[x..].iter().position(|&b| !b) {
                    None => break,
                    Some(skip) => x += skip,
                }
                let len = row[x..].iter().position(|&b| b).unwrap_or(w - x);
                let id = runs.len() as u32;
                runs.push(Run {
                    x0: x as u32,
                    x1: (x + len) as u32,
                    label: 0,
                });
                parent.push(id);
                x += len;
            }
            // Join each run with the overlapping runs of the row above.
            if y > 0 {
                let above = row_start[y - 1] as usize..first;
                let mut a = above.start;
                for r in first..runs.len() {
                    while a < above.end && runs[a].x1 <= runs[r].x0 {
                        a += 1;
                    }
                    let mut k = a;
                    while k < above.end && runs[k].x0 < runs[r].x1 {
                        union(&mut parent, k as u32, r as u32);
                        k += 1;
                    }
                }
                if let Some(moves) = moves {
                    // Diagonals up from a run's two ends (NW from its first
                    // cell, NE from its last) into runs that do not overlap it.
                    for r in first..runs.len() {
                        let (x0, x1) = (runs[r].x0 as usize, runs[r].x1 as usize);
                        let row = (y + 1) * stride + 1;
                        for (x, d, ux) in [(x0, NW, x0.wrapping_sub(1)), (x1 - 1, NE, x1)] {
                            if ux < w && moves[row + x] & (1 << d) != 0 {
                                let above = &runs[row_start[y - 1] as usize..first];
                                let i = above.partition_point(|a| (a.x1 as usize) <= ux);
                                if above.get(i).is_some_and(|a| a.x0 as usize <= ux) {
                                    let k = row_start[y - 1] as usize + i;
                                    union(&mut parent, k as u32, r as u32);
                                }
                            }
                        }
                    }
                }
            }
        }
        row_start.push(runs.len() as u32);
        // Roots become component numbers 1, 2, ... in scan order.
        let mut number = vec![0u32; runs.len()];
        let mut next = 0;
        for (r, run) in runs.iter_mut().enumerate() {
            let root = find(&mut parent, r as u32) as usize;
            if number[root] == 0 {
                next += 1;
                number[root] = next;
            }
            run.label = number[root];
        }
        Self { runs, row_start }
    }

    /// The component of a cell inside the map; `None` when it is blocked.
    pub(super) fn of(&self, cell: Cell) -> Option<u32> {
        let y = cell.y as usize;
        let row = &self.runs[self.row_start[y] as usize..self.row_start[y + 1] as usize];
        let i = row.partition_point(|r| r.x1 <= cell.x);
        row.get(i).filter(|r| r.x0 <= cell.x).map(|r| r.label)
    }
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        // Path halving.
        let grand = parent[parent[x as usize] as usize];
        parent[x as usize] = grand;
        x = grand;
    }
    x
}

fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        // The older run stays the root: roots point backwards in scan order.
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        parent[hi as usize] = lo;
    }
}

#[cfg(test)]
mod tests {
    use crate::grid::{Cell, Grid};

    #[test]
    fn wall_splits_the_map_in_two() {
        let g = Grid::from_rows_str(&["..@..", "..@..", "..@.."]).unwrap();
        assert!(g.connected(Cell::new(0, 0), Cell::new(1, 2)));
        assert!(!g.connected(Cell::new(0, 0), Cell::new(4, 0)));
        assert!(g.connected(Cell::new(3, 0), Cell::new(4, 2)));
    }

    #[test]
    fn diagonal_gap_does_not_connect() {
        // The only link between the two free cells is a diagonal squeeze.
        let g = Grid::from_rows_str(&[".@", "@."]).unwrap();
        assert!(!g.connected(Cell::new(0, 0), Cell::new(1, 1)));
    }

    #[test]
    fn blocked_cells_are_never_connected() {
        let g = Grid::from_rows_str(&[".@."]).unwrap();
        assert!(!g.connected(Cell::new(1, 0), Cell::new(1, 0)));
        assert!(g.connected(Cell::new(2, 0), Cell::new(2, 0)));
    }

    #[test]
    fn matches_a_flood_fill_on_random_maps() {
        let mut seed = 11u64;
        for (w, h, rate) in [(37, 23, 0.3), (64, 64, 0.45), (5, 90, 0.2), (90, 3, 0.5)] {
            let blocked: Vec<bool> = (0..w * h)
                .map(|_| {
                    seed = seed
                        .wrapping_mul(6_364_136_223_846_793_005)
                        .wrapping_add(1_442_695_040_888_963_407);
                    ((seed >> 11) as f64 / (1u64 << 53) as f64) < rate
                })
                .collect();
            let g = Grid::from_blocked(w, h, &blocked);
            // Reference: flood fill from each free cell.
            let mut reference = vec![0u32; (w * h) as usize];
            let mut next = 0;
            for seed_cell in 0..(w * h) as usize {
                if blocked[seed_cell] || reference[seed_cell] != 0 {
                    continue;
                }
                next += 1;
                let mut stack = vec![seed_cell];
                reference[seed_cell] = next;
                while let Some(i) = stack.pop() {
                    let (x, y) = ((i as u32 % w) as i64, (i as u32 / w) as i64);
                    for (nx, ny) in [(x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)] {
                        if g.contains(nx, ny) {
                            let n = (ny as u32 * w + nx as u32) as usize;
                            if !blocked[n] && reference[n] == 0 {
                                reference[n] = next;
                                stack.push(n);
                            }
                        }
                    }
                }
            }
            let cells: Vec<Cell> = (0..h)
                .flat_map(|y| (0..w).map(move |x| Cell::new(x, y)))
                .collect();
            for (i, &a) in cells.iter().enumerate().step_by(3) {
                for (j, &b) in cells.iter().enumerate().step_by(7) {
                    let same = !blocked[i] && !blocked[j] && reference[i] == reference[j];
                    assert_eq!(g.connected(a, b), same, "{w}x{h}: {a} {b}");
                }
            }
        }
    }

    #[test]
    fn relabels_after_an_edit() {
        let mut g = Grid::from_rows_str(&["...", "...", "..."]).unwrap();
        assert!(g.connected(Cell::new(0, 1), Cell::new(2, 1)));
        for y in 0..3 {
            g.set_blocked(Cell::new(1, y), true);
        }
        assert!(!g.connected(Cell::new(0, 1), Cell::new(2, 1)));
    }
}
