//! Built-in maps: two grids in the spirit of the paper's Tables I–II
//! (20×20 and 30×30, scattered blocks, start and goal in opposite corners).
//! The paper's own maps are not published; these are ours, fixed so that
//! results are reproducible.

use crate::grid::{Cell, Grid};

/// A built-in planning scenario.
#[derive(Debug, Clone, Copy)]
pub struct Preset {
    pub name: &'static str,
    pub description: &'static str,
    pub rows: &'static [&'static str],
    pub start: Cell,
    pub goal: Cell,
    pub resolution_m: f64,
}

impl Preset {
    /// The preset's grid.
    pub fn grid(&self) -> Grid {
        Grid::from_rows_str(self.rows).expect("built-in presets are valid")
    }
}

const PAPER_20X20: &[&str] = &[
    "....................",
    ".......@@@@.@@@.....",
    "............@@@.....",
    ".@.........@........",
    ".@........@@@@@.....",
    ".@........@@@@@..@..",
    ".@...........@@..@.@",
    "..@@@@...@@@@....@..",
    "..@@@@...@@@@.......",
    ".@@@@@...@@@@.......",
    "..@@@@..............",
    "....................",
    "....................",
    "....................",
    "..........@@@@......",
    "..........@@@@......",
    "...@@@....@@@@......",
    "..........@@@@......",
    "..@@.......@........",
    "..@@................",
];

const PAPER_30X30: &[&str] = &[
    "........@@....................",
    "......@.@@....................",
    "......@.@@@@@@@......@@@@.....",
    ".@......@@@@@@@...............",
    ".@@@@.....@@@@@...............",
    ".@....@@@...@@@@..............",
    ".@..........@@@@@@............",
    ".............@..@@............",
    ".............@..@@............",
    "...@.........@..@@..@@........",
    "...@................@@........",
    "...@...............@@.........",
    "...@................@@@@@@....",
    "@@@.....@@..........@@@@@@....",
    "@@@@@@@.@@..........@@@@@@....",
    "@@@@@@@.@@..........@@@@@@..@@",
    "........@@....@@@@.......@@@@@",
    "..@@@........@@@@@...@@@@@@.@@",
    "..@@@@@......@@@@@...@@@@...@@",
    "....@@@......@@@@@............",
    "....@@@.......@...@@@@........",
    "....@@@.......@...............",
    ".......@......@...............",
    ".....@@@......@...............",
    ".....@@...@...................",
    "..........@...................",
    ".......@@.@.......@@@.........",
    "@@@@...@@.........@@@.........",
    ".......@@.........@@@.........",
    "..................@@@.........",
];

/// All built-in presets.
pub const PRESETS: &[Preset] = &[
    Preset {
        name: "paper-20x20",
        description:
            "20×20 grid with scattered blocks, corner to corner (the paper's Table I setting)",
        rows: PAPER_20X20,
        start: Cell::new(1, 1),
        goal: Cell::new(18, 18),
        resolution_m: 1.0,
    },
    Preset {
        name: "paper-30x30",
        description:
            "30×30 grid with scattered blocks, corner to corner (the paper's Table II setting)",
        rows: PAPER_30X30,
        start: Cell::new(1, 1),
        goal: Cell::new(28, 28),
        resolution_m: 1.0,
    },
];

/// The preset with this name.
pub fn find(name: &str) -> Option<&'static Preset> {
    PRESETS.iter().find(|p| p.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid_and_endpoints_free() {
        for p in PRESETS {
            let g = p.grid();
            assert!(g.is_free(p.start) && g.is_free(p.goal), "{}", p.name);
            assert!(g.connected(p.start, p.goal), "{}", p.name);
        }
        assert_eq!(find("paper-30x30").map(|p| p.grid().width()), Some(30));
        assert!(find("nope").is_none());
    }
}
