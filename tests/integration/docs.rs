//! The documentation keeps its word: every relative link in README.md,
//! BENCHMARKS.md and `docs/` leads to a file that exists (and to a heading
//! of it, for `#anchors`), every chapter is reachable from the index, and
//! every request shown (a `sh` block with `curl`) is run, as written, with
//! real curl against the real binary.

use std::path::{Path, PathBuf};

use crate::common::Binary;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every Markdown page of the documentation.
fn pages() -> Vec<PathBuf> {
    let mut pages = vec![root().join("README.md"), root().join("BENCHMARKS.md")];
    let mut chapters: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    chapters.sort();
    pages.extend(chapters);
    pages
}

/// A fenced code block: its info string, its text and the line it starts on.
struct Block {
    info: String,
    text: String,
    line: usize,
}

/// The page's text outside code (fenced blocks and inline code blanked)
/// and its fenced blocks.
fn split(page: &str) -> (String, Vec<Block>) {
    let mut prose = String::new();
    let mut blocks = Vec::new();
    let mut open: Option<Block> = None;
    for (i, line) in page.lines().enumerate() {
        let fence = line.trim_start().starts_with("```");
        match (&mut open, fence) {
            (None, true) => {
                open = Some(Block {
                    info: line.trim_start().trim_start_matches('`').trim().to_string(),
                    text: String::new(),
                    line: i + 1,
                })
            }
            (Some(_), true) => blocks.push(open.take().unwrap()),
            (Some(block), false) => {
                block.text.push_str(line);
                block.text.push('\n');
            }
            (None, false) => {
                // Inline code spans hold no links.
                let mut in_code = false;
                for c in line.chars() {
                    if c == '`' {
                        in_code = !in_code;
                    }
                    prose.push(if in_code { ' ' } else { c });
                }
            }
        }
        prose.push('\n');
    }
    assert!(open.is_none(), "a code block is not closed");
    (prose, blocks)
}

/// The targets of the page's Markdown links and images, `[text](target)`.
fn links(prose: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = prose;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        if let Some(end) = rest.find(')') {
            out.push(rest[..end].trim().to_string());
            rest = &rest[end..];
        }
    }
    out
}

/// GitHub's anchor of a heading: lower case, spaces to hyphens, other
/// punctuation dropped.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .chars()
        .filter_map(|c| match c {
            ' ' | '-' => Some('-'),
            '_' => Some('_'),
            c if c.is_alphanumeric() => Some(c.to_lowercase().next().unwrap()),
            _ => None,
        })
        .collect()
}

fn anchors(page: &str) -> Vec<String> {
    let (prose, _) = split(page);
    prose
        .lines()
        .filter(|l| l.starts_with('#'))
        .map(|l| slug(l.trim_start_matches('#')))
        .collect()
}

#[test]
fn every_link_in_the_docs_leads_somewhere() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        let (prose, _) = split(&text);
        for target in links(&prose) {
            if target.starts_with("http://") || target.starts_with("https://") {
                continue;
            }
            checked += 1;
            let (file, anchor) = match target.split_once('#') {
                Some((file, anchor)) => (file, Some(anchor)),
                None => (target.as_str(), None),
            };
            let path = if file.is_empty() {
                page.clone()
            } else {
                page.parent().unwrap().join(file)
            };
            if !path.exists() {
                broken.push(format!("{}: {target}: no such file", page.display()));
                continue;
            }
            if let Some(anchor) = anchor {
                let target_text = std::fs::read_to_string(&path).unwrap();
                if !anchors(&target_text).iter().any(|a| a == anchor) {
                    broken.push(format!("{}: {target}: no such heading", page.display()));
                }
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
    // README's links to every chapter, and the index's, at the least.
    assert!(checked >= 40, "only {checked} links checked");
}

#[test]
fn every_chapter_is_in_the_index() {
    let index = std::fs::read_to_string(root().join("docs/README.md")).unwrap();
    let linked = links(&split(&index).0);
    for page in pages() {
        let name = page.file_name().unwrap().to_str().unwrap().to_string();
        if page.parent().unwrap().ends_with("docs") && name != "README.md" {
            assert!(
                linked.contains(&name),
                "docs/README.md does not link {name}"
            );
        }
    }
}

#[test]
fn the_readme_fits_on_a_few_screens() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let lines = readme.lines().count();
    assert!(lines <= 200, "README.md has {lines} lines");
}

/// The files the examples name, as a reader would have them at hand.
fn example_files(dir: &Path) {
    for (from, to) in [
        ("tests/data/ros/tb3_sandbox.yaml", "tb3_sandbox.yaml"),
        ("tests/data/ros/tb3_sandbox.pgm", "tb3_sandbox.pgm"),
        (
            "tests/data/bathymetry/aegean_etopo5.asc",
            "aegean_etopo5.asc",
        ),
    ] {
        std::fs::copy(root().join(from), dir.join(to)).unwrap();
    }
}

/// Runs one example block in `dir` against the server at `addr`: every
/// `curl` fails on an HTTP error, every command on its exit status.
fn run_example(block: &str, addr: &str, dir: &Path) -> Result<String, String> {
    let script = block
        .replace("http://127.0.0.1:8080", &format!("http://{addr}"))
        .replace("localhost:8080", addr);
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_auv-planner"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let out = std::process::Command::new("timeout")
        .arg("120")
        .args(["bash", "-euo", "pipefail", "-c"])
        .arg(format!(
            "curl() {{ command curl --fail-with-body --show-error --max-time 60 \"$@\"; }}\n{script}"
        ))
        .current_dir(dir)
        .env("PATH", path)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    if out.status.success() && !stdout.trim().is_empty() {
        Ok(stdout)
    } else {
        Err(format!(
            "exit {:?}\nstdout: {}\nstderr: {}",
            out.status.code(),
            &stdout[..stdout.len().min(2000)],
            String::from_utf8_lossy(&out.stderr)
        ))
    }
}

#[test]
fn every_request_in_the_docs_runs_as_written() {
    for tool in ["curl", "jq", "bash", "timeout"] {
        let found = std::process::Command::new("sh")
            .args(["-c", &format!("command -v {tool}")])
            .output()
            .is_ok_and(|o| o.status.success());
        assert!(found, "the docs' examples need `{tool}` on the PATH");
    }
    let server = Binary::start(&[]);
    let dir = std::env::temp_dir().join(format!("auv-planner-docs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    example_files(&dir);
    let mut failures = Vec::new();
    let mut ran = 0;
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        for block in split(&text).1 {
            let words: Vec<&str> = block.info.split_whitespace().collect();
            let request = words.first() == Some(&"sh") && block.text.contains("curl ");
            if !request || words.contains(&"no-run") {
                continue;
            }
            ran += 1;
            if let Err(e) = run_example(&block.text, &server.addr, &dir) {
                failures.push(format!("{}:{}: {e}", page.display(), block.line));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    // The README's request, the presets, three charts, a simulation and a
    // current.
    assert_eq!(ran, 8, "requests run");
}
