//! `auv-planner`: serve the API (default), plan from the command line, run
//! MovingAI scenario files, or print the paper-style tables.
//!
//! Long because clap's derives keep every subcommand's arguments and their
//! help here, beside the dispatch; the work itself, and its tables, are in
//! the library.

use std::io::{IsTerminal, Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use auv_planner::api::{self, AppState, Config};
use auv_planner::grid::Grid;
use auv_planner::plan::{Budget, Heuristic, PlanOptions, PlannerKind, Workspace};
use auv_planner::wire::{self, CellInput, EndpointInput, GridInput, Limits, PlanRequest};
use auv_planner::{presets, scen};

#[derive(Debug, Parser)]
#[command(
    name = "auv-planner",
    version,
    about = "Path planning for AUVs: classic and improved A* (Deep-Sea A*+)"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    serve: Config,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Serve the REST API (the default).
    Serve(Config),
    /// Plan one request and print the same JSON as `POST /api/v1/plan`.
    Plan(PlanArgs),
    /// Run a MovingAI scenario file with classic and improved A* and summarise.
    Scen(ScenArgs),
    /// Print the paper-style comparison table for the built-in presets.
    Paper,
    /// Run a mission offline (a request file, `-`, or --scenario) and print its summary.
    Simulate(SimulateArgs),
    /// Run a generated mission suite (fixed seed) and print reach rate,
    /// collisions, stalls, no-path answers and mean mission time.
    Evaluate(EvaluateArgs),
    /// Exit 0 when the server answers `GET /healthz` with 200 (a container
    /// health check that needs no shell or curl).
    Probe(ProbeArgs),
}

