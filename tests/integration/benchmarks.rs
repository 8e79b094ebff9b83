//! BENCHMARKS.md takes every figure from one place: the figures the
//! benchmarks wrote (`benches/figures/*.json`, copied from a run's
//! `target/figures/`). Each table between `<!-- figures: FILE/TABLE -->` and
//! `<!-- end figures -->` is the rendering of that table; the target table,
//! between `<!-- targets -->` and `<!-- end targets -->`, is worked out from
//! the figures by the rules below; and every figure the prose quotes (a
//! number with a unit: ×, %, ms, µs, MB, MiB, KiB, plans/s) is one the
//! tables show; notes on earlier versions and profiles, whose figures no
//! table holds, are set apart as quotes (`> `). `UPDATE_BENCHMARKS=1`
//! rewrites the generated parts instead of failing.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde_json::Value;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every published figures file, by name.
fn figures() -> BTreeMap<String, Value> {
    let dir = root().join("benches/figures");
    let mut out = BTreeMap::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let text = std::fs::read_to_string(&path).unwrap();
            let value: Value =
                serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            out.insert(
                path.file_stem().unwrap().to_str().unwrap().to_string(),
                value,
            );
        }
    }
    out
}

/// The table `file/table`.
fn table<'a>(figures: &'a BTreeMap<String, Value>, id: &str) -> &'a Value {
    let (file, name) = id.split_once('/').expect("FILE/TABLE");
    let doc = figures
        .get(file)
        .unwrap_or_else(|| panic!("no benches/figures/{file}.json"));
    doc["tables"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["id"] == name)
        .unwrap_or_else(|| panic!("{file}.json has no table {name}"))
}

/// A Unix time as a date, `2026-12-20` (days to the civil calendar).
fn date(unix_s: u64) -> String {
    let z = (unix_s / 86_400) as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}")
}

/// A table as BENCHMARKS.md shows it: its caption with the run it comes
/// from, then the table; columns of numbers aligned right.
fn render(figures: &BTreeMap<String, Value>, id: &str) -> String {
    let t = table(figures, id);
    let doc = &figures[id.split_once('/').unwrap().0];
    let columns: Vec<&str> = t["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    let rows = t["rows"].as_array().unwrap();
    let numeric = |i: usize| {
        !rows.is_empty()
            && rows
                .iter()
                .all(|r| r[i].get("value").is_some() || r[i]["text"] == "—")
    };
    let mut out = format!(
        "{} (`{}`, {}, {}):\n\n| {} |\n|{}|\n",
        t["caption"].as_str().unwrap(),
        doc["command"].as_str().unwrap(),
        date(doc["unix_time_s"].as_u64().unwrap()),
        doc["machine"].as_str().unwrap(),
        columns.join(" | "),
        (0..columns.len())
            .map(|i| if numeric(i) { "---:" } else { "---" })
            .collect::<Vec<_>>()
            .join("|")
    );
    for r in rows {
        let cells: Vec<&str> = r
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["text"].as_str().unwrap())
            .collect();
        out.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    out
}

/// The cells of `id` whose column is `column`, with their rows' first cell.
fn column<'a>(
    figures: &'a BTreeMap<String, Value>,
    id: &str,
    column: &str,
) -> Vec<(&'a str, &'a Value)> {
    let t = table(figures, id);
    let i = t["columns"]
        .as_array()
        .unwrap()
        .iter()
        .position(|c| c == column)
        .unwrap_or_else(|| panic!("{id} has no column {column}"));
    t["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (r[0]["text"].as_str().unwrap(), &r[i]))
        .collect()
}

fn value(cell: &Value) -> f64 {
    cell["value"].as_f64().unwrap_or(f64::NAN)
}

/// A cell's text found by its row's first cell.
fn at<'a>(cells: &[(&str, &'a Value)], row: &str) -> &'a Value {
    cells
        .iter()
        .find(|(r, _)| r.contains(row))
        .map(|(_, c)| *c)
        .unwrap_or_else(|| panic!("no row {row}"))
}

fn text(cell: &Value) -> &str {
    cell["text"].as_str().unwrap()
}

/// One target: what it asks, what the figures show, and whether it is met.
struct Target {
    asks: String,
    measured: String,
    met: bool,
}

