//! The three grid input forms: MovingAI-style `rows`, a ROS-style
//! `occupancy` grid, and the text of a MovingAI `.map` file.

use super::Grid;

/// Occupancy values at or above this are blocked (ROS `map_server`'s 0.65).
pub const DEFAULT_OCCUPIED_THRESHOLD: i64 = 65;

/// How occupancy values map to free and blocked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OccupancyOptions {
    /// Values `>= occupied_threshold` are blocked; must be in `1..=100`.
    pub occupied_threshold: i64,
    /// Whether unknown cells (`-1`) are free; by default they are blocked.
    pub unknown_is_free: bool,
}

impl Default for OccupancyOptions {
    fn default() -> Self {
        Self {
            occupied_threshold: DEFAULT_OCCUPIED_THRESHOLD,
            unknown_is_free: false,
        }
    }
}

/// Why a grid could not be built: what is wrong and where (row, column,
/// index or field).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    #[error("the grid has no rows")]
    NoRows,
    #[error("row {row} is empty; every row needs at least one cell")]
    EmptyRow { row: usize },
    #[error(
        "row {row} has {found} cells but row 0 has {expected}; all rows must have the same length"
    )]
    RaggedRow {
        row: usize,
        expected: usize,
        found: usize,
    },
    #[error("row {row}, column {column}: unknown cell character {ch:?}; free cells are '.', 'G', 'S' and blocked cells '@', 'O', 'T', 'W', '#'")]
    UnknownCharacter { row: usize, column: usize, ch: char },
    #[error("the grid has {cells} cells, more than the limit of {max_cells}")]
    TooLarge {
        cells: u64,
        max_cells: u64,
        field: &'static str,
    },
    #[error("{field} must be positive, got {value}")]
    NonPositiveSide { field: &'static str, value: i64 },
    #[error("data has {found} values but width × height = {expected}")]
    DataLength { expected: u64, found: usize },
    #[error("data[{index}] = {value}; occupancy values are -1 (unknown) or 0..=100")]
    OccupancyValue { index: usize, value: i64 },
    #[error("occupied_threshold must be within 1..=100, got {value}")]
    Threshold { value: i64 },
    #[error("MovingAI map, line {line}: {message}")]
    MovingAi { line: usize, message: String },
}

/// Whether a MovingAI terrain character is blocked, or `None` when unknown.
#[inline]
fn blocked_char(b: u8) -> Option<bool> {
    match b {
        b'.' | b'G' | b'S' => Some(false),
        b'@' | b'O' | b'T' | b'W' | b'#' => Some(true),
        _ => None,
    }
}

fn check_cells(cells: u64, max_cells: u64, field: &'static str) -> Result<(), GridError> {
    if cells > max_cells {
        return Err(GridError::TooLarge {
            cells,
            max_cells,
            field,
        });
    }
    Ok(())
}

/// Appends one row's flags; the row must be `width` cells (`width == 0`: the first row sets it).
fn push_row(row: &str, index: usize, width: usize, out: &mut Vec<bool>) -> Result<(), GridError> {
    for (byte_pos, &b) in row.as_bytes().iter().enumerate() {
        match blocked_char(b) {
            Some(blocked) => out.push(blocked),
            None => {
                let ch = row[byte_pos..].chars().next().unwrap_or('\u{FFFD}');
                return Err(GridError::UnknownCharacter {
                    row: index,
                    column: row[..byte_pos].chars().count(),
                    ch,
                });
            }
        }
    }
    if row.is_empty() {
        return Err(GridError::EmptyRow { row: index });
    }
    if row.len() != width {
        return Err(GridError::RaggedRow {
            row: index,
            expected: width,
            found: row.len(),
        });
    }
    Ok(())
}

