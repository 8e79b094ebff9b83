//! The suite's rates: counts of how missions ended, overall and by map
//! kind, and their table.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::{MapKind, MissionResult};
use crate::sim::EndReason;

/// How a set of missions ended.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Counts {
    pub missions: usize,
    pub reached: usize,
    pub collisions: usize,
    pub no_path: usize,
    /// Missions that ended `stalled` (every recovery failed).
    pub ended_stalled: usize,
    pub timeouts: usize,
}

impl Counts {
    fn of<'a>(results: impl Iterator<Item = &'a MissionResult>) -> Self {
        let mut c = Self {
            missions: 0,
            reached: 0,
            collisions: 0,
            no_path: 0,
            ended_stalled: 0,
            timeouts: 0,
        };
        for r in results {
            c.missions += 1;
            c.collisions += usize::from(r.collided);
            match r.end_reason {
                EndReason::GoalReached => c.reached += 1,
                EndReason::NoPath => c.no_path += 1,
                EndReason::Stalled => c.ended_stalled += 1,
                EndReason::Timeout => c.timeouts += 1,
                EndReason::Collision | EndReason::Stopped => {}
            }
        }
        c
    }

    /// One row of the report's table.
    fn row(&self, f: &mut fmt::Formatter<'_>, label: &str) -> fmt::Result {
        writeln!(
            f,
            "| {:<10} | {:>8} | {:>7} | {:>10} | {:>7} | {:>7} | {:>7} |",
            label,
            self.missions,
            self.reached,
            self.collisions,
            self.no_path,
            self.ended_stalled,
            self.timeouts
        )
    }
}

/// The suite's rates.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SuiteReport {
    pub seed: u64,
    #[serde(flatten)]
    pub all: Counts,
    pub reach_rate: f64,
    /// Missions whose first plan found a route (all but the `no_path`
    /// answers at t = 0).
    pub routed: usize,
    /// Share of those that reached the goal (`null` when there are none).
    pub routed_reach_rate: Option<f64>,
    /// Missions that stalled at least once.
    pub missions_with_stalls: usize,
    /// Stalls over all missions.
    pub stalls: u32,
    /// Mean mission time of the missions that reached the goal, s.
    pub mean_time_s: Option<f64>,
    pub by_kind: Vec<KindReport>,
    pub results: Vec<MissionResult>,
}

/// The rates of one map kind.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct KindReport {
    pub kind: MapKind,
    #[serde(flatten)]
    pub counts: Counts,
}

impl SuiteReport {
    pub fn of(seed: u64, results: Vec<MissionResult>) -> Self {
        let all = Counts::of(results.iter());
        let times: Vec<f64> = results
            .iter()
            .filter(|r| r.end_reason == EndReason::GoalReached)
            .map(|r| r.total_time_s)
            .collect();
        let mut kinds: Vec<MapKind> = Vec::new();
        for r in &results {
            if !kinds.contains(&r.kind) {
                kinds.push(r.kind);
            }
        }
        let by_kind = kinds
            .into_iter()
            .map(|kind| KindReport {
                kind,
                counts: Counts::of(results.iter().filter(|r| r.kind == kind)),
            })
            .collect();
        let routed = results
            .iter()
            .filter(|r| r.no_path_at_s != Some(0.0))
            .count();
        Self {
            seed,
            routed,
            routed_reach_rate: (routed > 0).then(|| all.reached as f64 / routed as f64),
            reach_rate: if all.missions == 0 {
                0.0
            } else {
                all.reached as f64 / all.missions as f64
            },
            all,
            missions_with_stalls: results.iter().filter(|r| r.stalls > 0).count(),
            stalls: results.iter().map(|r| r.stalls).sum(),
            mean_time_s: (!times.is_empty())
                .then(|| times.iter().sum::<f64>() / times.len() as f64),
            by_kind,
            results,
        }
    }
}

impl fmt::Display for SuiteReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{} missions, seed {}", self.all.missions, self.seed)?;
        writeln!(f)?;
        writeln!(
            f,
            "| {:<10} | {:>8} | {:>7} | {:>10} | {:>7} | {:>7} | {:>7} |",
            "maps", "missions", "reached", "collisions", "no path", "stalled", "timeout"
        )?;
        writeln!(
            f,
            "|{:-<12}|{:->10}|{:->9}|{:->12}|{:->9}|{:->9}|{:->9}|",
            "", "", "", "", "", "", ""
        )?;
        for k in &self.by_kind {
            k.counts.row(f, k.kind.as_str())?;
        }
        self.all.row(f, "all")?;
        writeln!(f)?;
        writeln!(f, "reach rate          {:.1} %", 100.0 * self.reach_rate)?;
        if let Some(rate) = self.routed_reach_rate {
            writeln!(
                f,
                "  with a route      {:.1} % ({} of the {} missions whose first plan found one)",
                100.0 * rate,
                self.all.reached,
                self.routed
            )?;
        }
        writeln!(
            f,
            "stalls              {} in {} missions (recovered unless the mission ended stalled)",
            self.stalls, self.missions_with_stalls
        )?;
        match self.mean_time_s {
            Some(t) => writeln!(
                f,
                "mean mission time   {t:.1} s (missions that reached the goal)"
            ),
            None => writeln!(f, "mean mission time   -"),
        }
    }
}
