//! Where mission records are kept: one small trait, and the default store,
//! in memory and bounded (the last N records or M bytes, the oldest
//! evicted first).

use std::collections::{HashMap, VecDeque};
use std::sync::Mutex;

use super::{MissionInfo, MissionRecord, MissionState};
use crate::sim::record::SimEvent;

/// A store's failure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StoreError {
    /// No record with this id (for an update of a live mission).
    #[error("no mission {0:?}")]
    NotFound(String),
    /// The record is live: only a finished record may be deleted.
    #[error("mission {0:?} is still running")]
    Live(String),
    /// One record larger than the whole store.
    #[error("the record of mission {id:?} takes {bytes} bytes, more than the store's {max_bytes}")]
    TooLarge {
        id: String,
        bytes: usize,
        max_bytes: usize,
    },
    /// The backing database failed.
    #[error("the mission store failed: {0}")]
    Backend(String),
}

/// Which records to list, newest first.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ListQuery {
    /// Only these states (all when empty).
    pub states: Vec<MissionState>,
    /// Records to skip.
    pub offset: usize,
    /// At most this many.
    pub limit: usize,
}

/// One page of a listing.
#[derive(Debug, Clone)]
pub struct Page {
    pub missions: Vec<MissionInfo>,
    /// Records that match, over all pages.
    pub total: usize,
}

/// Keeps mission records. Each call is short (no call waits on a mission);
/// a store backed by a database may block on it, so callers on an async
/// executor run them on a blocking thread.
pub trait MissionStore: Send + Sync + std::fmt::Debug {
    /// Keeps a record, replacing the one with its id.
    fn put(&self, record: MissionRecord) -> Result<(), StoreError>;
    /// A live mission's progress: where it stands, and the events since
    /// the last call (appended to its log).
    fn progress(&self, info: &MissionInfo, new_events: &[SimEvent]) -> Result<(), StoreError>;
    fn get(&self, id: &str) -> Result<Option<MissionRecord>, StoreError>;
    fn list(&self, query: &ListQuery) -> Result<Page, StoreError>;
    /// Deletes a record that is no longer live; `false` when there was none.
    fn delete(&self, id: &str) -> Result<bool, StoreError>;
}

/// The default store: in memory, bounded by a count of records and by
/// their bytes (as JSON), the oldest records evicted first. A live record
/// is never evicted while newer or finished ones could go instead.
#[derive(Debug)]
pub struct MemoryStore {
    max_records: usize,
    max_bytes: usize,
    inner: Mutex<Inner>,
}

#[derive(Debug, Default)]
struct Inner {
    /// Ids, oldest first (by when they were first put).
    order: VecDeque<String>,
    records: HashMap<String, (MissionRecord, usize)>,
    bytes: usize,
}

/// A record's size as the store counts it: its JSON.
pub fn record_bytes(record: &MissionRecord) -> usize {
    serde_json::to_vec(record).map_or(usize::MAX, |v| v.len())
}

fn events_bytes(events: &[SimEvent]) -> usize {
    events
        .iter()
        .map(|e| serde_json::to_vec(e).map_or(0, |v| v.len() + 1))
        .sum()
}

impl MemoryStore {
    pub fn new(max_records: usize, max_bytes: usize) -> Self {
        Self {
            max_records: max_records.max(1),
            max_bytes,
            inner: Mutex::new(Inner::default()),
        }
    }

    /// Records kept, and their bytes.
    pub fn usage(&self) -> (usize, usize) {
        let inner = self.lock();
        (inner.records.len(), inner.bytes)
    }