impl Grid {
    /// Parses equal-length rows of MovingAI characters.
    pub fn from_rows<S: AsRef<str>>(rows: &[S], max_cells: u64) -> Result<Self, GridError> {
        let first = rows.first().ok_or(GridError::NoRows)?.as_ref();
        let width = first.len();
        if width == 0 {
            return Err(GridError::EmptyRow { row: 0 });
        }
        check_cells(rows.len() as u64 * width as u64, max_cells, "/rows")?;
        let mut blocked = Vec::with_capacity(rows.len() * width);
        for (i, row) in rows.iter().enumerate() {
            push_row(row.as_ref(), i, width, &mut blocked)?;
        }
        let (w, h) = side_u32(width, rows.len())?;
        Ok(Self::from_blocked(w, h, &blocked))
    }

    /// [`Grid::from_rows`] without a size limit, for maps built in code and tests.
    pub fn from_rows_str(rows: &[&str]) -> Result<Self, GridError> {
        Self::from_rows(rows, u64::MAX)
    }

    /// Parses a ROS `nav_msgs/OccupancyGrid`-style grid: row-major `data`
    /// of `-1` (unknown) or `0..=100` (occupancy probability in percent).
    pub fn from_occupancy(
        width: i64,
        height: i64,
        data: &[i64],
        options: OccupancyOptions,
        max_cells: u64,
    ) -> Result<Self, GridError> {
        for (field, value) in [("width", width), ("height", height)] {
            if value <= 0 {
                return Err(GridError::NonPositiveSide { field, value });
            }
        }
        let cells = (width as u64).saturating_mul(height as u64);
        check_cells(cells, max_cells, "/occupancy")?;
        if !(1..=100).contains(&options.occupied_threshold) {
            return Err(GridError::Threshold {
                value: options.occupied_threshold,
            });
        }
        if data.len() as u64 != cells {
            return Err(GridError::DataLength {
                expected: cells,
                found: data.len(),
            });
        }
        let mut blocked = Vec::with_capacity(data.len());
        for (index, &value) in data.iter().enumerate() {
            blocked.push(match value {
                -1 => !options.unknown_is_free,
                0..=100 => value >= options.occupied_threshold,
                _ => return Err(GridError::OccupancyValue { index, value }),
            });
        }
        let (w, h) = side_u32(width as usize, height as usize)?;
        Ok(Self::from_blocked(w, h, &blocked))
    }

    /// Parses the text of a MovingAI `.map` file (LF, CRLF or CR line endings).
    pub fn from_movingai(text: &str, max_cells: u64) -> Result<Self, GridError> {
        let err = |line: usize, message: String| GridError::MovingAi { line, message };
        // Old Mac files end their lines with a lone CR.
        let separator = if text.contains('\n') { '\n' } else { '\r' };
        let mut lines = text
            .split(separator)
            .map(|l| l.strip_suffix('\r').unwrap_or(l))
            .enumerate();
        let mut header = |want: &str| -> Result<(usize, String), GridError> {
            let (n, l) = lines
                .next()
                .ok_or_else(|| err(0, format!("the file ends before the `{want}` line")))?;
            Ok((n + 1, l.trim().to_string()))
        };
        let (n, type_line) = header("type")?;
        if !type_line.starts_with("type ") {
            return Err(err(
                n,
                format!("expected `type octile`, found {type_line:?}"),
            ));
        }
        let mut height = None;
        let mut width = None;
        for _ in 0..2 {
            let (n, l) = header("height/width")?;
            let (key, value) = l.split_once(char::is_whitespace).unwrap_or((&l, ""));
            let value: i64 = value
                .trim()
                .parse()
                .map_err(|_| err(n, format!("expected `height N` or `width N`, found {l:?}")))?;
            if value <= 0 {
                return Err(err(n, format!("{key} must be positive, got {value}")));
            }
            match key {
                "height" if height.is_none() => height = Some(value as u64),
                "width" if width.is_none() => width = Some(value as u64),
                _ => {
                    return Err(err(
                        n,
                        format!("expected `height N` or `width N`, found {l:?}"),
                    ))
                }
            }
        }
        let (height, width) = (height.unwrap_or(0), width.unwrap_or(0));
        check_cells(height.saturating_mul(width), max_cells, "/movingai")?;
        let (n, map_line) = header("map")?;
        if map_line != "map" {
            return Err(err(n, format!("expected `map`, found {map_line:?}")));
        }
        let mut blocked = Vec::with_capacity((height * width) as usize);
        let mut rows = 0usize;
        for (n, line) in lines {
            if rows as u64 == height {
                if !line.trim().is_empty() {
                    return Err(err(
                        n + 1,
                        format!("the header declares {height} rows, but more follow"),
                    ));
                }
                continue;
            }
            push_row(line, rows, width as usize, &mut blocked).map_err(|e| match e {
                // The width to match is the header's, not row 0's.
                GridError::RaggedRow { row, found, .. } => err(
                    n + 1,
                    format!(
                        "map row {row} has {found} cells but the header declares width {width}"
                    ),
                ),
                e => err(n + 1, e.to_string()),
            })?;
            rows += 1;
        }
        if (rows as u64) < height {
            return Err(err(
                0,
                format!("the header declares {height} rows, but the file has {rows}"),
            ));
        }
        let (w, h) = side_u32(width as usize, height as usize)?;
        Ok(Self::from_blocked(w, h, &blocked))
    }
}

