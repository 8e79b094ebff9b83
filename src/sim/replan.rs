//! Changes of plan mid-run: static cells added (and the replan when they
//! block the path), and stalls with their recoveries (a replan around the
//! stalled area, then a turn in place towards the new path).

use nalgebra::Point2;

use super::control::{ControlContext, LocalController};
use super::field::DistanceField;
use super::record::{EndReason, EventKind, ReplanInfo};
use super::vehicle::{self, Command};
use super::{segment_clearances_m, tracker_on, Simulation};
use crate::grid::los::centre;
use crate::grid::{Cell, Grid};
use crate::plan::{Budget, PlanProblem};

/// Cells around a stall point the recovery plan avoids, m (radius).
pub const STALL_AREA_RADIUS_M: f64 = 1.0;
/// Heading error below which the turn in place of a recovery ends, rad.
pub const RECOVERY_ALIGNED_RAD: f64 = 0.15;

impl Simulation {
    pub(super) fn apply_static(&mut self, cells: Vec<Cell>) {
        let pos = self.state.position();
        let r = self.resolution_m;
        let reach = self.vehicle.radius_m;
        let (mut added, mut skipped) = (Vec::new(), Vec::new());
        for c in cells {
            if !self.grid.contains(i64::from(c.x), i64::from(c.y)) || !self.grid.is_free(c) {
                continue;
            }
            // A cell may not appear on top of the vehicle or on the goal.
            let (x0, y0) = (f64::from(c.x) * r, f64::from(c.y) * r);
            let dx = (x0 - pos.x).max(pos.x - (x0 + r)).max(0.0);
            let dy = (y0 - pos.y).max(pos.y - (y0 + r)).max(0.0);
            if dx.hypot(dy) < reach || c == self.goal_cell {
                skipped.push(c);
                continue;
            }
            self.grid.set_blocked(c, true);
            added.push(c);
        }
        if added.is_empty() && skipped.is_empty() {
            return;
        }
        let ev = self.event(EventKind::StaticAdded);
        ev.cells = Some(added.clone());
        if !skipped.is_empty() {
            ev.detail = Some(format!(
                "skipped {} cell(s) under the vehicle or on the goal: {skipped:?}",
                skipped.len()
            ));
        }
        if added.is_empty() {
            return;
        }
        self.field = DistanceField::new(&self.grid, self.resolution_m);
        if self.path_blocked(&added) {
            self.replan(added, &[]);
        } else {
            let clearances = segment_clearances_m(&self.grid, r, self.tracker.points());
            self.tracker.set_segment_clearances(clearances);
        }
    }

    /// Whether any of the cells comes within the hull radius plus margin of the remaining path.
    pub(super) fn path_blocked(&self, cells: &[Cell]) -> bool {
        let r = self.resolution_m;
        let reach = (self.vehicle.radius_m + self.controller.static_margin_m()) / r;
        let remaining: Vec<Point2<f64>> = self.tracker.remaining().iter().map(|p| p / r).collect();
        remaining.windows(2).any(|w| {
            cells
                .iter()
                .any(|&c| crate::grid::los::segment_cell_distance(w[0], w[1], c) < reach)
        })
    }

    /// The cell a replan starts from: the vehicle's own cell or the nearest
    /// one around it the hull may stand on.
    pub(super) fn replan_start(&self, grid: &Grid) -> Option<Cell> {
        let r = self.resolution_m;
        let pos = self.state.position();
        let hull = self.plan_options.hull_map(grid, r);
        let (cx, cy) = ((pos.x / r).floor() as i64, (pos.y / r).floor() as i64);
        let mut best: Option<(f64, Cell)> = None;
        for y in cy - 2..=cy + 2 {
            for x in cx - 2..=cx + 2 {
                if !grid.contains(x, y) {
                    continue;
                }
                let c = Cell::new(x as u32, y as u32);
                if !hull.traversable(grid, c) {
                    continue;
                }
                let d = (centre(c) * r - pos).norm();
                if best.is_none_or(|(b, _)| d < b) {
                    best = Some((d, c));
                }
            }
        }
        best.map(|(_, c)| c)
    }