#[derive(Debug, clap::Args)]
struct EvaluateArgs {
    /// The suite: `missions` (generated maps, optionally crossed by
    /// obstacles) or `traffic` (generated encounters with vessels:
    /// collisions, closest approaches, COLREG compliance by role).
    #[arg(value_parser = ["missions", "traffic"], default_value = "missions")]
    suite: String,
    /// Traffic: write every case as a `/simulate` request body into this
    /// directory (`case-0001.json`...), to replay or load in the viewer.
    #[arg(long)]
    dump: Option<PathBuf>,
    /// Seed of the suite: the same seed gives the same missions.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Number of missions.
    #[arg(long, default_value_t = 40)]
    count: usize,
    /// Map kinds, taken in turn: cells, rectangles, rooms, movingai.
    #[arg(long, value_delimiter = ',', default_value = "cells,rectangles,rooms")]
    kinds: Vec<String>,
    /// Map side, cells.
    #[arg(long, default_value_t = 40)]
    size: u32,
    /// Cell sides in metres, taken in turn.
    #[arg(long, value_delimiter = ',', default_value = "1.0")]
    resolution_m: Vec<f64>,
    /// Moving obstacles per mission, crossing the line from start to goal.
    #[arg(long, default_value_t = 0)]
    obstacles: u32,
    /// MovingAI `.map` files to crop for `movingai` missions.
    #[arg(long = "movingai")]
    movingai: Vec<PathBuf>,
    /// A JSON file with the settings to evaluate: any fields of a
    /// simulation request but grid, start, goal and resolution (vehicle,
    /// dwa, options, stall_time_s...).
    #[arg(long)]
    settings: Option<PathBuf>,
    /// Worker threads (0: one per CPU).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print the report, with every mission's result, as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Args)]
struct ProbeArgs {
    /// The server's address; 0.0.0.0 or :: means this host.
    #[arg(long, env = "AUV_PLANNER_ADDR", default_value = api::config::DEFAULT_ADDR)]
    addr: std::net::SocketAddr,
    /// Give up after this many milliseconds.
    #[arg(long, default_value_t = 2000)]
    timeout_ms: u64,
}

#[derive(Debug, clap::Args)]
struct SimulateArgs {
    /// A simulation request JSON file, or `-` for standard input.
    #[arg(conflicts_with = "scenario")]
    request: Option<PathBuf>,
    /// A built-in scenario, e.g. paper-30x30-lateral (`--scenario list` lists them).
    #[arg(long)]
    scenario: Option<String>,
    /// Print the whole response (trajectory, events, summary) as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Args)]
struct PlanArgs {
    /// A plan request JSON file, or `-` for standard input.
    #[arg(conflicts_with_all = ["map", "preset"])]
    request: Option<PathBuf>,
    /// A map file (with a start and a goal): MovingAI `.map`, a ROS
    /// `map_server` `.yaml` (its image is read from beside it), or an Esri
    /// ASCII bathymetry `.asc` in degrees (with --min-depth-m).
    #[arg(long)]
    map: Option<PathBuf>,
    /// With an `.asc` map: cells shallower than this are blocked, m.
    #[arg(long, default_value_t = 0.0)]
    min_depth_m: f64,
    /// Cell side, m: of a MovingAI map (default 1), or of the metric grid
    /// an `.asc` map is resampled onto (default: the raster's own).
    #[arg(long)]
    resolution_m: Option<f64>,
    /// A start or goal on a blocked cell moves to the nearest free cell
    /// within this distance, m.
    #[arg(long)]
    endpoint_tolerance_m: Option<f64>,
    /// A built-in preset, e.g. paper-30x30.
    #[arg(long, conflicts_with = "map")]
    preset: Option<String>,
    /// Start cell `X,Y`.
    #[arg(long, value_parser = parse_cell, conflicts_with = "start_m")]
    start: Option<CellInput>,
    /// Goal cell `X,Y`.
    #[arg(long, value_parser = parse_cell, conflicts_with = "goal_m")]
    goal: Option<CellInput>,
    /// Start in map-frame metres `X,Y` (the ROS map frame for ROS maps,
    /// east/north of the south-west corner otherwise).
    #[arg(long, value_parser = parse_point_m, allow_hyphen_values = true)]
    start_m: Option<(f64, f64)>,
    /// Goal in map-frame metres `X,Y`.
    #[arg(long, value_parser = parse_point_m, allow_hyphen_values = true)]
    goal_m: Option<(f64, f64)>,
    /// Start position `LAT,LON` (degrees) on a georeferenced map.
    #[arg(long, value_parser = parse_point_m, allow_hyphen_values = true, conflicts_with_all = ["start", "start_m"])]
    start_geo: Option<(f64, f64)>,
    /// Goal position `LAT,LON` (degrees) on a georeferenced map.
    #[arg(long, value_parser = parse_point_m, allow_hyphen_values = true, conflicts_with_all = ["goal", "goal_m"])]
    goal_geo: Option<(f64, f64)>,
    /// Write the plan as a GeoJSON FeatureCollection, or as a
    /// QGroundControl `.plan` mission of the first planner that found a
    /// path (the map must be georeferenced).
    #[arg(long, value_enum)]
    export: Option<ExportArg>,
    /// With `--export qgc`: the waypoints' depth, m (altitude −depth).
    #[arg(long, default_value_t = 0.0)]
    depth_m: f64,
    /// Planners to run, comma-separated (default: astar,improved_astar).
    #[arg(long, value_delimiter = ',', value_parser = parse_planner)]
    planners: Option<Vec<PlannerKind>>,
    /// Print the JSON indented.
    #[arg(long)]
    pretty: bool,
}

#[derive(Debug, clap::Args)]
struct ScenArgs {
    /// The MovingAI `.map` file.
    map: PathBuf,
    /// Its `.map.scen` file.
    scen: PathBuf,
    /// Run every n-th scenario only.
    #[arg(long, default_value_t = 1)]
    every: usize,
    /// Heuristic for both planners.
    #[arg(long, value_enum, default_value = "euclidean")]
    heuristic: HeuristicArg,
    /// Run these planners instead (comma-separated, e.g. `astar,jps`) and
    /// print one row each: time per query, expansions, lengths against the
    /// optimum, and for the optimal planners how many are optimal.
    #[arg(long, value_delimiter = ',', value_parser = parse_planner)]
    planners: Option<Vec<PlannerKind>>,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, clap::ValueEnum)]
enum ExportArg {
    Geojson,
    Qgc,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum HeuristicArg {
    Euclidean,
    Octile,
}

fn parse_cell(s: &str) -> Result<CellInput, String> {
    let (x, y) = s.split_once(',').ok_or("expected X,Y")?;
    let n = |v: &str| {
        v.trim()
            .parse::<i64>()
            .map_err(|_| format!("{v:?} is not an integer"))
    };
    Ok(CellInput { x: n(x)?, y: n(y)? })
}

fn parse_point_m(s: &str) -> Result<(f64, f64), String> {
    let (x, y) = s.split_once(',').ok_or("expected X,Y in metres")?;
    let n = |v: &str| {
        v.trim()
            .parse::<f64>()
            .ok()
            .filter(|f| f.is_finite())
            .ok_or_else(|| format!("{v:?} is not a number"))
    };
    Ok((n(x)?, n(y)?))
}

fn parse_planner(s: &str) -> Result<PlannerKind, String> {
    PlannerKind::named(s).map_err(|e| e.to_string())
}

/// Writes to standard output; a closed pipe (`| head`) ends the program
/// quietly instead of panicking as `print!` does.
macro_rules! out {
    ($($arg:tt)*) => { emit(format_args!($($arg)*)) };
}

/// [`out!`] with a newline.
macro_rules! outln {
    () => { emit(format_args!("\n")) };
    ($($arg:tt)*) => { emit(format_args!("{}\n", format_args!($($arg)*))) };
}

fn emit(args: std::fmt::Arguments<'_>) {
    use std::io::Write;
    if let Err(e) = std::io::stdout().lock().write_fmt(args) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("auv-planner: cannot write the output: {e}");
        std::process::exit(1);
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => serve(cli.serve),
        Some(Command::Serve(config)) => serve(config),
        Some(Command::Plan(args)) => plan(args),
        Some(Command::Scen(args)) => run_scen(args),
        Some(Command::Paper) => {
            out!("{}", auv_planner::tables::PaperTable::plan());
            Ok(())
        }
        Some(Command::Simulate(args)) => simulate(args),
        Some(Command::Evaluate(args)) => evaluate(args),
        Some(Command::Probe(args)) => api::process::probe(args.addr, args.timeout_ms),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("auv-planner: {message}");
            ExitCode::FAILURE
        }
    }
}

