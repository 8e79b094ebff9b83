//! 4-connected component labelling, so that "no path" is answered without a
//! search that would exhaust the start's whole component first.

use super::Grid;

/// Labels every free padded cell with its component number (1, 2, ...);
/// blocked cells get 0. Iterative flood fill: O(cells), no recursion.
pub(super) fn label(grid: &Grid) -> Vec<u32> {
    let blocked = grid.blocked_padded();
    let stride = grid.stride();
    let mut labels = vec![0u32; blocked.len()];
    let mut stack: Vec<usize> = Vec::new();
    let mut next = 0u32;
    for seed in 0..blocked.len() {
        if blocked[seed] || labels[seed] != 0 {
            continue;
        }
        next += 1;
        labels[seed] = next;
        stack.push(seed);
        while let Some(i) = stack.pop() {
            // The blocked border keeps every neighbour index in range.
            for n in [i - 1, i + 1, i - stride, i + stride] {
                if !blocked[n] && labels[n] == 0 {
                    labels[n] = next;
                    stack.push(n);
                }
            }
        }
    }
    labels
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
    fn relabels_after_an_edit() {
        let mut g = Grid::from_rows_str(&["...", "...", "..."]).unwrap();
        assert!(g.connected(Cell::new(0, 1), Cell::new(2, 1)));
        for y in 0..3 {
            g.set_blocked(Cell::new(1, y), true);
        }
        assert!(!g.connected(Cell::new(0, 1), Cell::new(2, 1)));
    }
}
