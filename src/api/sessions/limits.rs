//! A session's two bounds on its client: the bytes its outgoing queue may
//! hold, and the rate of the messages it takes.

use std::sync::Arc;

use axum::extract::ws::Message;
use tokio::time::Instant;

/// The bytes a session's queue may hold: one permit a byte, held by each
/// queued frame until it is written.
pub(super) struct ByteBudget {
    pub(super) room: Arc<tokio::sync::Semaphore>,
    limit: u32,
}

impl ByteBudget {
    pub(super) fn new(limit: usize) -> Self {
        let limit = u32::try_from(limit.max(1)).unwrap_or(u32::MAX);
        Self {
            room: Arc::new(tokio::sync::Semaphore::new(limit as usize)),
            limit,
        }
    }

    /// A frame's permits: its length, or the whole budget for a frame
    /// larger than that (which then waits for an empty queue).
    pub(super) fn permits_for(&self, m: &Message) -> u32 {
        let len = match m {
            Message::Text(t) => t.len(),
            Message::Binary(b) => b.len(),
            _ => 0,
        };
        u32::try_from(len.max(1))
            .unwrap_or(u32::MAX)
            .min(self.limit)
    }
}

/// A token bucket over client messages: `rate` per second, bursts of `rate`.
pub(super) struct RateLimit {
    rate: f64,
    tokens: f64,
    last: Instant,
    /// Messages refused since the last one allowed.
    refused: u32,
    /// The client was told of this burst already (until the bucket refills).
    warned: bool,
}

pub(super) enum Admit {
    Yes,
    /// Over the limit: tell the client once, then ignore quietly.
    Warn,
    Ignore,
    /// Flooding: ten seconds' worth refused in a row.
    Disconnect,
}

impl RateLimit {
    pub(super) fn new(per_s: u32) -> Self {
        let rate = f64::from(per_s.max(1));
        Self {
            rate,
            tokens: rate,
            last: Instant::now(),
            refused: 0,
            warned: false,
        }
    }

    pub(super) fn admit(&mut self) -> Admit {
        self.admit_at(Instant::now())
    }

    fn admit_at(&mut self, now: Instant) -> Admit {
        self.tokens = (self.tokens + (now - self.last).as_secs_f64() * self.rate).min(self.rate);
        self.last = now;
        // A full bucket ends the burst: the next one is worth a warning again.
        if self.tokens >= self.rate {
            self.warned = false;
        }
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            self.refused = 0;
            return Admit::Yes;
        }
        self.refused += 1;
        if f64::from(self.refused) >= 10.0 * self.rate {
            Admit::Disconnect
        } else if !self.warned {
            self.warned = true;
            Admit::Warn
        } else {
            Admit::Ignore
        }
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use super::*;

    fn kind(a: Admit) -> &'static str {
        match a {
            Admit::Yes => "yes",
            Admit::Warn => "warn",
            Admit::Ignore => "ignore",
            Admit::Disconnect => "disconnect",
        }
    }

    #[test]
    fn the_rate_warning_comes_once_a_burst() {
        let mut limit = RateLimit::new(2);
        let t0 = limit.last;
        let mut at = |ms: u64| kind(limit.admit_at(t0 + Duration::from_millis(ms)));
        assert_eq!(
            [at(0), at(0), at(0), at(0)],
            ["yes", "yes", "warn", "ignore"]
        );
        // Half a second gives one message back; the burst goes on: no new warning.
        assert_eq!([at(500), at(500)], ["yes", "ignore"]);
        // Once the bucket is full again, a new burst is warned of again.
        assert_eq!([at(2500), at(2500), at(2500)], ["yes", "yes", "warn"]);
    }
}