fn serve(config: Config) -> Result<(), String> {
    let config = config.resolve_token()?;
    api::auth::cors(&config.cors_origins)?;
    api::process::init_logging(config.log_format);
    let runtime =
        tokio::runtime::Runtime::new().map_err(|e| format!("cannot start the runtime: {e}"))?;
    runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(config.addr)
            .await
            .map_err(|e| format!("cannot listen on {}: {e}", config.addr))?;
        let addr = listener.local_addr().map_err(|e| e.to_string())?;
        tracing::info!(
            %addr,
            authentication = config.token.is_some(),
            cors_origins = config.cors_origins.len(),
            "auv-planner listening"
        );
        api::serve(
            listener,
            AppState::new(config),
            api::process::shutdown_signal(),
        )
        .await
        .map_err(|e| e.to_string())
    })
}

/// A request error as one line: what is wrong, and where.
fn describe(e: &wire::RequestError) -> String {
    if e.pointer.is_empty() {
        e.detail.clone()
    } else {
        format!("{} (at {})", e.detail, e.pointer)
    }
}

/// `done/total what` over the same line of a terminal's standard error.
/// A progress bar of `total` items on standard error, when it is a terminal.
fn progress_bar(what: &'static str, total: usize) -> impl Fn(usize) + Sync {
    let interactive = std::io::stderr().is_terminal();
    move |done: usize| {
        if interactive {
            progress_line(what, done, total);
        }
    }
}

/// A suite's report: as JSON, or as its table.
fn print_report<R: serde::Serialize + std::fmt::Display>(
    report: &R,
    json: bool,
) -> Result<(), String> {
    if json {
        outln!(
            "{}",
            serde_json::to_string(report).map_err(|e| e.to_string())?
        );
    } else {
        out!("{report}");
    }
    Ok(())
}

fn progress_line(what: &str, done: usize, total: usize) {
    const WIDTH: usize = 30;
    let filled = (done * WIDTH).checked_div(total).unwrap_or(WIDTH);
    eprint!(
        "\r[{}{}] {done}/{total} {what}",
        "#".repeat(filled),
        ".".repeat(WIDTH - filled)
    );
    if done == total {
        eprintln!();
    }
    let _ = std::io::stderr().flush();
}

