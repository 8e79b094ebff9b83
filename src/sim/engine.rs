//! The engine: a run's construction (the first plan), its tick, the run to
//! its end, and the summary.

use nalgebra::Point2;

use super::control::{ControlContext, ControlOutput, LocalController, Mode};
use super::dwa::Dwa;
use super::field::DistanceField;
use super::record::{EndReason, EventKind, ReplanInfo, SimEvent, SimStopped, SimSummary};
use super::setup::SimSetup;
use super::simplify::simplify;
use super::vehicle::{self, Command, VehicleState};
use super::{tracker_on, Simulation, TRAIL_SIMPLIFY_TOLERANCE_M};
use crate::grid::los::centre;
use crate::grid::Cell;
use crate::plan::{
    metrics, AStar, Budget, GlobalPlanner, NoPathReason, Objective, PlanError, PlanOptions,
    PlanOutcome, PlanProblem, Workspace,
};

/// A route planned for distance in a current may have a leg along which
/// the vehicle, at its largest surge, makes no headway (no travel time):
/// flown, the current sweeps the vehicle back, into whatever lies behind
/// it. Then planning for time (with the chosen planner, or classic A*
/// when it cannot plan for time) settles whether any route makes headway:
/// when none does, the mission has no path, `current_too_strong`, at once;
/// when one does, that route is flown instead, and the returned reason
/// says why (a `replanned` event at t = 0).
/// The planner and options a route planned for distance in a current is
/// checked with: the same options for time, on the chosen planner, or on
/// classic A* when it cannot plan for time.
pub(super) fn time_check<'p>(
    planner: &'p dyn GlobalPlanner,
    options: &PlanOptions,
) -> (&'p dyn GlobalPlanner, PlanOptions) {
    let timed = PlanOptions {
        objective: Objective::Time,
        ..options.clone()
    };
    if planner.check(&timed).is_ok() {
        (planner, timed)
    } else {
        (&AStar, timed)
    }
}

fn headway_checked(
    mut plan: PlanOutcome,
    planner: &dyn GlobalPlanner,
    problem: &PlanProblem<'_>,
    workspace: &mut Workspace,
    budget: &Budget,
) -> Result<(PlanOutcome, Option<String>), SimStopped> {
    let options = problem.options;
    if !plan.found
        || options.objective == Objective::Time
        || options.current.is_none()
        || plan.metrics.travel_time_s.is_some()
    {
        return Ok((plan, None));
    }
    let (timed_planner, timed) = time_check(planner, options);
    let timed_problem = PlanProblem {
        options: &timed,
        ..*problem
    };
    let check = timed_planner
        .plan(&timed_problem, workspace, budget)
        .map_err(stopped_at_start)?;
    if check.found {
        let why = format!(
            "the route planned for distance makes no headway against the current on some \
             leg; flying the route planned for time instead ({:.2} m, {:.1} s)",
            check.metrics.path_length_m,
            check.metrics.travel_time_s.unwrap_or(f64::NAN)
        );
        return Ok((check, Some(why)));
    }
    if let Some(none) = check
        .no_path
        .filter(|n| n.reason == NoPathReason::CurrentTooStrong)
    {
        plan.found = false;
        plan.path.clear();
        plan.raw_path.clear();
        plan.no_path = Some(none);
    }
    Ok((plan, None))
}

/// A first plan that did not finish: stopped by its budget at t = 0 (a
/// validated setup has valid endpoints and options its planner honours,
/// so nothing else can fail).
fn stopped_at_start(e: PlanError) -> SimStopped {
    match e {
        PlanError::Stopped(stopped) => SimStopped {
            stopped,
            t_s: 0.0,
            ticks: 0,
        },
        other => panic!("a validated setup has valid endpoints and options: {other}"),
    }
}

impl Simulation {
    /// Plans the global path and places the vehicle at the start.
    pub fn new(setup: SimSetup) -> Self {
        Self::new_within(setup, &Budget::unlimited()).expect("no budget: plans always finish")
    }