/// Every target, worked out from the figures.
fn targets(f: &BTreeMap<String, Value>) -> Vec<Target> {
    let mut out = Vec::new();
    let search = "search/side_by_side";
    let classic = column(f, search, "pf / classic");
    let improved = column(f, search, "pf / improved");
    let worst = |cells: &[(&str, &Value)]| {
        cells
            .iter()
            .min_by(|a, b| value(a.1).total_cmp(&value(b.1)))
            .map(|(r, c)| format!("{} on {r}", text(c)))
            .unwrap()
    };
    let min = |cells: &[(&str, &Value)]| {
        cells
            .iter()
            .map(|(_, c)| value(c))
            .fold(f64::INFINITY, f64::min)
    };
    out.push(Target {
        asks: "classic A* at least 3× faster per query than `pathfinding::astar` on every map, \
               improved A* faster still"
            .into(),
        measured: format!(
            "classic: worst {}; improved: worst {}",
            worst(&classic),
            worst(&improved)
        ),
        met: min(&classic) >= 3.0
            && classic
                .iter()
                .zip(&improved)
                .all(|(c, i)| value(i.1) > value(c.1)),
    });
    let verdicts = column(f, "expansions/whole_files", "target");
    let change = column(f, "expansions/whole_files", "change");
    let smoothed = column(f, "expansions/whole_files", "smoothed / optimal");
    let open: Vec<usize> = (0..verdicts.len())
        .filter(|&i| text(verdicts[i].1) != "reported")
        .collect();
    out.push(Target {
        asks: "at least 35 % fewer expansions than classic A* with the smoothed path within 5 % \
               of optimal, on the open maps"
            .into(),
        measured: open
            .iter()
            .map(|&i| {
                format!(
                    "{} {} / {}",
                    verdicts[i].0,
                    text(change[i].1),
                    text(smoothed[i].1)
                )
            })
            .collect::<Vec<_>>()
            .join(", "),
        met: open.iter().all(|&i| text(verdicts[i].1) == "met"),
    });
    let large = "large_maps/corner_to_corner";
    let cells = column(f, large, "cells");
    let time = column(f, large, "time");
    let per_cell = column(f, large, "per cell");
    let mega: Vec<usize> = (0..cells.len())
        .filter(|&i| value(cells[i].1) == 1_048_576.0)
        .collect();
    let slowest = mega.iter().map(|&i| value(time[i].1)).fold(0.0, f64::max);
    let most_bytes = mega
        .iter()
        .map(|&i| value(per_cell[i].1))
        .fold(0.0, f64::max);
    out.push(Target {
        asks: "1024² corner to corner under 50 ms; a few bytes a cell".into(),
        measured: format!(
            "slowest {slowest:.1} ms; at most {most_bytes:.1} B a cell for a cold query"
        ),
        met: slowest < 50.0 && most_bytes <= 16.0,
    });
    let body = column(f, "load_plans/plans", "body");
    let connections = column(f, "load_plans/plans", "connections");
    let rate = column(f, "load_plans/plans", "plans/s");
    let p99 = column(f, "load_plans/plans", "p99 ms");
    let errors = column(f, "load_plans/plans", "errors");
    let small: Vec<usize> = (0..body.len())
        .filter(|&i| text(body[i].1).contains("64×64") && value(connections[i].1) == 64.0)
        .collect();
    out.push(Target {
        asks: "at least 5000 plans/s on 64×64 maps with p99 under 10 ms at 64 connections".into(),
        measured: small
            .iter()
            .map(|&i| {
                format!(
                    "{}: {} plans/s, p99 {} ms",
                    text(body[i].1),
                    text(rate[i].1),
                    text(p99[i].1)
                )
            })
            .collect::<Vec<_>>()
            .join("; "),
        met: small.iter().all(|&i| {
            value(rate[i].1) >= 5000.0 && value(p99[i].1) < 10.0 && value(errors[i].1) == 0.0
        }),
    });
    let sessions = column(f, "load_sessions/sessions", "sessions");
    let lag = column(f, "load_sessions/sessions", "lag p99 ms");
    let verdict = column(f, "load_sessions/sessions", "target");
    let best = (0..sessions.len())
        .filter(|&i| text(verdict[i].1) == "met")
        .max_by(|&a, &b| value(sessions[a].1).total_cmp(&value(sessions[b].1)));
    out.push(Target {
        asks: "at least 500 live sessions with a state lag p99 under 20 ms, none dropped".into(),
        measured: match best {
            Some(i) => format!(
                "{} sessions: lag p99 {} ms",
                text(sessions[i].1),
                text(lag[i].1)
            ),
            None => "no level met".into(),
        },
        met: best.is_some_and(|i| value(sessions[i].1) >= 500.0),
    });
    let jps = column(f, search, "pf / jps");
    let jps_at = |map: &str| value(at(&jps, map));
    let jps_text = |map: &str| text(at(&jps, map)).to_string();
    out.push(Target {
        asks: "`jps` at least 10× faster than `pathfinding` on den520d, Berlin_0_256 and \
               Boston_0_512, at least 5× on random512-20 and maze512-1"
            .into(),
        measured: [
            "den520d",
            "Berlin_0_256",
            "Boston_0_512",
            "random512-20",
            "maze512-1",
        ]
        .iter()
        .map(|m| format!("{m} {}", jps_text(m)))
        .collect::<Vec<_>>()
        .join(", "),
        met: ["den520d", "Berlin_0_256", "Boston_0_512"]
            .iter()
            .all(|m| jps_at(m) >= 10.0)
            && ["random512-20", "maze512-1"]
                .iter()
                .all(|m| jps_at(m) >= 5.0),
    });
    let uniform = column(f, "currents/objective", "uniform / distance");
    let eddies = column(f, "currents/objective", "eddies / distance");
    let max = |cells: &[(&str, &Value)]| cells.iter().map(|(_, c)| value(c)).fold(0.0, f64::max);
    out.push(Target {
        asks: "planning for time in a current at most 2× planning for distance, 512² maps".into(),
        measured: format!(
            "uniform 0.3 m/s: at most {:.2}×; sampled eddies: at most {:.2}×",
            max(&uniform),
            max(&eddies)
        ),
        met: max(&uniform) <= 2.0 && max(&eddies) <= 2.0,
    });
    let ratios = column(f, "hull/warm", "hull / point");
    let worst_hull = max(&ratios);
    out.push(Target {
        asks: "planning for the hull at most 1.5× planning for a point, its configuration space \
               reused"
            .into(),
        measured: format!("at most {worst_hull:.2}×"),
        met: worst_hull <= 1.5,
    });
    let ros = column(f, "ros_maps/warehouse", "time");
    let slowest_request = ros
        .iter()
        .filter(|(stage, _)| stage.starts_with("request"))
        .map(|(_, c)| value(c))
        .fold(0.0, f64::max);
    out.push(Target {
        asks: "a 1.68 M pixel ROS map loaded and planned in under 300 ms".into(),
        measured: format!("slowest request {slowest_request:.1} ms"),
        met: slowest_request < 300.0,
    });
    let step = column(f, "simulation/dwa_step", "still water");
    let ten = value(at(&step, "10"));
    out.push(Target {
        asks: "one DWA step with 10 moving obstacles in at most 100 µs".into(),
        measured: format!("{} in still water", text(at(&step, "10"))),
        met: ten <= 100.0,
    });
    let outcome = column(f, "chart_transit/aegean", "outcome");
    let wall = column(f, "chart_transit/aegean", "wall time");
    let arrived = text(at(&outcome, "hold_s 60 s")) == "goal reached";
    let wall_s = value(at(&wall, "hold_s 60 s"));
    out.push(Target {
        asks: "the 296 km Aegean transit simulated offline to the goal in under 20 s".into(),
        measured: format!(
            "{}, in {} with `hold_s` 60 s",
            text(at(&outcome, "hold_s 60 s")),
            text(at(&wall, "hold_s 60 s"))
        ),
        met: arrived && wall_s < 20.0,
    });
    let tracked = column(f, "simulation/dwa_step_tracked", "estimator and DWA step");
    let tracked_us = value(at(&tracked, "10"));
    out.push(Target {
        asks: "one DWA step with 10 noisy tracked contacts, the estimator included, in at most \
               120 µs"
            .into(),
        measured: text(at(&tracked, "10")).to_string(),
        met: tracked_us <= 120.0,
    });
    let traffic = column(f, "traffic/traffic", "wall time");
    // The CLI's default seed.
    let traffic_s = value(at(&traffic, "1"));
    out.push(Target {
        asks: "`evaluate traffic --count 1000` in under 2 minutes on 2 cores".into(),
        measured: text(at(&traffic, "1")).to_string(),
        met: traffic_s < 120.0,
    });
    out
}

