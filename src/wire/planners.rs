//! The registered planners as `GET /api/v1/planners` lists them.

use serde::Serialize;

use crate::plan::PlannerKind;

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
                }
            })
            .collect();
        Self { planners }
    }
}
