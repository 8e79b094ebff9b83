//! The occupancy grid: free and blocked cells, parsed from the three input
//! forms, with the derived data the planners need (connected components for
//! instant "no path" answers, a summed-area table for obstacle rates).
//!
//! Cells are stored row-major with a one-cell blocked border around the map
//! ("padded" layout), so that a search never needs a bounds check: every
//! neighbour of an in-map cell has a valid index, and the border is blocked.

pub mod bathymetry;
pub mod bits;
pub mod clearance;
mod components;
pub mod current;
pub mod esri;
pub mod field;
pub mod frame;
pub mod geo;
pub mod hull;
pub mod image;
pub mod lonlat;
pub mod los;
mod parse;
pub mod rings;
pub mod ros;
mod ros_yaml;
pub mod zones;

use std::sync::{Arc, Mutex, OnceLock};

use serde::{Deserialize, Serialize};

pub use parse::{GridError, OccupancyOptions, DEFAULT_OCCUPIED_THRESHOLD};

/// The 8 moves in circular order, so that `d ± 1` are the adjacent bearings:
/// E, SE, S, SW, W, NW, N, NE (y grows downwards, row 0 first). Bit `d` of
/// a move mask stands for `DIRECTIONS[d]`.
pub(crate) const DIRECTIONS: [(i64, i64); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// A grid cell: `x` is the column (0 = left), `y` the row (0 = first input row).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Cell {
    pub x: u32,
    pub y: u32,
}

impl Cell {
    pub const fn new(x: u32, y: u32) -> Self {
        Self { x, y }
    }
}

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "({}, {})", self.x, self.y)
    }
}

/// A rectangular map of free and blocked cells.
#[derive(Debug, Clone)]
pub struct Grid {
    width: u32,
    height: u32,
    /// Padded row length: `width + 2`.
    stride: usize,
    /// `(width + 2) * (height + 2)` flags, border cells blocked.
    blocked: Vec<bool>,
    blocked_count: usize,
    /// 4-connected components of the free cells, computed on first use.
    components: OnceLock<components::Components>,
    /// The map as bit rows and columns, built on first use.
    bits: OnceLock<Arc<bits::BitGrid>>,
    /// Configuration spaces of the hull radii planned for, built on first use.
    hulls: HullCache,
}

/// How many hull radii a grid keeps configuration spaces for (a session
/// plans for one; a client comparing vehicles for a few).
const HULL_CACHE: usize = 4;

/// The grid's configuration spaces by hull radius, most recent last.
#[derive(Default)]
struct HullCache(Mutex<Vec<Arc<hull::HullMap>>>);

impl Clone for HullCache {
    fn clone(&self) -> Self {
        Self(Mutex::new(self.lock().clone()))
    }
}

impl std::fmt::Debug for HullCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let radii: Vec<f64> = self.lock().iter().map(|h| h.radius_cells()).collect();
        f.debug_tuple("HullCache").field(&radii).finish()
    }
}