    /// [`Simulation::new`], with the first plan under `budget`: `Err` when
    /// it stops the plan (a deadline, a cancel).
    pub fn new_within(setup: SimSetup, budget: &Budget) -> Result<Self, SimStopped> {
        let planner = Box::new(setup.planner.planner());
        let controller = Box::new(Dwa::new(setup.dwa));
        Self::with(setup, planner, controller, budget)
    }

    /// A run of `setup` with this planner and controller (the setup's own
    /// `planner` and `dwa` are not used), the first plan under `budget`.
    pub fn with(
        setup: SimSetup,
        planner: Box<dyn GlobalPlanner>,
        controller: Box<dyn LocalController>,
        budget: &Budget,
    ) -> Result<Self, SimStopped> {
        let SimSetup {
            grid,
            start,
            goal,
            resolution_m,
            start_heading_rad,
            vehicle,
            dwa: _,
            planner: _,
            plan_options,
            obstacles,
            mut static_events,
            current,
            params,
        } = setup;
        static_events.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
        let field = DistanceField::new(&grid, resolution_m);
        let mut workspace = Workspace::new();
        let (plan, rerouted) = {
            let problem = PlanProblem {
                grid: &grid,
                start,
                goal,
                resolution_m,
                options: &plan_options,
            };
            let plan = planner
                .plan(&problem, &mut workspace, budget)
                .map_err(stopped_at_start)?;
            headway_checked(plan, planner.as_ref(), &problem, &mut workspace, budget)?
        };
        let to_world = |c: Cell| centre(c) * resolution_m;
        let points: Vec<Point2<f64>> = plan.path.iter().map(|&c| to_world(c)).collect();
        let start_point = to_world(start);
        let tracker = tracker_on(
            &grid,
            resolution_m,
            if points.is_empty() {
                vec![start_point]
            } else {
                points
            },
        );
        let heading = start_heading_rad.unwrap_or_else(|| tracker.heading_rad());
        let state = VehicleState::at_rest(start_point, heading);
        let tracked = obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| super::picture::Tracked::new(o, i, params.sensing))
            .collect();
        let mut sim = Self {
            field,
            goal_cell: goal,
            goal: to_world(goal),
            vehicle,
            planner,
            controller,
            params,
            planning_time_ms: plan.metrics.planning_time_ms,
            expanded_nodes: plan.metrics.expanded_nodes,
            plan,
            tracker,
            state,
            command: Command::default(),
            mode: Mode::Tracking,
            t_s: 0.0,
            tick: 0,
            obstacles,
            tracked,
            contacts: Vec::new(),
            pending_updates: Vec::new(),
            cruise_mps: vehicle.max_surge_mps,
            colreg_records: Vec::new(),
            current,
            pending_static: static_events,
            active_encounters: Vec::new(),
            events: Vec::new(),
            trajectory: Vec::new(),
            trail: vec![start_point],
            end: None,
            distance_m: 0.0,
            energy_j: 0.0,
            min_clearance_m: f64::INFINITY,
            min_obstacle_clearance_m: f64::INFINITY,
            max_cte_m: 0.0,
            encounters: 0,
            replans: 0,
            workspace,
            grid,
            resolution_m,
            plan_options,
            progress_mark: (0.0, 0.0),
            stalls: 0,
            stall_cells: Vec::new(),
            recovering: false,
            held_ticks: 0,
        };
        sim.record_sample();
        if let Some(why) = rerouted {
            let info = ReplanInfo::of(sim.plan.path.clone(), &sim.plan.metrics);
            let ev = sim.event(EventKind::Replanned);
            ev.detail = Some(why);
            ev.replan = Some(info);
        }
        if !sim.plan.found {
            let no_path = sim.plan.no_path.clone();
            let detail = no_path.as_ref().map_or_else(
                || "no path from start to goal".to_string(),
                |n| n.detail.clone(),
            );
            sim.finish(EventKind::NoPath, EndReason::NoPath, Some(detail));
            if let Some(ev) = sim.events.last_mut() {
                ev.no_path = no_path;
            }
        }
        Ok(sim)
    }

    pub(super) fn record_sample(&mut self) {
        self.trajectory.push(self.current_sample());
    }

    pub(super) fn event(&mut self, kind: EventKind) -> &mut SimEvent {
        self.events.push(SimEvent {
            seq: self.events.len() as u64 + 1,
            t_s: self.t_s,
            kind,
            obstacle_id: None,
            encounter: None,
            role: None,
            action: None,
            trigger: None,
            cells: None,
            replan: None,
            no_path: None,
            position_m: self.state.position().into(),
            detail: None,
        });
        self.events.last_mut().expect("just pushed")
    }

    pub(super) fn finish(&mut self, kind: EventKind, reason: EndReason, detail: Option<String>) {
        if self.end.is_none() {
            self.event(kind).detail = detail;
            self.end = Some(reason);
            self.close_encounters();
            if self.trajectory.last().is_none_or(|s| s.t_s != self.t_s) {
                self.record_sample();
            }
        }
    }

    /// Advances the mission by one tick. Does nothing once it has ended.
    pub fn step(&mut self) {
        if self.end.is_some() {
            return;
        }
        while self
            .pending_static
            .first()
            .is_some_and(|e| e.at_s <= self.t_s + 1e-9)
        {
            let e = self.pending_static.remove(0);
            self.apply_static(e.cells);
        }
        self.apply_updates();
        self.refresh_contacts();
        self.update_encounters();
        self.mark_contacts();
        self.tracker.update(self.state.position());
        let ctx = ControlContext {
            t_s: self.t_s,
            state: &self.state,
            vehicle: &self.vehicle,
            field: &self.field,
            path: &self.tracker,
            contacts: &self.contacts,
            current: &self.current,
            goal: self.goal,
            lateral_offset_m: self
                .active_encounters
                .iter()
                .map(|a| a.offset_m)
                .max_by(|a, b| a.abs().total_cmp(&b.abs()))
                .unwrap_or(0.0),
            manoeuvre: if self.params.colreg.enabled {
                self.manoeuvre()
            } else {
                None
            },
        };
        let recovery = if self.recovering {
            super::replan::recovery_turn(&ctx, self.controller.as_mut())
        } else {
            None
        };
        let out = match recovery {
            Some(command) => ControlOutput {
                command,
                admissible: 1,
                chosen_dynamic_gap_m: f64::INFINITY,
                lookahead: ctx.path.lookahead(0.0),
                cruise_mps: 0.0,
            },
            None => self.controller.compute(&ctx),
        };
        // A recovery's turn ends once the vehicle faces the new path.
        self.recovering &= recovery.is_some();
        self.command = out.command;
        self.cruise_mps = out.cruise_mps;
        self.mode = if recovery.is_some() {
            Mode::Recovering
        } else if out.admissible == 0 {
            Mode::Blocked
        } else if self.active_encounters.is_empty() {
            Mode::Tracking
        } else {
            Mode::Avoiding
        };
        // The command holds for one tick, or for several while nothing is
        // near (see `hold`); each tick is checked as ever.
        let hold = self.hold_ticks(out.command);
        let events = self.events.len();
        for k in 1..=hold {
            self.held_ticks += u64::from(k > 1);
            self.advance(k == hold);
            if self.end.is_some() || self.events.len() != events || self.recovering {
                break;
            }
        }
    }

    /// One tick of the vehicle model under the held command, and its
    /// checks: collision, goal, time limit, stall. `last`: the last tick
    /// of a hold (the trail keeps the ends of holds, whose ticks run
    /// straight, and every tick outside them).
    fn advance(&mut self, last: bool) {
        let before = self.state.position();
        let drift = self.current.at(before);
        self.state = vehicle::step_in(
            &self.vehicle,
            &self.state,
            self.command,
            self.params.dt_s,
            drift,
        );
        self.tick += 1;
        self.t_s = self.tick as f64 * self.params.dt_s;
        let pos = self.state.position();
        self.distance_m += (pos - before).norm();
        // The power drawn at the speed through the water over the tick.
        self.energy_j += self.vehicle.power().power_w(self.state.surge_mps) * self.params.dt_s;
        if last {
            self.trail.push(pos);
        }
        self.tracker.update(pos);
        self.max_cte_m = self.max_cte_m.max(self.tracker.distance_to(pos));

        let static_gap = self.field.clearance_m(pos) - self.vehicle.radius_m;
        let mut gap = static_gap;
        let mut hit = (static_gap < 0.0).then(|| "a blocked cell".to_string());
        for o in self.obstacles.iter().filter(|o| o.present(self.t_s)) {
            let d = (pos - o.position_at(self.t_s)).norm() - self.vehicle.radius_m - o.radius_m;
            gap = gap.min(d);
            self.min_obstacle_clearance_m = self.min_obstacle_clearance_m.min(d);
            if d < 0.0 && hit.is_none() {
                hit = Some(format!("moving obstacle {:?}", o.id));
            }
        }
        self.min_clearance_m = self.min_clearance_m.min(gap);
        if !self.active_encounters.is_empty() {
            self.observe_encounters(f64::NEG_INFINITY);
        }

        if self.tick % u64::from(self.params.sample_every.max(1)) == 0 {
            self.record_sample();
        }
        if let Some(what) = hit {
            self.finish(
                EventKind::Collision,
                EndReason::Collision,
                Some(format!("hit {what}")),
            );
        } else if (pos - self.goal).norm() <= self.params.goal_tolerance_m {
            self.finish(EventKind::GoalReached, EndReason::GoalReached, None);
        } else if self.t_s >= self.params.max_time_s - 1e-9 {
            self.finish(
                EventKind::Timeout,
                EndReason::Timeout,
                Some(format!("{} s elapsed", self.params.max_time_s)),
            );
        } else {
            let progress = self.tracker.progress_m();
            // Off the route on a COLREG manoeuvre (a turn, a stop to let a
            // vessel by) is not a stall.
            if progress >= self.progress_mark.0 + self.params.stall_progress_m || self.acting() {
                self.progress_mark = (progress, self.t_s);
            } else if self.t_s - self.progress_mark.1 >= self.params.stall_time_s - 1e-9 {
                self.on_stall();
            }
        }
    }

    /// Runs to the end (goal, collision or timeout).
    pub fn run(&mut self) {
        while self.end.is_none() {
            self.step();
        }
    }

    /// Runs to the end unless the budget (deadline, cancel flag) stops it
    /// first. The budget is checked before every tick, with the longest
    /// tick so far to spare: a tick cannot stop midway (the heaviest
    /// controller's take a few hundred milliseconds), so one that would end
    /// past the deadline is not begun, and the answer comes by the deadline.
    pub fn run_within(&mut self, budget: &Budget) -> Result<(), SimStopped> {
        let mut longest = std::time::Duration::ZERO;
        while self.end.is_none() {
            budget
                .check_ahead(self.tick, longest)
                .map_err(|stopped| SimStopped {
                    stopped,
                    t_s: self.t_s,
                    ticks: self.tick,
                })?;
            let started = std::time::Instant::now();
            self.step();
            longest = longest.max(started.elapsed());
        }
        Ok(())
    }

    /// The mission metrics so far.
    pub fn summary(&self) -> SimSummary {
        let simplified = simplify(&self.trail, TRAIL_SIMPLIFY_TOLERANCE_M);
        let (turning_points, turning_rad) = metrics::polyline_turning(&simplified);
        SimSummary {
            total_time_s: self.t_s,
            distance_travelled_m: self.distance_m,
            energy_used_kj: self.energy_j / 1e3,
            turning_points,
            turning_angle_deg: turning_rad.to_degrees(),
            min_clearance_m: if self.min_clearance_m.is_finite() {
                self.min_clearance_m
            } else {
                0.0
            },
            min_obstacle_clearance_m: self
                .min_obstacle_clearance_m
                .is_finite()
                .then_some(self.min_obstacle_clearance_m),
            max_cross_track_error_m: self.max_cte_m,
            encounters: self.encounters,
            replans: self.replans,
            stalls: self.stalls,
            planning_time_ms: self.planning_time_ms,
            expanded_nodes: self.expanded_nodes,
            held_ticks: self.held_ticks,
            colreg: self.colreg_report(),
            reached_goal: self.end == Some(EndReason::GoalReached),
            collided: self.end == Some(EndReason::Collision),
            end_reason: self.end,
        }
    }
}
