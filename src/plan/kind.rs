//! Planner names: the wire's names of the registered planners, and the
//! lookups into the registry.

use serde::{Deserialize, Serialize};

use super::{GlobalPlanner, PLANNERS};

/// A planner's name, as it appears on the wire (`"astar"`); only names of
/// registered planners can be made from outside the crate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PlannerKind(pub(super) &'static str);

impl PlannerKind {
    /// Classic 8-connected A*.
    pub const ASTAR: Self = Self("astar");
    /// The paper's improved A*: weighted evaluation, five directions, smoothing.
    pub const IMPROVED_ASTAR: Self = Self("improved_astar");
    /// The paper's comparison, what a request without `planners` runs.
    pub const PAPER: [Self; 2] = [Self::ASTAR, Self::IMPROVED_ASTAR];

    /// Every registered planner.
    pub fn all() -> impl Iterator<Item = Self> {
        PLANNERS.iter().map(|p| p.kind())
    }

    /// The registered planner of this name.
    pub fn named(name: &str) -> Result<Self, UnknownPlanner> {
        Self::all()
            .find(|k| k.0 == name)
            .ok_or_else(|| UnknownPlanner(name.to_string()))
    }

    /// The planner implementing this kind.
    pub fn planner(self) -> &'static dyn GlobalPlanner {
        *PLANNERS
            .iter()
            .find(|p| p.kind() == self)
            .expect("kinds are made from registered planners")
    }

    pub fn as_str(self) -> &'static str {
        self.0
    }
}

impl std::fmt::Display for PlannerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0)
    }
}

/// A planner name no planner has.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown planner {:?}; planners are {}", .0, planner_names())]
pub struct UnknownPlanner(pub String);

/// The registered planners' names, comma-separated.
fn planner_names() -> String {
    PlannerKind::all()
        .map(|k| k.0)
        .collect::<Vec<_>>()
        .join(", ")
}

impl Serialize for PlannerKind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.0)
    }
}

impl<'de> Deserialize<'de> for PlannerKind {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = std::borrow::Cow::<'de, str>::deserialize(d)?;
        Self::named(&name).map_err(serde::de::Error::custom)
    }
}

/// The option a registered planner owns under `name`, if one does.
pub fn own_option(name: &str) -> Option<&'static super::OwnOption> {
    PLANNERS
        .iter()
        .flat_map(|p| p.own_options())
        .find(|o| o.name == name)
}