/// A map file as a grid form: a ROS `map_server` YAML (with the image it
/// names, from beside it), or a MovingAI `.map`.
/// A MovingAI `.map` file as a grid.
fn read_movingai(path: &Path) -> Result<Grid, String> {
    Grid::from_movingai(&wire::files::read_text(path)?, u64::MAX)
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// A file's text, or standard input for `-`.
fn read_input(path: &Path) -> Result<String, String> {
    if path.as_os_str() != "-" {
        return wire::files::read_text(path);
    }
    let mut s = String::new();
    std::io::stdin()
        .read_to_string(&mut s)
        .map_err(|e| format!("cannot read standard input: {e}"))?;
    Ok(s)
}

fn plan(args: PlanArgs) -> Result<(), String> {
    let endpoint = |cell: Option<CellInput>,
                    metres: Option<(f64, f64)>,
                    geo: Option<(f64, f64)>,
                    which: &str| match (cell, metres, geo) {
        (Some(c), _, _) => Ok(EndpointInput::from(c)),
        (None, Some((x_m, y_m)), _) => Ok(EndpointInput {
            x_m: Some(x_m),
            y_m: Some(y_m),
            ..EndpointInput::default()
        }),
        (None, None, Some((lat, lon))) => Ok(EndpointInput {
            lat: Some(lat),
            lon: Some(lon),
            ..EndpointInput::default()
        }),
        (None, None, None) => Err(format!(
            "--{which}, --{which}-m or --{which}-geo is required with --map"
        )),
    };
    let options = wire::OptionsInput {
        endpoint_tolerance_m: args.endpoint_tolerance_m,
        ..Default::default()
    };
    let grid_request = |grid: GridInput, start, goal, resolution_m| PlanRequest {
        grid,
        start,
        goal,
        resolution_m,
        no_go: None,
        planners: args.planners.clone(),
        options: options.clone(),
        current: None,
    };
    let request = match (&args.request, &args.map, &args.preset) {
        (Some(path), _, _) => {
            wire::decode_json(read_input(path)?.as_bytes()).map_err(|e| describe(&e))?
        }
        (None, Some(map), _) => {
            let grid = wire::files::read_map(map, args.min_depth_m, args.resolution_m)?;
            // A bathymetry takes the cell size itself; other maps are given it.
            let resolution_m = args.resolution_m.filter(|_| grid.bathymetry.is_none());
            grid_request(
                grid,
                endpoint(args.start, args.start_m, args.start_geo, "start")?,
                endpoint(args.goal, args.goal_m, args.goal_geo, "goal")?,
                resolution_m,
            )
        }
        (None, None, Some(name)) => {
            let p = presets::find(name).ok_or_else(|| format!("no preset named {name:?}"))?;
            let preset = PlanRequest::of_preset(p);
            grid_request(
                preset.grid,
                endpoint(args.start, args.start_m, args.start_geo, "start").unwrap_or(preset.start),
                endpoint(args.goal, args.goal_m, args.goal_geo, "goal").unwrap_or(preset.goal),
                preset.resolution_m,
            )
        }
        (None, None, None) => {
            return Err("give a request file (or -), --map with --start/--goal, or --preset".into())
        }
    };
    let limits = Limits {
        max_cells: u64::MAX,
    };
    let response = request
        .validate(&limits)
        .and_then(|plan| plan.run(&mut Workspace::new(), &Budget::unlimited()))
        .map_err(|e| describe(&e))?;
    let value = match args.export {
        None => serde_json::to_value(&response).map_err(|e| e.to_string())?,
        Some(ExportArg::Geojson) => {
            wire::export::geojson(&response, &Budget::unlimited()).map_err(|e| describe(&e))?
        }
        Some(ExportArg::Qgc) => {
            wire::export::qgc_plan(&response, -args.depth_m).map_err(|e| describe(&e))?
        }
    };
    let json = if args.pretty {
        serde_json::to_string_pretty(&value)
    } else {
        serde_json::to_string(&value)
    }
    .map_err(|e| e.to_string())?;
    outln!("{json}");
    Ok(())
}

fn run_scen(args: ScenArgs) -> Result<(), String> {
    let grid = read_movingai(&args.map)?;
    let all = scen::parse(&wire::files::read_text(&args.scen)?)
        .map_err(|e| format!("{}: {e}", args.scen.display()))?;
    scen::check_against(&grid, &all).map_err(|e| format!("{}: {e}", args.scen.display()))?;
    let every = args.every.max(1);
    let chosen: Vec<_> = all.into_iter().step_by(every).collect();
    let options = PlanOptions {
        heuristic: match args.heuristic {
            HeuristicArg::Euclidean => Heuristic::Euclidean,
            HeuristicArg::Octile => Heuristic::Octile,
        },
        ..PlanOptions::default()
    };
    let name = args
        .map
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let show_progress = std::io::stderr().is_terminal();
    if let Some(planners) = &args.planners {
        let rows = scen::run_planners(&grid, &chosen, &options, planners, |done, total| {
            if show_progress && (done % 100 == 0 || done == total) {
                progress_line("queries", done, total);
            }
        });
        if args.json {
            let doc = scen::PlannerReport {
                map: &name,
                scenarios: chosen.len(),
                planners: &rows,
            };
            outln!(
                "{}",
                serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?
            );
        } else {
            outln!("map {name}, {} scenarios", chosen.len());
            out!("{}", scen::PlannerTable(&rows));
        }
        let wrong: usize = rows.iter().map(|r| r.mismatched_lines.len()).sum();
        return if wrong == 0 {
            Ok(())
        } else {
            Err(format!(
                "{wrong} lengths of optimal planners differ from the optimal length"
            ))
        };
    }
    let summary = scen::run(&name, &grid, &chosen, &options, |done, total| {
        if show_progress && (done % 100 == 0 || done == total) {
            progress_line("scenarios", done, total);
        }
    });
    if args.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?
        );
    } else {
        out!("{summary}");
    }
    if summary.mismatches.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} classic-A* lengths differ from the optimal length",
            summary.mismatches.len()
        ))
    }
}

