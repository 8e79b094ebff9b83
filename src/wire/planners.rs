//! The registered planners as `GET /api/v1/planners` lists them.

use std::sync::Arc;

use nalgebra::Vector2;
use serde::Serialize;

use crate::grid::current::CurrentField;
use crate::plan::{Objective, PlanOptions, PlannerKind};

/// A registered planner, as `GET /api/v1/planners` lists it.
#[derive(Debug, Clone, Serialize)]
pub struct PlannerInfo {
    pub name: PlannerKind,
    pub description: &'static str,
    /// Run when a request names no `planners`.
    pub default: bool,
    /// Its raw paths are shortest on the grid's 8-connected moves.
    pub optimal: bool,
    /// The options that are its own (`options.<name>`), which the others
    /// do not read.
    pub options: Vec<&'static str>,
    /// The common options it cannot serve, and why: what a client should
    /// not ask of it (found by asking the planner, one option at a time).
    pub refuses: Vec<Refusal>,
}

/// A common option a planner refuses.
#[derive(Debug, Clone, Serialize)]
pub struct Refusal {
    /// The option, as a plan request names it under `options`.
    pub option: &'static str,
    /// When it is refused, in words (`"above 0"`, `"time, in a current"`).
    pub when: &'static str,
    /// The planner's own explanation, as a refused request gets it.
    pub detail: String,
}

/// Each common option set on its own, as the planners are asked about it.
fn probes() -> Vec<(&'static str, PlanOptions)> {
    let base = PlanOptions::default;
    vec![
        (
            "above 0",
            PlanOptions {
                vehicle_radius_m: 1.0,
                ..base()
            },
        ),
        (
            "above 0",
            PlanOptions {
                safety_margin_m: 1.0,
                ..base()
            },
        ),
        (
            "above 0",
            PlanOptions {
                clearance_weight: 1.0,
                ..base()
            },
        ),
        (
            "time, in a current",
            PlanOptions {
                objective: Objective::Time,
                current: Some(Arc::new(CurrentField::Uniform(Vector2::new(0.5, 0.0)))),
                ..base()
            },
        ),
    ]
}

/// What `planner` refuses of the common options.
fn refusals(planner: &dyn crate::plan::GlobalPlanner) -> Vec<Refusal> {
    probes()
        .into_iter()
        .filter_map(|(when, options)| {
            planner.check(&options).err().map(|u| Refusal {
                option: u.option,
                when,
                detail: u.detail,
            })
        })
        .collect()
}

/// `GET /api/v1/planners`: every registered planner, in registry order.
#[derive(Debug, Clone, Serialize)]
pub struct PlannerList {
    pub planners: Vec<PlannerInfo>,
}

impl PlannerList {
    pub fn registered() -> Self {
        let planners = PlannerKind::all()
            .map(|kind| {
                let p = kind.planner();
                PlannerInfo {
                    name: kind,
                    description: p.description(),
                    default: PlannerKind::PAPER.contains(&kind),
                    optimal: p.optimal(),
                    options: p.own_options().iter().map(|o| o.name).collect(),
                    refuses: refusals(p),
                }
            })
            .collect();
        Self { planners }
    }
}