    /// Plans from the vehicle to the goal, keeping out of `avoid` (cells
    /// away from the vehicle and the goal), and follows the new path.
    /// `cells` are the static cells that caused it, for the event.
    pub(super) fn replan(&mut self, cells: Vec<Cell>, avoid: &[Cell]) -> bool {
        let r = self.resolution_m;
        let penalised;
        let grid = if avoid.is_empty() {
            &self.grid
        } else {
            let mut g = self.grid.clone();
            let pos = self.state.position();
            for &c in avoid {
                let keep = (centre(c) * r - pos).norm() < 1.5 * r || c == self.goal_cell;
                if !keep {
                    g.set_blocked(c, true);
                }
            }
            penalised = g;
            &penalised
        };
        let outcome = self.replan_start(grid).and_then(|start| {
            let problem =
                PlanProblem::new(grid, start, self.goal_cell, r, &self.plan_options).ok()?;
            self.planner
                .plan(&problem, &mut self.workspace, &Budget::unlimited())
                .ok()
        });
        match outcome {
            Some(plan) if plan.found => {
                self.replans += 1;
                self.planning_time_ms += plan.metrics.planning_time_ms;
                self.expanded_nodes += plan.metrics.expanded_nodes;
                self.tracker = tracker_on(
                    &self.grid,
                    r,
                    plan.path.iter().map(|&c| centre(c) * r).collect(),
                );
                self.progress_mark = (0.0, self.t_s);
                let ev = self.event(EventKind::Replanned);
                ev.cells = Some(cells);
                ev.detail = Some(format!(
                    "new path of {:.2} m with {} waypoints, {} nodes expanded{}",
                    plan.metrics.path_length_m,
                    plan.path.len(),
                    plan.metrics.expanded_nodes,
                    if avoid.is_empty() {
                        String::new()
                    } else {
                        format!(", avoiding {} cells where the vehicle stalled", avoid.len())
                    }
                ));
                ev.replan = Some(ReplanInfo::of(plan.path, &plan.metrics));
                true
            }
            other => {
                let no_path = other.and_then(|p| p.no_path);
                let ev = self.event(EventKind::ReplanFailed);
                ev.cells = Some(cells);
                ev.detail = Some(no_path.as_ref().map_or_else(
                    || "no path from the vehicle's cell to the goal".to_string(),
                    |n| format!("no path from the vehicle's cell to the goal: {}", n.detail),
                ));
                ev.no_path = no_path;
                false
            }
        }
    }

    /// No progress for `stall_time_s`: report it, then recover (replan
    /// around the stalled area and turn in place towards the new path)
    /// while attempts remain, or end the run `stalled`.
    pub(super) fn on_stall(&mut self) {
        self.stalls += 1;
        let p = self.params;
        let detail = format!(
            "less than {} m of progress along the path in {} s",
            p.stall_progress_m, p.stall_time_s
        );
        if self.stalls > p.max_recoveries {
            let detail = format!(
                "{detail}; {} recover{} did not help",
                p.max_recoveries,
                if p.max_recoveries == 1 { "y" } else { "ies" }
            );
            self.finish(EventKind::Stalled, EndReason::Stalled, Some(detail));
            return;
        }
        self.event(EventKind::Stalled).detail = Some(detail);
        self.event(EventKind::RecoveryStarted).detail = Some(format!(
            "recovery {} of {}: replanning around the stalled area, then turning in place",
            self.stalls, p.max_recoveries
        ));
        // The stalled area: the cells around the stretch of path just ahead,
        // where the vehicle could not get through.
        let r = self.resolution_m;
        let ahead = self
            .tracker
            .point_at(self.tracker.progress_m() + self.vehicle.radius_m + STALL_AREA_RADIUS_M);
        let reach = STALL_AREA_RADIUS_M / r;
        let (ax, ay) = (ahead.x / r, ahead.y / r);
        for y in (ay - reach).floor() as i64..=(ay + reach).floor() as i64 {
            for x in (ax - reach).floor() as i64..=(ax + reach).floor() as i64 {
                if !self.grid.contains(x, y) {
                    continue;
                }
                let c = Cell::new(x as u32, y as u32);
                let d = (centre(c) - Point2::new(ax, ay)).norm();
                if d <= reach && !self.stall_cells.contains(&c) {
                    self.stall_cells.push(c);
                }
            }
        }
        let avoid = std::mem::take(&mut self.stall_cells);
        let replanned = self.replan(Vec::new(), &avoid) || self.replan(Vec::new(), &[]);
        self.stall_cells = avoid;
        self.recovering = replanned;
        self.progress_mark = (self.tracker.progress_m(), self.t_s);
    }
}

/// The turn in place of a recovery: towards the path, surge 0, while the
/// controller finds the turn admissible (else stand still, or, when only a
/// moving obstacle forbids it, leave it to the controller); `None` once
/// the vehicle faces the path.
pub(super) fn recovery_turn(
    ctx: &ControlContext<'_>,
    controller: &mut dyn LocalController,
) -> Option<Command> {
    let target = ctx.path.lookahead(ctx.vehicle.radius_m + 0.5);
    let pos = ctx.state.position();
    let error =
        vehicle::wrap_angle((target.y - pos.y).atan2(target.x - pos.x) - ctx.state.heading_rad);
    if error.abs() < RECOVERY_ALIGNED_RAD || (target - pos).norm() < 1e-6 {
        return None;
    }
    let v = ctx.vehicle;
    // In a current, the turn stems the part of it along the bow, so that
    // the vehicle does not drift while it turns.
    let h = ctx.state.heading_rad;
    let upstream = -ctx.current.at(pos);
    let turn = Command {
        surge_mps: (upstream.x * h.cos() + upstream.y * h.sin()).clamp(0.0, v.max_surge_mps),
        yaw_rate_radps: (2.0 * error).clamp(-v.max_yaw_rate_radps, v.max_yaw_rate_radps),
    };
    if controller.admissible(ctx, turn) {
        Some(turn)
    } else if !ctx.contacts.is_empty()
        && controller.admissible(
            &ControlContext {
                contacts: &[],
                ..*ctx
            },
            turn,
        )
    {
        // A moving obstacle forbids it, not the blocked cells: standing
        // still in its way is no answer. The controller's own avoidance
        // (its escape included) decides, and the turn ends.
        None
    } else {
        // Brake: in still water to rest, in a current holding station
        // (bow into it, stemming it).
        Some(crate::sim::dwa::hold_station(ctx).unwrap_or_default())
    }
}