    fn limits(&self) -> (usize, usize) {
        (self.max_records, self.max_bytes)
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Inner> {
        // A panic while holding the lock leaves consistent data (every
        // change is made in one step), so a poisoned lock is taken as is.
        self.inner
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

impl Inner {
    /// Evicts the oldest records, finished ones before live ones, until
    /// `extra_records` more records and `extra_bytes` more bytes fit
    /// within `limits` (records, bytes), sparing `keep`.
    fn make_room(
        &mut self,
        extra_records: usize,
        extra_bytes: usize,
        (max_records, max_bytes): (usize, usize),
        keep: &str,
    ) {
        for live_too in [false, true] {
            let mut k = 0;
            while k < self.order.len()
                && (self.records.len() + extra_records > max_records
                    || self.bytes + extra_bytes > max_bytes)
            {
                let id = &self.order[k];
                let evict = id != keep
                    && self
                        .records
                        .get(id)
                        .is_some_and(|(r, _)| live_too || !r.info.state.is_live());
                if evict {
                    let id = self.order.remove(k).expect("in range");
                    if let Some((_, bytes)) = self.records.remove(&id) {
                        self.bytes -= bytes;
                    }
                } else {
                    k += 1;
                }
            }
        }
    }
}

impl MissionStore for MemoryStore {
    fn put(&self, record: MissionRecord) -> Result<(), StoreError> {
        let bytes = record_bytes(&record);
        if bytes > self.max_bytes {
            return Err(StoreError::TooLarge {
                id: record.info.id.clone(),
                bytes,
                max_bytes: self.max_bytes,
            });
        }
        let mut inner = self.lock();
        let id = record.info.id.clone();
        let replaced = inner.records.remove(&id);
        if let Some((_, old)) = &replaced {
            inner.bytes -= old;
        }
        inner.make_room(1, bytes, self.limits(), &id);
        if replaced.is_none() {
            inner.order.push_back(id.clone());
        }
        inner.bytes += bytes;
        inner.records.insert(id, (record, bytes));
        Ok(())
    }

    fn progress(&self, info: &MissionInfo, new_events: &[SimEvent]) -> Result<(), StoreError> {
        let extra = events_bytes(new_events);
        let mut inner = self.lock();
        if !inner.records.contains_key(&info.id) {
            return Err(StoreError::NotFound(info.id.clone()));
        }
        inner.make_room(0, extra, self.limits(), &info.id);
        let (record, bytes) = inner.records.get_mut(&info.id).expect("checked");
        record.info = info.clone();
        record.event_log.extend_from_slice(new_events);
        *bytes += extra;
        inner.bytes += extra;
        Ok(())
    }

    fn get(&self, id: &str) -> Result<Option<MissionRecord>, StoreError> {
        Ok(self.lock().records.get(id).map(|(r, _)| r.clone()))
    }

    fn list(&self, query: &ListQuery) -> Result<Page, StoreError> {
        let inner = self.lock();
        let matching: Vec<&MissionInfo> = inner
            .order
            .iter()
            .rev()
            .filter_map(|id| inner.records.get(id).map(|(r, _)| &r.info))
            .filter(|i| query.states.is_empty() || query.states.contains(&i.state))
            .collect();
        Ok(Page {
            total: matching.len(),
            missions: matching
                .into_iter()
                .skip(query.offset)
                .take(query.limit)
                .cloned()
                .collect(),
        })
    }

    fn delete(&self, id: &str) -> Result<bool, StoreError> {
        let mut inner = self.lock();
        match inner.records.get(id) {
            None => Ok(false),
            Some((r, _)) if r.info.state.is_live() => Err(StoreError::Live(id.to_string())),
            Some(_) => {
                let (_, bytes) = inner.records.remove(id).expect("present");
                inner.bytes -= bytes;
                inner.order.retain(|k| k != id);
                Ok(true)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::missions::MissionKind;

    /// A finished record of a short run on a small open map.
    fn a_record() -> MissionRecord {
        let request: crate::wire::simulate::SimRequest =
            serde_json::from_value(serde_json::json!({
                "grid": {"rows": ["............", "............", "............"]},
                "start": {"x": 1, "y": 1},
                "goal": {"x": 8, "y": 1},
            }))
            .unwrap();
        let run = crate::wire::simulate_run(
            request,
            &crate::wire::Limits { max_cells: 1 << 20 },
            8,
            &crate::plan::Budget::unlimited(),
        )
        .unwrap();
        MissionRecord::offline("test", (1, 2), run.request, run.map, run.response)
    }

    fn with(base: &MissionRecord, id: &str, state: MissionState) -> MissionRecord {
        let mut r = base.clone();
        r.info.id = id.into();
        r.info.state = state;
        r
    }

    fn ids(store: &MemoryStore) -> Vec<String> {
        let page = store
            .list(&ListQuery {
                limit: 100,
                ..ListQuery::default()
            })
            .unwrap();
        page.missions.into_iter().map(|m| m.id).collect()
    }

    #[test]
    fn the_oldest_finished_records_go_first_and_live_ones_last() {
        let base = a_record();
        assert_eq!(base.info.kind, MissionKind::Offline);
        let store = MemoryStore::new(3, usize::MAX);
        store.put(with(&base, "a", MissionState::Running)).unwrap();
        store.put(with(&base, "b", MissionState::Finished)).unwrap();
        store.put(with(&base, "c", MissionState::Finished)).unwrap();
        store.put(with(&base, "d", MissionState::Finished)).unwrap();
        // `b` went, not the older but live `a`.
        assert_eq!(ids(&store), ["d", "c", "a"]);
        // Replacing a record keeps its place and takes no slot.
        store.put(with(&base, "a", MissionState::Finished)).unwrap();
        assert_eq!(ids(&store), ["d", "c", "a"]);
        store.put(with(&base, "e", MissionState::Finished)).unwrap();
        assert_eq!(ids(&store), ["e", "d", "c"]);
    }

    #[test]
    fn the_bytes_are_bounded_and_counted_exactly() {
        let base = a_record();
        let one = record_bytes(&with(&base, "a", MissionState::Finished));
        // Room for two records, not three.
        let store = MemoryStore::new(100, 2 * one + one / 2);
        for id in ["a", "b", "c"] {
            store.put(with(&base, id, MissionState::Finished)).unwrap();
        }
        assert_eq!(ids(&store), ["c", "b"]);
        assert_eq!(store.usage(), (2, 2 * one));
        assert!(store.delete("b").unwrap());
        assert_eq!(store.usage(), (1, one));
        // One record larger than the whole store is refused, not kept.
        let small = MemoryStore::new(100, one - 1);
        assert!(matches!(
            small.put(with(&base, "a", MissionState::Finished)),
            Err(StoreError::TooLarge { .. })
        ));
        assert_eq!(small.usage(), (0, 0));
    }

    #[test]
    fn progress_appends_events_and_live_records_are_not_deleted() {
        let base = a_record();
        // The run's one event (the goal), and a second one after it.
        let mut events = base.event_log.clone();
        let mut second = events[0].clone();
        second.seq = 2;
        events.push(second);
        let mut live = with(&base, "a", MissionState::Running);
        live.event_log.clear();
        let store = MemoryStore::new(10, usize::MAX);
        store.put(live.clone()).unwrap();
        let before = store.usage().1;
        let mut info = live.info.clone();
        info.sim_t_s = 4.5;
        store.progress(&info, &events[..1]).unwrap();
        store.progress(&info, &events[1..]).unwrap();
        let got = store.get("a").unwrap().unwrap();
        assert_eq!(got.event_log, events);
        assert_eq!(got.info.sim_t_s, 4.5);
        assert_eq!(store.usage().1, before + events_bytes(&events));
        assert_eq!(store.delete("a"), Err(StoreError::Live("a".into())));
        assert!(matches!(
            store.progress(&with(&base, "zz", MissionState::Running).info, &[]),
            Err(StoreError::NotFound(_))
        ));
        info.state = MissionState::Finished;
        store.progress(&info, &[]).unwrap();
        assert_eq!(store.delete("a"), Ok(true));
        assert_eq!(store.get("a").unwrap().map(|r| r.info.id), None);
    }

    #[test]
    fn listings_filter_by_state_and_page() {
        let base = a_record();
        let store = MemoryStore::new(10, usize::MAX);
        for (id, state) in [
            ("a", MissionState::Finished),
            ("b", MissionState::Running),
            ("c", MissionState::Abandoned),
            ("d", MissionState::Finished),
        ] {
            store.put(with(&base, id, state)).unwrap();
        }
        let page = store
            .list(&ListQuery {
                states: vec![MissionState::Finished, MissionState::Abandoned],
                offset: 1,
                limit: 1,
            })
            .unwrap();
        assert_eq!(page.total, 3);
        assert_eq!(
            page.missions
                .iter()
                .map(|m| m.id.as_str())
                .collect::<Vec<_>>(),
            ["c"]
        );
    }
}
