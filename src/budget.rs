//! What a request's work runs under (a deadline, a cancel flag), and how
//! it was stopped. Every stage that can take long on a client's input
//! checks it: decoding, resampling, burning zones, the configuration
//! space, the search, smoothing and the answer; each stage checks often
//! enough (every row, every few thousand expansions) that a stopped
//! request frees its thread within milliseconds of its deadline.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Why a search stopped before it finished.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum Stopped {
    #[error("planning exceeded its deadline of {deadline_ms} ms after {expanded} expansions")]
    DeadlineExceeded { deadline_ms: u64, expanded: u64 },
    #[error("planning was cancelled after {expanded} expansions")]
    Cancelled { expanded: u64 },
}

impl Stopped {
    /// The same stop, with `more` expansions of an earlier pass added.
    pub fn plus_expanded(self, more: u64) -> Self {
        match self {
            Self::DeadlineExceeded {
                deadline_ms,
                expanded,
            } => Self::DeadlineExceeded {
                deadline_ms,
                expanded: expanded + more,
            },
            Self::Cancelled { expanded } => Self::Cancelled {
                expanded: expanded + more,
            },
        }
    }
}

/// Limits a search may run under: a deadline and/or a cancel flag.
#[derive(Debug, Clone, Default)]
pub struct Budget {
    deadline: Option<(Instant, u64)>,
    cancel: Option<Arc<AtomicBool>>,
}

impl Budget {
    /// No deadline, no cancel flag.
    pub fn unlimited() -> Self {
        Self::default()
    }

    /// Stops searches once `timeout` has passed since `since`.
    pub fn with_deadline(mut self, since: Instant, timeout: Duration) -> Self {
        self.deadline = Some((since + timeout, timeout.as_millis() as u64));
        self
    }

    /// Stops searches once `flag` is set.
    pub fn with_cancel_flag(mut self, flag: Arc<AtomicBool>) -> Self {
        self.cancel = Some(flag);
        self
    }

    /// The deadline, ms from the request's arrival (`None`: unlimited).
    pub fn deadline_ms(&self) -> Option<u64> {
        self.deadline.map(|(_, ms)| ms)
    }

    /// `Err` once the deadline is less than `ahead` away, or the flag is
    /// set: for work that cannot stop midway, before a piece that takes
    /// about `ahead` (a simulation's tick), so that it ends by the deadline.
    pub fn check_ahead(&self, expanded: u64, ahead: Duration) -> Result<(), Stopped> {
        match self.deadline {
            Some((at, deadline_ms)) if Instant::now() + ahead >= at => {
                Err(Stopped::DeadlineExceeded {
                    deadline_ms,
                    expanded,
                })
            }
            _ => self.check(expanded),
        }
    }

    /// `Err` once the deadline has passed or the flag is set.
    pub fn check(&self, expanded: u64) -> Result<(), Stopped> {
        if let Some(flag) = &self.cancel {
            if flag.load(Ordering::Relaxed) {
                return Err(Stopped::Cancelled { expanded });
            }
        }
        if let Some((at, deadline_ms)) = self.deadline {
            if Instant::now() >= at {
                return Err(Stopped::DeadlineExceeded {
                    deadline_ms,
                    expanded,
                });
            }
        }
        Ok(())
    }
}
