//! The Esri ASCII grid (`.asc`): a header of `key value` lines, then the
//! rows of values, the northernmost first.
//!
//! Header keys (case-insensitive): `ncols`, `nrows`, `xllcorner` or
//! `xllcenter`, `yllcorner` or `yllcenter`, `cellsize`, and optionally
//! `NODATA_value` (default −9999). With `xllcorner` the numbers give the
//! outer corner of the lower-left cell; with `xllcenter` its centre. Values
//! are read at cell centres.

/// Why an Esri ASCII grid cannot be read. `line` counts from 1.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EsriError {
    #[error("line {line}: {detail}")]
    Header { line: usize, detail: String },
    #[error("the header lacks `{key}`")]
    Missing { key: &'static str },
    #[error("line {line}: value {index} (row {row}, column {column}) is not a number: `{text}`")]
    Value {
        line: usize,
        index: usize,
        row: usize,
        column: usize,
        text: String,
    },
    #[error("the grid has {found} values; its header promises {expected} (ncols × nrows)")]
    Count { found: usize, expected: usize },
    #[error("the grid has {cells} cells, more than the limit of {max_cells}")]
    TooLarge { cells: u64, max_cells: u64 },
}

/// A raster read from an Esri ASCII grid.
#[derive(Debug, Clone, PartialEq)]
pub struct EsriGrid {
    pub ncols: usize,
    pub nrows: usize,
    /// The x (longitude) of the lower-left cell's centre.
    pub x_center: f64,
    /// The y (latitude) of the lower-left cell's centre.
    pub y_center: f64,
    pub cellsize: f64,
    pub nodata: f64,
    /// Row-major values, the northernmost row first.
    pub values: Vec<f64>,
}

