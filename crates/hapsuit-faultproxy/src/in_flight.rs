//! Datagrams in flight through an impaired network: each leaves when its delay is up, those due
//! at the same instant in the order they were sent. The proxy's queue, the simulated suit's and
//! the stepped clock-sync test's network.

use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

/// What is in flight, earliest due first.
pub struct InFlight<T> {
    queue: BinaryHeap<Reverse<Entry<T>>>,
    sent: u64,
}

struct Entry<T> {
    due_us: i64,
    /// Sending order: equal due times leave as they were sent.
    order: u64,
    item: T,
}

impl<T> PartialEq for Entry<T> {
    fn eq(&self, other: &Self) -> bool {
        (self.due_us, self.order) == (other.due_us, other.order)
    }
}
impl<T> Eq for Entry<T> {}
impl<T> PartialOrd for Entry<T> {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl<T> Ord for Entry<T> {
    fn cmp(&self, other: &Self) -> Ordering {
        (self.due_us, self.order).cmp(&(other.due_us, other.order))
    }
}

impl<T> Default for InFlight<T> {
    fn default() -> Self {
        Self { queue: BinaryHeap::new(), sent: 0 }
    }
}

impl<T: Clone> InFlight<T> {
    /// `item` sent at `now_us`, one copy per delay a [`super::impair::Channel`] gave it (none:
    /// lost; two: duplicated).
    pub fn send(&mut self, now_us: i64, delays_us: &[i64], item: T) {
        for d in delays_us {
            self.push(now_us + d, item.clone());
        }
    }
}

impl<T> InFlight<T> {
    /// `item` due at `due_us`.
    pub fn push(&mut self, due_us: i64, item: T) {
        self.sent += 1;
        self.queue.push(Reverse(Entry { due_us, order: self.sent, item }));
    }

    /// When the next one is due, if any is in flight.
    pub fn next_due_us(&self) -> Option<i64> {
        self.queue.peek().map(|Reverse(e)| e.due_us)
    }

    /// The next one due by `now_us` (its due time and itself), earliest first.
    pub fn pop_due(&mut self, now_us: i64) -> Option<(i64, T)> {
        if self.next_due_us()? > now_us {
            return None;
        }
        self.queue.pop().map(|Reverse(e)| (e.due_us, e.item))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn due_ones_leave_earliest_first_and_equal_times_in_sending_order() {
        let mut q = InFlight::default();
        q.send(0, &[30, 10], 'a');
        q.push(10, 'b');
        q.send(5, &[], 'x');
        assert_eq!(q.next_due_us(), Some(10));
        assert_eq!(q.pop_due(9), None);
        assert_eq!(q.pop_due(20), Some((10, 'a')));
        assert_eq!(q.pop_due(20), Some((10, 'b')));
        assert_eq!(q.pop_due(20), None);
        assert_eq!(q.pop_due(30), Some((30, 'a')));
        assert_eq!(q.next_due_us(), None);
    }
}
