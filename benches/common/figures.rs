//! The figures a benchmark reports, each in one place: every table is
//! printed as Markdown and written, with its numbers, to
//! `target/figures/<bench>.json` on every run. BENCHMARKS.md's tables and
//! its target table are generated from the published copies in
//! `benches/figures/` (copy a run's files there, then
//! `UPDATE_BENCHMARKS=1 cargo test --test integration benchmarks::`), and
//! the same test fails when a table, a target or a figure of its prose
//! disagrees with them.

use std::path::PathBuf;

use serde::Serialize;

/// One cell: its text as the table shows it, and its number when it has one.
#[derive(Debug, Clone, Serialize)]
pub struct Cell {
    pub text: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
}

/// Words.
pub fn text(s: impl Into<String>) -> Cell {
    Cell {
        text: s.into(),
        value: None,
    }
}

/// A number with `decimals` decimals, and a unit after a space (`""`: none).
pub fn num(v: f64, decimals: usize, unit: &str) -> Cell {
    let text = if unit.is_empty() {
        format!("{v:.decimals$}")
    } else {
        format!("{v:.decimals$} {unit}")
    };
    Cell {
        text,
        value: Some(v),
    }
}

/// A ratio, `2.67×`.
pub fn ratio(v: f64, decimals: usize) -> Cell {
    Cell {
        text: format!("{v:.decimals$}×"),
        value: Some(v),
    }
}

/// A percentage of `v` (a fraction), signed: `−86.2 %`.
pub fn percent_change(v: f64, decimals: usize) -> Cell {
    let p = v * 100.0;
    let text = if p < 0.0 {
        format!("−{:.decimals$} %", -p)
    } else {
        format!("+{p:.decimals$} %")
    };
    Cell {
        text,
        value: Some(v),
    }
}

/// A count, its thousands apart: `1 309 105`.
pub fn count(n: u64) -> Cell {
    let digits = n.to_string();
    let mut text = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            text.push(' ');
        }
        text.push(c);
    }
    Cell {
        text,
        value: Some(n as f64),
    }
}

/// One table: an id BENCHMARKS.md refers to it by, what it shows, its
/// columns and rows.
#[derive(Debug, Clone, Serialize)]
pub struct Table {
    pub id: String,
    pub caption: String,
    pub columns: Vec<String>,
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    pub fn row(&mut self, cells: Vec<Cell>) {
        assert_eq!(
            cells.len(),
            self.columns.len(),
            "table {}: a row of {} cells for {} columns",
            self.id,
            cells.len(),
            self.columns.len()
        );
        println!(
            "| {} |",
            cells
                .iter()
                .map(|c| c.text.as_str())
                .collect::<Vec<_>>()
                .join(" | ")
        );
        self.rows.push(cells);
    }
}

/// Every table of one benchmark's run.
#[derive(Debug, Serialize)]
pub struct Figures {
    /// The file's name: the bench, or the part of it that wrote it.
    pub bench: String,
    /// How the run was started.
    pub command: String,
    /// When it ended, seconds since 1970.
    pub unix_time_s: u64,
    pub machine: String,
    pub tables: Vec<Table>,
}

impl Figures {
    /// The figures of this run, to be written to `target/figures/<name>.json`.
    pub fn new(name: &str) -> Self {
        // The bench binary is `<bench>-<hash>`; cargo passes it `--bench`.
        let exe = std::env::current_exe().ok();
        let stem = exe
            .as_ref()
            .and_then(|p| p.file_stem())
            .and_then(|s| s.to_str())
            .unwrap_or(name);
        let bench = stem.rsplit_once('-').map_or(stem, |(b, _)| b);
        let args: Vec<String> = std::env::args()
            .skip(1)
            .filter(|a| a != "--bench")
            .collect();
        let command = if args.is_empty() {
            format!("cargo bench --bench {bench}")
        } else {
            format!("cargo bench --bench {bench} -- {}", args.join(" "))
        };
        Self {
            bench: name.to_string(),
            command,
            unix_time_s: 0,
            machine: machine(),
            tables: Vec::new(),
        }
    }

    /// Starts a table, printing its caption and header.
    pub fn table(&mut self, id: &str, caption: &str, columns: &[&str]) -> &mut Table {
        println!();
        println!("{caption}");
        println!();
        println!("| {} |", columns.join(" | "));
        println!(
            "|{}|",
            columns.iter().map(|_| "---").collect::<Vec<_>>().join("|")
        );
        self.tables.push(Table {
            id: id.to_string(),
            caption: caption.to_string(),
            columns: columns.iter().map(|c| c.to_string()).collect(),
            rows: Vec::new(),
        });
        self.tables.last_mut().expect("just pushed")
    }

    /// Writes the run's figures to `target/figures/<bench>.json`.
    pub fn write(mut self) {
        self.unix_time_s = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/figures");
        std::fs::create_dir_all(&dir).expect("target/figures can be made");
        let path = dir.join(format!("{}.json", self.bench));
        let text = serde_json::to_string_pretty(&self).expect("figures serialise");
        std::fs::write(&path, text + "\n").expect("the figures can be written");
        println!();
        println!("figures written to {}", path.display());
    }
}

/// The processor and how many threads it runs.
fn machine() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| {
            info.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown processor".to_string());
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{model}, {threads} threads")
}

/// When this run started: the first call's time. A benchmark with
/// criterion-only figures calls it before its first measurement, so that
/// criterion's files older than it are known as another run's.
pub fn run_started() -> std::time::SystemTime {
    static STARTED: std::sync::OnceLock<std::time::SystemTime> = std::sync::OnceLock::new();
    *STARTED.get_or_init(std::time::SystemTime::now)
}

/// A figure of this run as a cell, or "not measured" when there is none.
pub fn measured(figure: Option<f64>, cell: impl Fn(f64) -> Cell) -> Cell {
    figure.map_or_else(|| text("not measured"), cell)
}

/// The median time criterion measured for `group`/`function` in this run
/// (since [`run_started`]), seconds, from its
/// `target/criterion/…/new/estimates.json`; `None` when this run did not
/// measure it (a filter left it out, say).
pub fn criterion_median_s(group: &str, function: &str) -> Option<f64> {
    let since = run_started();
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("target/criterion")
        .join(criterion_dir(group))
        .join(criterion_dir(function))
        .join("new/estimates.json");
    let fresh = std::fs::metadata(&path)
        .and_then(|m| m.modified())
        .is_ok_and(|t| t >= since);
    if !fresh {
        return None;
    }
    let text = std::fs::read_to_string(&path).ok()?;
    let estimates: serde_json::Value = serde_json::from_str(&text).ok()?;
    estimates["median"]["point_estimate"]
        .as_f64()
        .map(|ns| ns * 1e-9)
}

/// A name as criterion makes it a directory: characters a file name cannot
/// hold become `_`.
fn criterion_dir(name: &str) -> String {
    name.chars()
        .map(|c| match c {
            '?' | '"' | '/' | '\\' | '*' | '<' | '>' | ':' | '|' | '^' => '_',
            c => c,
        })
        .collect()
}