impl EsriGrid {
    /// Reads the text of an Esri ASCII grid of at most `max_cells` cells.
    pub fn parse(text: &str, max_cells: u64) -> Result<Self, EsriError> {
        let mut ncols = None;
        let mut nrows = None;
        let mut x = None;
        let mut y = None;
        let mut cellsize = None;
        let mut nodata = -9999.0;
        let mut lines = text.lines().enumerate().peekable();
        while let Some(&(i, line)) = lines.peek() {
            let mut words = line.split_whitespace();
            let Some(key) = words.next() else {
                lines.next();
                continue;
            };
            if !key.starts_with(|c: char| c.is_ascii_alphabetic()) {
                break;
            }
            lines.next();
            let header = |detail: String| EsriError::Header {
                line: i + 1,
                detail,
            };
            let value = words
                .next()
                .ok_or_else(|| header(format!("`{key}` has no value")))?;
            let number: f64 = value
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| header(format!("`{key}` is not a number: `{value}`")))?;
            let count = |v: f64| {
                if v >= 1.0 && v.fract() == 0.0 && v <= 1.0e9 {
                    Ok(v as usize)
                } else {
                    Err(header(format!(
                        "`{key}` must be a positive whole number, got {value}"
                    )))
                }
            };
            match key.to_ascii_lowercase().as_str() {
                "ncols" => ncols = Some(count(number)?),
                "nrows" => nrows = Some(count(number)?),
                "xllcorner" => x = Some((number, false)),
                "xllcenter" => x = Some((number, true)),
                "yllcorner" => y = Some((number, false)),
                "yllcenter" => y = Some((number, true)),
                "cellsize" if number > 0.0 => cellsize = Some(number),
                "cellsize" => {
                    return Err(header(format!("`cellsize` must be positive, got {value}")))
                }
                "nodata_value" => nodata = number,
                other => {
                    return Err(header(format!(
                        "unknown header key `{other}` (ncols, nrows, xllcorner, xllcenter, \
                         yllcorner, yllcenter, cellsize, NODATA_value)"
                    )))
                }
            }
        }
        let ncols = ncols.ok_or(EsriError::Missing { key: "ncols" })?;
        let nrows = nrows.ok_or(EsriError::Missing { key: "nrows" })?;
        let (x, x_is_center) = x.ok_or(EsriError::Missing {
            key: "xllcorner or xllcenter",
        })?;
        let (y, y_is_center) = y.ok_or(EsriError::Missing {
            key: "yllcorner or yllcenter",
        })?;
        let cellsize = cellsize.ok_or(EsriError::Missing { key: "cellsize" })?;
        let cells = (ncols as u64).saturating_mul(nrows as u64);
        if cells > max_cells {
            return Err(EsriError::TooLarge { cells, max_cells });
        }
        let expected = ncols * nrows;
        let mut values = Vec::with_capacity(expected);
        let mut found = 0usize;
        for (i, line) in lines {
            for word in line.split_whitespace() {
                let index = found;
                found += 1;
                if index >= expected {
                    continue;
                }
                let v: f64 = word
                    .parse()
                    .ok()
                    .filter(|v: &f64| !v.is_nan())
                    .ok_or_else(|| EsriError::Value {
                        line: i + 1,
                        index,
                        row: index / ncols,
                        column: index % ncols,
                        text: word.chars().take(40).collect(),
                    })?;
                values.push(v);
            }
        }
        if found != expected {
            return Err(EsriError::Count { found, expected });
        }
        let half = cellsize / 2.0;
        Ok(Self {
            ncols,
            nrows,
            x_center: if x_is_center { x } else { x + half },
            y_center: if y_is_center { y } else { y + half },
            cellsize,
            nodata,
            values,
        })
    }

    /// The value of cell (column, row-from-the-north), `None` for NODATA.
    pub fn value(&self, column: usize, row: usize) -> Option<f64> {
        let v = self.values[row * self.ncols + column];
        (v != self.nodata && v.is_finite()).then_some(v)
    }

    /// The x of the westernmost and easternmost cell centres.
    pub fn x_range(&self) -> (f64, f64) {
        (
            self.x_center,
            self.x_center + (self.ncols - 1) as f64 * self.cellsize,
        )
    }

    /// The y of the southernmost and northernmost cell centres.
    pub fn y_range(&self) -> (f64, f64) {
        (
            self.y_center,
            self.y_center + (self.nrows - 1) as f64 * self.cellsize,
        )
    }

    /// The value at (x, y), interpolated bilinearly between the four
    /// surrounding cell centres; `None` outside the centres' hull or when
    /// one of the four is NODATA.
    pub fn interpolate(&self, x: f64, y: f64) -> Option<f64> {
        let fx = (x - self.x_center) / self.cellsize;
        let fy_up = (y - self.y_center) / self.cellsize;
        let (max_x, max_y) = ((self.ncols - 1) as f64, (self.nrows - 1) as f64);
        if !(fx >= 0.0 && fx <= max_x && fy_up >= 0.0 && fy_up <= max_y) {
            return None;
        }
        let c0 = (fx.floor() as usize).min(self.ncols.saturating_sub(2));
        let u0 = (fy_up.floor() as usize).min(self.nrows.saturating_sub(2));
        let (c1, u1) = ((c0 + 1).min(self.ncols - 1), (u0 + 1).min(self.nrows - 1));
        let (tx, ty) = (fx - c0 as f64, fy_up - u0 as f64);
        let row = |up: usize| self.nrows - 1 - up;
        // A corner of zero weight (a point on a cell's edge) does not count,
        // even when it is NODATA.
        let mut sum = 0.0;
        for (c, u, w) in [
            (c0, u0, (1.0 - tx) * (1.0 - ty)),
            (c1, u0, tx * (1.0 - ty)),
            (c0, u1, (1.0 - tx) * ty),
            (c1, u1, tx * ty),
        ] {
            if w > 0.0 {
                sum += w * self.value(c, row(u))?;
            }
        }
        Some(sum)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str = "ncols 3\nNROWS 2\nxllcorner 10\nyllcorner 20\ncellsize 0.5\n\
                         NODATA_value -99\n1 2 3\n4 -99 6\n";

    #[test]
    fn corners_become_centres_and_rows_run_north_first() {
        let g = EsriGrid::parse(SMALL, 100).unwrap();
        assert_eq!((g.ncols, g.nrows), (3, 2));
        assert_eq!((g.x_center, g.y_center), (10.25, 20.25));
        assert_eq!(g.x_range(), (10.25, 11.25));
        assert_eq!(g.y_range(), (20.25, 20.75));
        // Row 0 is the northern one.
        assert_eq!(g.value(0, 0), Some(1.0));
        assert_eq!(g.value(1, 1), None);
        // The north-west centre is (10.25, 20.75), value 1.
        assert_eq!(g.interpolate(10.25, 20.75), Some(1.0));
        // On the northern edge, half-way between 1 and 2: the NODATA below
        // has no weight there.
        assert_eq!(g.interpolate(10.5, 20.75), Some(1.5));
        // Between 2, 3 (north) and NODATA, 6 (south): NODATA spoils it.
        assert_eq!(g.interpolate(11.0, 20.5), None);
        // On the northern edge, between 2 and 3.
        assert_eq!(g.interpolate(11.0, 20.75), Some(2.5));
        assert_eq!(g.interpolate(10.0, 20.5), None, "outside the centres");
    }

    #[test]
    fn bilinear_is_exact_on_a_plane() {
        let text = "ncols 3\nnrows 3\nxllcenter 0\nyllcenter 0\ncellsize 1\n\
                    2 3 4\n1 2 3\n0 1 2\n";
        let g = EsriGrid::parse(text, 100).unwrap();
        // The plane v = x + y (y north).
        for (x, y) in [(0.3, 0.9), (1.5, 1.25), (2.0, 2.0), (0.0, 0.0)] {
            let v = g.interpolate(x, y).unwrap();
            assert!((v - (x + y)).abs() < 1e-12, "{x} {y}: {v}");
        }
    }

    #[test]
    fn bad_files_say_what_is_wrong() {
        let e = |text: &str| EsriGrid::parse(text, 100).unwrap_err();
        assert_eq!(
            e("ncols 2\nnrows 1\nxllcorner 0\ncellsize 1\n1 2\n"),
            EsriError::Missing {
                key: "yllcorner or yllcenter"
            }
        );
        assert_eq!(
            e("ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n"),
            EsriError::Count {
                found: 3,
                expected: 2
            }
        );
        assert_eq!(
            e("ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n"),
            EsriError::Count {
                found: 1,
                expected: 2
            }
        );
        assert!(matches!(
            e("ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 x\n"),
            EsriError::Value {
                line: 6,
                index: 1,
                ..
            }
        ));
        assert!(matches!(
            e("ncols 2.5\nnrows 1\n"),
            EsriError::Header { line: 1, .. }
        ));
        assert!(matches!(
            e("ncols 2\nnrows 1\ncellsize -1\n"),
            EsriError::Header { line: 3, .. }
        ));
        assert!(matches!(
            e("ncols 20\nnrows 10\nxllcorner 0\nyllcorner 0\ncellsize 1\n"),
            EsriError::TooLarge { cells: 200, .. }
        ));
        assert!(matches!(
            e("ncols 2\nbogus 1\n"),
            EsriError::Header { line: 2, .. }
        ));
    }
}