impl HullCache {
    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<Arc<hull::HullMap>>> {
        // A panic while building a map leaves the cache as it was: usable.
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl Grid {
    /// Builds a grid from a row-major list of blocked flags (`width * height` long).
    ///
    /// # Panics
    /// When `blocked.len() != width * height` or a side is zero; parsers
    /// validate input before calling this.
    pub fn from_blocked(width: u32, height: u32, blocked: &[bool]) -> Self {
        assert!(width > 0 && height > 0, "grid sides must be positive");
        assert_eq!(blocked.len(), width as usize * height as usize);
        let stride = width as usize + 2;
        let mut padded = vec![true; stride * (height as usize + 2)];
        let mut blocked_count = 0;
        for (y, row) in blocked.chunks_exact(width as usize).enumerate() {
            let base = (y + 1) * stride + 1;
            padded[base..base + width as usize].copy_from_slice(row);
            blocked_count += row.iter().filter(|&&b| b).count();
        }
        Self {
            width,
            height,
            stride,
            blocked: padded,
            blocked_count,
            components: OnceLock::new(),
            bits: OnceLock::new(),
            hulls: HullCache::default(),
        }
    }

    /// An all-free grid.
    pub fn open(width: u32, height: u32) -> Self {
        Self::from_blocked(
            width,
            height,
            &vec![false; width as usize * height as usize],
        )
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    /// Number of cells, `width * height`.
    pub fn cell_count(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// Number of blocked cells.
    pub fn blocked_count(&self) -> usize {
        self.blocked_count
    }

    /// Whether `(x, y)` lies inside the map.
    pub fn contains(&self, x: i64, y: i64) -> bool {
        x >= 0 && y >= 0 && x < i64::from(self.width) && y < i64::from(self.height)
    }

    /// Whether `(x, y)` is blocked; everything outside the map is blocked.
    pub fn is_blocked_xy(&self, x: i64, y: i64) -> bool {
        if x < -1 || y < -1 || x > i64::from(self.width) || y > i64::from(self.height) {
            return true;
        }
        self.blocked[(y + 1) as usize * self.stride + (x + 1) as usize]
    }

    /// Whether the cell is inside the map and free.
    pub fn is_free(&self, cell: Cell) -> bool {
        !self.is_blocked_xy(i64::from(cell.x), i64::from(cell.y))
    }

    /// Marks a cell blocked or free. Cells outside the map are ignored.
    /// Derived data (the components) is recomputed on next use.
    pub fn set_blocked(&mut self, cell: Cell, blocked: bool) {
        if !self.contains(i64::from(cell.x), i64::from(cell.y)) {
            return;
        }
        let i = self.padded_index(cell);
        if self.blocked[i] != blocked {
            self.blocked[i] = blocked;
            if blocked {
                self.blocked_count += 1;
            } else {
                self.blocked_count -= 1;
            }
            self.forget_derived();
        }
    }

    /// Blocks cells `x0..=x1` of row `y` (within the map); returns how
    /// many were free. Derived data is recomputed on next use.
    ///
    /// # Panics
    /// When the run is not within the map.
    pub fn block_run(&mut self, y: u32, x0: u32, x1: u32) -> usize {
        let newly = self.block_run_kept(y, x0, x1);
        if newly > 0 {
            self.forget_derived();
        }
        newly
    }

    /// [`Grid::block_run`] without dropping the derived data: the caller
    /// calls [`Grid::forget_derived`] once its runs are done.
    pub(crate) fn block_run_kept(&mut self, y: u32, x0: u32, x1: u32) -> usize {
        assert!(
            y < self.height && x0 <= x1 && x1 < self.width,
            "a run within the map"
        );
        let base = (y as usize + 1) * self.stride + 1;
        let run = &mut self.blocked[base + x0 as usize..=base + x1 as usize];
        let newly = run.iter().filter(|&&b| !b).count();
        run.fill(true);
        self.blocked_count += newly;
        newly
    }

    /// Drops the derived data (components, bit rows, configuration
    /// spaces), to be rebuilt on next use; cheap when none was built.
    pub(crate) fn forget_derived(&mut self) {
        if self.components.get().is_some() {
            self.components = OnceLock::new();
        }
        if self.bits.get().is_some() {
            self.bits = OnceLock::new();
        }
        self.hulls
            .0
            .get_mut()
            .unwrap_or_else(|e| e.into_inner())
            .clear();
    }

    /// The map as bit rows (and columns) for block-based scans, built on
    /// first use.
    pub fn bits(&self) -> Arc<bits::BitGrid> {
        self.bits
            .get_or_init(|| {
                Arc::new(bits::BitGrid::new(self.width, self.height, |x, y| {
                    !self.is_free(Cell::new(x, y))
                }))
            })
            .clone()
    }

    /// The configuration space of a hull of `radius_cells` (cells), its
    /// centre clearances exact up to `cap_cells`, built on first use and
    /// kept for the most recent few. The lock is held while building, so
    /// concurrent users of one grid build it once.
    pub fn hull(&self, radius_cells: f64, cap_cells: f64) -> Arc<hull::HullMap> {
        self.hull_within(radius_cells, cap_cells, &crate::budget::Budget::unlimited())
            .expect("an unlimited budget never stops")
    }

    /// [`Grid::hull`] within a request's budget: a build it stops is not kept.
    pub fn hull_within(
        &self,
        radius_cells: f64,
        cap_cells: f64,
        budget: &crate::budget::Budget,
    ) -> Result<Arc<hull::HullMap>, crate::budget::Stopped> {
        let cap_cells = cap_cells.max(radius_cells);
        let mut cache = self.hulls.lock();
        if let Some(i) = cache.iter().position(|h| {
            h.radius_cells().to_bits() == radius_cells.to_bits()
                && h.cap_cells().to_bits() == cap_cells.to_bits()
        }) {
            let map = cache.remove(i);
            cache.push(Arc::clone(&map));
            return Ok(map);
        }
        let map = Arc::new(hull::HullMap::new_within(
            self,
            radius_cells,
            cap_cells,
            budget,
        )?);
        if cache.len() == HULL_CACHE {
            cache.remove(0);
        }
        cache.push(Arc::clone(&map));
        Ok(map)
    }

    /// Blocked cells / all cells of the whole map.
    pub fn obstacle_rate(&self) -> f64 {
        self.blocked_count as f64 / self.cell_count() as f64
    }

    /// The paper's obstacle rate `P` (eq. 1): blocked cells over all cells of
    /// the axis-aligned rectangle spanned by `a` and `b`, both inclusive.
    /// Both cells must lie inside the map.
    pub fn obstacle_rate_between(&self, a: Cell, b: Cell) -> f64 {
        let (x0, x1) = (a.x.min(b.x) as usize, a.x.max(b.x) as usize + 1);
        let (y0, y1) = (a.y.min(b.y) as usize, a.y.max(b.y) as usize + 1);
        // A direct count: a byte sum the compiler vectorises, cheaper than
        // building a summed-area table for the one or two queries a grid
        // usually serves (a 512×512 rectangle takes tens of microseconds).
        let count: usize = (y0..y1)
            .map(|y| {
                let row = (y + 1) * self.stride + 1;
                self.blocked[row + x0..row + x1]
                    .iter()
                    .map(|&b| usize::from(b))
                    .sum::<usize>()
            })
            .sum();
        count as f64 / ((x1 - x0) * (y1 - y0)) as f64
    }

    /// Whether a path between the two cells can exist: both free and in the
    /// same 4-connected component. With or without corner cutting, two cells
    /// are joined by an 8-connected path exactly when they are 4-connected
    /// (every allowed diagonal step has a free orthogonal cell beside it).
    pub fn connected(&self, a: Cell, b: Cell) -> bool {
        if !self.is_free(a) || !self.is_free(b) {
            return false;
        }
        let components = self
            .components
            .get_or_init(|| components::Components::label(self));
        components.of(a) == components.of(b)
    }

    /// Index of a cell in the padded layout. The cell must be inside the map.
    #[inline]
    pub(crate) fn padded_index(&self, cell: Cell) -> usize {
        (cell.y as usize + 1) * self.stride + cell.x as usize + 1
    }

    /// The cell at a padded index of an in-map cell.
    #[inline]
    pub(crate) fn cell_at(&self, index: usize) -> Cell {
        Cell::new(
            (index % self.stride - 1) as u32,
            (index / self.stride - 1) as u32,
        )
    }

    /// Padded row length.
    #[inline]
    pub(crate) fn stride(&self) -> usize {
        self.stride
    }

    /// The padded blocked flags.
    #[inline]
    pub(crate) fn blocked_padded(&self) -> &[bool] {
        &self.blocked
    }

    /// Size of the padded layout, the length of per-cell search buffers.
    pub(crate) fn padded_len(&self) -> usize {
        self.blocked.len()
    }

    /// The map as MovingAI-style rows (`.` free, `@` blocked).
    pub fn to_rows(&self) -> Vec<String> {
        (0..self.height)
            .map(|y| {
                (0..self.width)
                    .map(|x| {
                        if self.is_free(Cell::new(x, y)) {
                            '.'
                        } else {
                            '@'
                        }
                    })
                    .collect()
            })
            .collect()
    }
}
