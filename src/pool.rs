//! A fixed pool of compute threads fed by a bounded queue: the CPU-bound
//! work (plans, offline simulations, session setup) runs here, never on the
//! async executor.
//!
//! A thread that finishes a job takes the next one straight from the queue,
//! without a wake-up in between, so a busy pool keeps its cores busy; the
//! queue is bounded, so a flood of work is refused at once ([`Full`]) instead
//! of piling up in memory. A job that panics is reported to its caller as
//! [`Lost`] and the thread goes on.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{self, Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};

use tokio::sync::oneshot;

type Job = Box<dyn FnOnce() + Send>;

/// The queue is full: the caller should shed the work.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("all {workers} compute threads are busy and {queued} jobs are waiting")]
pub struct Full {
    pub workers: usize,
    pub queued: usize,
}

/// The job panicked (or the pool shut down) before it answered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the computation failed unexpectedly")]
pub struct Lost;

#[derive(Debug, Default)]
struct Counts {
    /// Submitted and not started.
    queued: AtomicUsize,
    /// Running now.
    running: AtomicUsize,
}

/// Compute threads and their queue.
#[derive(Debug)]
pub struct ComputePool {
    tx: SyncSender<Job>,
    workers: usize,
    capacity: usize,
    counts: Arc<Counts>,
}

impl ComputePool {
    /// Starts `workers` threads (at least one) with room for `capacity`
    /// waiting jobs. The threads end when the pool is dropped and the queue
    /// has drained.
    pub fn new(workers: usize, capacity: usize) -> Self {
        let workers = workers.max(1);
        let (tx, rx) = mpsc::sync_channel::<Job>(capacity);
        let rx = Arc::new(Mutex::new(rx));
        let counts = Arc::new(Counts::default());
        for i in 0..workers {
            let (rx, counts) = (rx.clone(), counts.clone());
            std::thread::Builder::new()
                .name(format!("compute-{i}"))
                .spawn(move || worker(&rx, &counts))
                .expect("a compute thread starts");
        }
        Self {
            tx,
            workers,
            capacity,
            counts,
        }
    }

