//! A work queue that holds each key at most once.

use std::collections::{HashSet, VecDeque};
use std::hash::Hash;

use del3d::VertexId;

/// A first-in first-out queue of `(key, payload)` items in which a key waits
/// at most once: pushing a key that is waiting does nothing, and a popped key
/// can be queued again.
pub(crate) struct DedupQueue<K: QueueKey, V = ()> {
    items: VecDeque<(K, V)>,
    waiting: K::Set,
}

/// A key type and the set that records which keys wait.
pub(crate) trait QueueKey: Copy {
    /// The set of waiting keys.
    type Set: KeySet<Self> + Default;
}

/// A set of keys (dense flags for vertices, a hash set for pairs).
pub(crate) trait KeySet<K> {
    /// Add `k`; whether it was absent.
    fn insert(&mut self, k: K) -> bool;
    /// Remove `k`.
    fn remove(&mut self, k: K);
}

/// One flag per vertex index.
#[derive(Default)]
pub(crate) struct VertexFlags(Vec<bool>);

impl KeySet<VertexId> for VertexFlags {
    fn insert(&mut self, v: VertexId) -> bool {
        if self.0.len() <= v.index() {
            self.0.resize(v.index() + 1, false);
        }
        !std::mem::replace(&mut self.0[v.index()], true)
    }
    fn remove(&mut self, v: VertexId) {
        if let Some(f) = self.0.get_mut(v.index()) {
            *f = false;
        }
    }
}

impl QueueKey for VertexId {
    type Set = VertexFlags;
}

impl<K: Hash + Eq> KeySet<K> for HashSet<K> {
    fn insert(&mut self, k: K) -> bool {
        HashSet::insert(self, k)
    }
    fn remove(&mut self, k: K) {
        HashSet::remove(self, &k);
    }
}

impl QueueKey for (VertexId, VertexId) {
    type Set = HashSet<(VertexId, VertexId)>;
}

impl<K: QueueKey, V> Default for DedupQueue<K, V> {
    fn default() -> Self {
        DedupQueue {
            items: VecDeque::new(),
            waiting: K::Set::default(),
        }
    }
}

impl<K: QueueKey, V> DedupQueue<K, V> {
    /// Queue `key` with `payload` unless `key` is waiting already; whether it
    /// was queued.
    pub fn push(&mut self, key: K, payload: V) -> bool {
        let fresh = self.waiting.insert(key);
        if fresh {
            self.items.push_back((key, payload));
        }
        fresh
    }

    /// The oldest item; its key may be queued again from now on.
    pub fn pop(&mut self) -> Option<(K, V)> {
        let (k, v) = self.items.pop_front()?;
        self.waiting.remove(k);
        Some((k, v))
    }

    /// Items waiting.
    pub fn len(&self) -> usize {
        self.items.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_waiting_key_is_queued_once_and_again_after_its_pop() {
        let mut q: DedupQueue<VertexId> = DedupQueue::default();
        assert!(q.push(VertexId(3), ()));
        assert!(q.push(VertexId(1), ()));
        assert!(!q.push(VertexId(3), ()));
        assert_eq!(q.len(), 2);
        assert_eq!(q.pop().map(|x| x.0), Some(VertexId(3)));
        assert!(q.push(VertexId(3), ()));
        assert_eq!(q.pop().map(|x| x.0), Some(VertexId(1)));
        assert_eq!(q.pop().map(|x| x.0), Some(VertexId(3)));
        assert!(q.pop().is_none());
    }

    #[test]
    fn pair_keys_dedup_on_the_key_and_keep_the_first_payload() {
        let mut q: DedupQueue<(VertexId, VertexId), u32> = DedupQueue::default();
        let k = (VertexId(1), VertexId(2));
        assert!(q.push(k, 10));
        assert!(!q.push(k, 20));
        assert_eq!(q.pop(), Some((k, 10)));
        assert!(q.pop().is_none());
    }
}