fn side_u32(width: usize, height: usize) -> Result<(u32, u32), GridError> {
    match (u32::try_from(width), u32::try_from(height)) {
        (Ok(w), Ok(h)) if w < u32::MAX - 2 && h < u32::MAX - 2 => Ok((w, h)),
        _ => Err(GridError::TooLarge {
            cells: (width as u64).saturating_mul(height as u64),
            max_cells: u64::from(u32::MAX),
            field: "",
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Cell;

    #[test]
    fn rows_accept_every_movingai_character() {
        let g = Grid::from_rows_str(&[".GS@O", "TW#.."]).unwrap();
        assert_eq!((g.width(), g.height()), (5, 2));
        let free: Vec<bool> = (0..5).map(|x| g.is_free(Cell::new(x, 0))).collect();
        assert_eq!(free, [true, true, true, false, false]);
        let free: Vec<bool> = (0..5).map(|x| g.is_free(Cell::new(x, 1))).collect();
        assert_eq!(free, [false, false, false, true, true]);
        assert_eq!(g.blocked_count(), 5);
    }

    #[test]
    fn ragged_rows_name_the_row() {
        let e = Grid::from_rows_str(&["...", "..", "..."]).unwrap_err();
        assert_eq!(
            e,
            GridError::RaggedRow {
                row: 1,
                expected: 3,
                found: 2
            }
        );
    }

    #[test]
    fn unknown_characters_name_row_and_column() {
        let e = Grid::from_rows_str(&["...", ".é?"]).unwrap_err();
        assert_eq!(
            e,
            GridError::UnknownCharacter {
                row: 1,
                column: 1,
                ch: 'é'
            }
        );
        let e = Grid::from_rows_str(&["..x"]).unwrap_err();
        assert_eq!(
            e,
            GridError::UnknownCharacter {
                row: 0,
                column: 2,
                ch: 'x'
            }
        );
    }

    #[test]
    fn empty_inputs_are_rejected() {
        assert_eq!(Grid::from_rows_str(&[]).unwrap_err(), GridError::NoRows);
        assert_eq!(
            Grid::from_rows_str(&[""]).unwrap_err(),
            GridError::EmptyRow { row: 0 }
        );
    }

    #[test]
    fn row_limit_is_checked_before_parsing() {
        let e = Grid::from_rows(&["....", "...."], 7).unwrap_err();
        assert!(matches!(
            e,
            GridError::TooLarge {
                cells: 8,
                max_cells: 7,
                ..
            }
        ));
    }

    #[test]
    fn occupancy_thresholds_and_unknown() {
        let data = [0, 64, 65, 100, -1, 30];
        let g = Grid::from_occupancy(3, 2, &data, OccupancyOptions::default(), 100).unwrap();
        let free: Vec<bool> = (0..6).map(|i| g.is_free(Cell::new(i % 3, i / 3))).collect();
        assert_eq!(free, [true, true, false, false, false, true]);
        let opts = OccupancyOptions {
            occupied_threshold: 50,
            unknown_is_free: true,
        };
        let g = Grid::from_occupancy(3, 2, &data, opts, 100).unwrap();
        let free: Vec<bool> = (0..6).map(|i| g.is_free(Cell::new(i % 3, i / 3))).collect();
        assert_eq!(free, [true, false, false, false, true, true]);
    }

    #[test]
    fn occupancy_errors() {
        let o = OccupancyOptions::default();
        assert_eq!(
            Grid::from_occupancy(2, 2, &[0, 0, 0], o, 100).unwrap_err(),
            GridError::DataLength {
                expected: 4,
                found: 3
            }
        );
        let e = Grid::from_occupancy(2, 1, &[0, 101], o, 100).unwrap_err();
        assert_eq!(
            e,
            GridError::OccupancyValue {
                index: 1,
                value: 101
            }
        );
        let e = Grid::from_occupancy(0, 1, &[], o, 100).unwrap_err();
        assert_eq!(
            e,
            GridError::NonPositiveSide {
                field: "width",
                value: 0
            }
        );
        let e = Grid::from_occupancy(1 << 31, 1 << 31, &[], o, 1 << 22).unwrap_err();
        assert!(matches!(e, GridError::TooLarge { .. }));
    }

    #[test]
    fn movingai_text_with_crlf() {
        let text = "type octile\r\nheight 2\r\nwidth 3\r\nmap\r\n.@.\r\nT..\r\n";
        let g = Grid::from_movingai(text, 100).unwrap();
        assert_eq!((g.width(), g.height()), (3, 2));
        assert!(!g.is_free(Cell::new(1, 0)));
        assert!(!g.is_free(Cell::new(0, 1)));
        assert_eq!(g.blocked_count(), 2);
    }

    #[test]
    fn movingai_errors_carry_the_line() {
        let short = "type octile\nheight 3\nwidth 2\nmap\n..\n..\n";
        assert!(matches!(
            Grid::from_movingai(short, 100),
            Err(GridError::MovingAi { .. })
        ));
        let ragged = "type octile\nheight 2\nwidth 2\nmap\n..\n...\n";
        match Grid::from_movingai(ragged, 100).unwrap_err() {
            GridError::MovingAi { line, message } => {
                assert_eq!(line, 6);
                assert_eq!(
                    message,
                    "map row 1 has 3 cells but the header declares width 2"
                );
            }
            e => panic!("unexpected {e:?}"),
        }
        // Row 0 itself too wide: measured against the header, not itself.
        let wide = "type octile\nheight 2\nwidth 3\nmap\n....\n...\n";
        match Grid::from_movingai(wide, 100).unwrap_err() {
            GridError::MovingAi { line, message } => {
                assert_eq!(line, 5);
                assert_eq!(
                    message,
                    "map row 0 has 4 cells but the header declares width 3"
                );
            }
            e => panic!("unexpected {e:?}"),
        }
        // CR-only line endings read like LF ones, with real line numbers.
        let cr = "type octile\rheight 2\rwidth 3\rmap\r...\r.@.\r";
        let g = Grid::from_movingai(cr, 100).unwrap();
        assert_eq!((g.width(), g.height(), g.blocked_count()), (3, 2, 1));
        match Grid::from_movingai("type octile\rheight 2\rwidth 3\rmap\r...\r.x.\r", 100) {
            Err(GridError::MovingAi { line, .. }) => assert_eq!(line, 6),
            other => panic!("unexpected {other:?}"),
        }
        let no_header = "height 2\nwidth 2\nmap\n..\n..\n";
        assert!(matches!(
            Grid::from_movingai(no_header, 100),
            Err(GridError::MovingAi { line: 1, .. })
        ));
        let huge = "type octile\nheight 100000\nwidth 100000\nmap\n";
        assert!(matches!(
            Grid::from_movingai(huge, 1 << 22),
            Err(GridError::TooLarge { .. })
        ));
    }
}