    pub fn workers(&self) -> usize {
        self.workers
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Jobs waiting for a thread.
    pub fn queued(&self) -> usize {
        self.counts.queued.load(Ordering::Relaxed)
    }

    /// Jobs running now.
    pub fn running(&self) -> usize {
        self.counts.running.load(Ordering::Relaxed)
    }

    /// Queues `f` like [`ComputePool::submit`], but gives it back with the
    /// refusal when the queue has no room, so that work which must not be
    /// lost (a live session's state) can wait and try again.
    #[allow(clippy::type_complexity)]
    pub fn submit_or_return<T, F>(
        &self,
        f: F,
    ) -> Result<impl std::future::Future<Output = Result<T, Lost>>, (F, Full)>
    where
        T: Send + 'static,
        F: FnOnce() -> T + Send + 'static,
    {
        let slot = Arc::new(Mutex::new(Some(f)));
        let job_slot = slot.clone();
        match self.submit(move || {
            let f = job_slot
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .take()
                .expect("a job runs once");
            f()
        }) {
            Ok(answer) => Ok(answer),
            Err(full) => {
                // The refused job was dropped unrun: its closure is still here.
                let f = slot
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .take()
                    .expect("a refused job did not run");
                Err((f, full))
            }
        }
    }

    /// Runs `f` on the pool, waiting `retry` between tries while the queue
    /// is full (for work that must not be shed, such as a live session's).
    pub async fn submit_waiting<T, F>(&self, f: F, retry: std::time::Duration) -> Result<T, Lost>
    where
        T: Send + 'static,
        F: FnOnce() -> T + Send + 'static,
    {
        let mut job = f;
        loop {
            match self.submit_or_return(job) {
                Ok(answer) => return answer.await,
                Err((back, _full)) => {
                    job = back;
                    tokio::time::sleep(retry).await;
                }
            }
        }
    }

    /// Queues `f`; the returned future yields its result. Refused with
    /// [`Full`] when the queue has no room.
    pub fn submit<T, F>(
        &self,
        f: F,
    ) -> Result<impl std::future::Future<Output = Result<T, Lost>>, Full>
    where
        T: Send + 'static,
        F: FnOnce() -> T + Send + 'static,
    {
        let (reply, answer) = oneshot::channel();
        let job: Job = Box::new(move || {
            // The caller may have gone away; the result is then dropped.
            let _ = reply.send(f());
        });
        self.counts.queued.fetch_add(1, Ordering::Relaxed);
        match self.tx.try_send(job) {
            Ok(()) => Ok(async move { answer.await.map_err(|_| Lost) }),
            Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => {
                let queued = self.counts.queued.fetch_sub(1, Ordering::Relaxed) - 1;
                Err(Full {
                    workers: self.workers,
                    queued,
                })
            }
        }
    }
}

fn worker(rx: &Mutex<Receiver<Job>>, counts: &Counts) {
    loop {
        // A poisoned lock only means another thread panicked while waiting
        // on the queue; the receiver itself is intact.
        let next = rx.lock().unwrap_or_else(|p| p.into_inner()).recv();
        let Ok(job) = next else { return };
        counts.queued.fetch_sub(1, Ordering::Relaxed);
        counts.running.fetch_add(1, Ordering::Relaxed);
        // A panic drops the job's reply sender: the caller sees `Lost`.
        let _ = catch_unwind(AssertUnwindSafe(job));
        counts.running.fetch_sub(1, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Barrier;

    #[tokio::test]
    async fn runs_jobs_and_returns_their_results() {
        let pool = ComputePool::new(2, 8);
        let a = pool.submit(|| 2 + 2).unwrap();
        let b = pool.submit(|| "done".to_string()).unwrap();
        assert_eq!(a.await, Ok(4));
        assert_eq!(b.await.as_deref(), Ok("done"));
        assert_eq!(pool.workers(), 2);
    }

    #[tokio::test]
    async fn a_full_queue_refuses_at_once_and_recovers() {
        let pool = ComputePool::new(1, 2);
        let gate = Arc::new(Barrier::new(2));
        let g = gate.clone();
        let blocker = pool.submit(move || g.wait()).unwrap();
        // Wait until the blocker runs, so the queue itself is empty.
        while pool.running() == 0 {
            tokio::task::yield_now().await;
        }
        let queued: Vec<_> = (0..2).map(|i| pool.submit(move || i).unwrap()).collect();
        let refused = pool.submit(|| 99).err().expect("the queue is full");
        assert_eq!(
            refused,
            Full {
                workers: 1,
                queued: 2
            }
        );
        assert_eq!(pool.queued(), 2);
        // Work that must not be lost comes back with the refusal, unrun.
        let owned = String::from("abc");
        let (back, full) = pool
            .submit_or_return(move || owned.len())
            .err()
            .expect("the queue is full");
        assert_eq!(full.queued, 2);
        assert_eq!(back(), 3);
        gate.wait();
        blocker.await.unwrap();
        for (i, q) in queued.into_iter().enumerate() {
            assert_eq!(q.await, Ok(i));
        }
        assert_eq!(pool.submit(|| 7).unwrap().await, Ok(7));
        let owned = String::from("de");
        let answer = pool.submit_or_return(move || owned.len()).ok().unwrap();
        assert_eq!(answer.await, Ok(2));
    }

    #[tokio::test]
    async fn a_panicking_job_is_lost_and_the_thread_goes_on() {
        let pool = ComputePool::new(1, 4);
        let lost = pool.submit(|| -> u32 { panic!("boom") }).unwrap();
        assert_eq!(lost.await, Err(Lost));
        assert_eq!(pool.submit(|| 5).unwrap().await, Ok(5));
        // The thread counts the job finished just after its answer is sent.
        for _ in 0..10_000 {
            if pool.running() == 0 {
                break;
            }
            std::thread::sleep(std::time::Duration::from_micros(100));
        }
        assert_eq!(pool.running(), 0);
    }
}