fn render_targets(f: &BTreeMap<String, Value>) -> String {
    let mut out = String::from("| # | target | measured | |\n|---|---|---|---|\n");
    for (i, t) in targets(f).iter().enumerate() {
        out.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            i + 1,
            t.asks,
            t.measured,
            if t.met { "met" } else { "**not met**" }
        ));
    }
    out
}

/// The page with every generated part rendered anew.
fn regenerate(page: &str, f: &BTreeMap<String, Value>) -> String {
    let mut out = String::new();
    let mut rest = page;
    loop {
        let next_table = rest.find("<!-- figures: ");
        let next_targets = rest.find("<!-- targets -->");
        let (at, targets) = match (next_table, next_targets) {
            (None, None) => break,
            (Some(a), Some(b)) if b < a => (b, true),
            (Some(a), _) => (a, false),
            (None, Some(b)) => (b, true),
        };
        let open_end = at + rest[at..].find("-->").unwrap() + 3;
        out.push_str(&rest[..open_end]);
        let close = if targets {
            "<!-- end targets -->"
        } else {
            "<!-- end figures -->"
        };
        let close_at = open_end
            + rest[open_end..]
                .find(close)
                .unwrap_or_else(|| panic!("{close} missing"));
        let body = if targets {
            render_targets(f)
        } else {
            let id = rest[at + "<!-- figures: ".len()..open_end - 3].trim();
            render(f, id)
        };
        out.push('\n');
        out.push_str(&body);
        rest = &rest[close_at..];
    }
    out.push_str(rest);
    out
}