fn evaluate(args: EvaluateArgs) -> Result<(), String> {
    use auv_planner::suite;
    let kinds = args
        .kinds
        .iter()
        .map(|k| {
            suite::MapKind::parse(k).ok_or_else(|| {
                format!("unknown map kind {k:?}: use cells, rectangles, rooms or movingai")
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(bad) = args
        .resolution_m
        .iter()
        .find(|r| !(r.is_finite() && **r > 0.0))
    {
        return Err(format!("--resolution-m must be positive, got {bad}"));
    }
    let movingai = args
        .movingai
        .iter()
        .map(|p| read_movingai(p))
        .collect::<Result<Vec<_>, _>>()?;
    let settings: auv_planner::wire::simulate::SimRequest = match &args.settings {
        Some(path) => wire::decode_json(read_input(path)?.as_bytes()).map_err(|e| describe(&e))?,
        None => Default::default(),
    };
    if settings.grid.is_some() || settings.start.is_some() || settings.goal.is_some() {
        return Err(
            "the settings file may not give grid, start or goal: the suite makes them".into(),
        );
    }
    let threads = if args.threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        args.threads
    };
    if args.suite == "traffic" {
        return evaluate_traffic(&args, settings, threads);
    }
    if args.dump.is_some() {
        return Err("--dump is for the traffic suite".into());
    }
    let config = suite::SuiteConfig {
        seed: args.seed,
        count: args.count,
        kinds,
        size: args.size,
        resolutions_m: args.resolution_m,
        obstacles: args.obstacles,
        movingai,
        settings,
    };
    let missions = suite::generate(&config)?;
    let total = missions.len();
    let progress = progress_bar("missions", total);
    let results =
        suite::run(&missions, &config.settings, threads, &progress).map_err(|e| describe(&e))?;
    print_report(&suite::SuiteReport::of(config.seed, results), args.json)
}

fn evaluate_traffic(
    args: &EvaluateArgs,
    settings: auv_planner::wire::simulate::SimRequest,
    threads: usize,
) -> Result<(), String> {
    use auv_planner::suite::traffic;
    if settings.obstacles.is_some() {
        return Err("the settings file may not give obstacles: the suite makes them".into());
    }
    let config = traffic::TrafficConfig {
        seed: args.seed,
        count: args.count,
        settings,
    };
    let cases = traffic::generate(&config);
    if let Some(dir) = &args.dump {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        for case in &cases {
            let path = dir.join(format!("case-{:04}.json", case.index + 1));
            let body = serde_json::to_string_pretty(&case.request(&config.settings))
                .map_err(|e| e.to_string())?;
            std::fs::write(&path, body).map_err(|e| format!("{}: {e}", path.display()))?;
        }
    }
    let total = cases.len();
    let progress = progress_bar("cases", total);
    let results =
        traffic::run(&cases, &config.settings, threads, &progress).map_err(|e| describe(&e))?;
    print_report(&traffic::TrafficReport::of(config.seed, results), args.json)
}

fn simulate(args: SimulateArgs) -> Result<(), String> {
    use auv_planner::wire::{scenarios, SimRequest};
    let request: SimRequest = match (&args.request, &args.scenario) {
        (_, Some(name)) if name == "list" => {
            for s in scenarios::list() {
                outln!("{:<22} {}", s.id, s.description);
            }
            return Ok(());
        }
        (_, Some(name)) => SimRequest {
            scenario: Some(name.clone()),
            ..SimRequest::default()
        },
        (Some(path), None) => {
            wire::decode_json(read_input(path)?.as_bytes()).map_err(|e| describe(&e))?
        }
        (None, None) => return Err("give a request file (or -) or --scenario NAME".into()),
    };
    let limits = Limits {
        max_cells: u64::MAX,
    };
    let started = std::time::Instant::now();
    let response = wire::simulate(request, &limits, usize::MAX, &Budget::unlimited())
        .map_err(|e| describe(&e))?;
    let wall_s = started.elapsed().as_secs_f64();
    if args.json {
        outln!(
            "{}",
            serde_json::to_string(&response).map_err(|e| e.to_string())?
        );
    } else {
        let report = auv_planner::tables::MissionReport {
            response: &response,
            wall_s,
        };
        out!("{report}");
    }
    Ok(())
}