/// The figures with units in prose, outside code and the generated parts.
fn quoted_figures(page: &str) -> Vec<String> {
    let mut prose = String::new();
    let mut generated = false;
    let mut fence = false;
    for line in page.lines() {
        if line.starts_with("```") {
            fence = !fence;
            continue;
        }
        if line.starts_with("<!-- figures: ") || line.starts_with("<!-- targets -->") {
            generated = true;
        }
        if line.starts_with("<!-- end ") {
            generated = false;
            continue;
        }
        if !fence && !generated && !line.starts_with('>') {
            prose.push_str(line);
            prose.push('\n');
        }
    }
    let units = ["plans/s", "MiB", "KiB", "MB", "ms", "µs", "×", "%"];
    let chars: Vec<char> = prose.chars().collect();
    let mut found = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let starts = chars[i].is_ascii_digit() && (i == 0 || !chars[i - 1].is_alphanumeric());
        if !starts {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < chars.len()
            && (chars[j].is_ascii_digit()
                || (chars[j] == '.' && chars.get(j + 1).is_some_and(char::is_ascii_digit))
                || (chars[j] == ' '
                    && chars.get(j + 1).is_some_and(char::is_ascii_digit)
                    && chars[i..j].iter().filter(|c| **c == ' ').count() < 3
                    && chars.get(j + 4).is_none_or(|c| !c.is_ascii_digit())))
        {
            j += 1;
        }
        let number: String = chars[i..j].iter().collect();
        let after: String = chars[j..(j + 8).min(chars.len())].iter().collect();
        let gap = if after.starts_with(' ') { 1 } else { 0 };
        if let Some(unit) = units.iter().find(|u| after[gap..].starts_with(**u)) {
            let sep = if *unit == "×" { "" } else { " " };
            found.push(format!("{number}{sep}{unit}"));
        }
        i = j.max(i + 1);
    }
    found
}

#[test]
fn benchmarks_md_takes_every_figure_from_the_benchmarks_files() {
    let f = figures();
    let path = root().join("BENCHMARKS.md");
    let page = std::fs::read_to_string(&path).unwrap();
    let fresh = regenerate(&page, &f);
    if std::env::var_os("UPDATE_BENCHMARKS").is_some() {
        std::fs::write(&path, &fresh).unwrap();
    } else {
        assert!(
            fresh == page,
            "BENCHMARKS.md's tables differ from benches/figures (rewrite them with \
             UPDATE_BENCHMARKS=1 cargo test --test integration benchmarks::)"
        );
    }
    // Every figure of the prose is one a table or a target shows.
    let shown: Vec<String> = {
        let mut texts = Vec::new();
        for doc in f.values() {
            for t in doc["tables"].as_array().unwrap() {
                for r in t["rows"].as_array().unwrap() {
                    for c in r.as_array().unwrap() {
                        texts.push(text(c).to_string());
                    }
                }
                texts.push(t["caption"].as_str().unwrap().to_string());
            }
        }
        texts.push(render_targets(&f));
        texts
    };
    let quoted = quoted_figures(&fresh);
    // A figure is shown when a cell holds it, or holds its number in a
    // column that names the unit (`1795` under `plans/s`).
    let unknown: Vec<&String> = quoted
        .iter()
        .filter(|q| {
            let number = q.split([' ', '×']).next().unwrap_or(q);
            !shown.iter().any(|s| s.contains(q.as_str()) || s == number)
        })
        .collect();
    assert!(
        unknown.is_empty(),
        "BENCHMARKS.md quotes figures no table holds: {unknown:?}"
    );
    assert!(quoted.len() >= 10, "only {} figures quoted", quoted.len());
}

#[test]
fn quoted_figures_are_found_in_prose() {
    let page = "took **59 µs** (2.67× the other), 1 309 105 nodes, −86.2 % and 14.4 ms; \
                `12 ms` in code\n<!-- figures: a/b -->\n| 3 ms |\n<!-- end figures -->\n\
                > before: 40 µs\n";
    assert_eq!(
        quoted_figures(page),
        ["59 µs", "2.67×", "86.2 %", "14.4 ms", "12 ms"]
    );
}
