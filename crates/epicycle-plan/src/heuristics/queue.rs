//! The exploration's priority queue.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Costs below this go to buckets; the rare larger ones to a heap.
const BUCKETS: u32 = 1 << 14;

/// A monotone priority queue for the exploration (Dial's buckets): costs are small integers
/// and never pushed below the last popped one, so pushing and popping take constant time.
#[derive(Default)]
pub(super) struct BucketQueue {
    buckets: Vec<Vec<u32>>,
    /// The bucket being emptied; lower ones are empty.
    current: usize,
    /// One past the highest bucket used since the last clear.
    used: usize,
    overflow: BinaryHeap<Reverse<(u32, u32)>>,
}

impl BucketQueue {
    pub(super) fn clear(&mut self) {
        for b in &mut self.buckets[..self.used] {
            b.clear();
        }
        self.current = 0;
        self.used = 0;
        self.overflow.clear();
    }

    pub(super) fn push(&mut self, cost: u32, item: u32) {
        if cost >= BUCKETS {
            self.overflow.push(Reverse((cost, item)));
            return;
        }
        let c = cost as usize;
        debug_assert!(c >= self.current, "pushed below the last popped cost");
        if c >= self.buckets.len() {
            self.buckets.resize_with(c + 1, Vec::new);
        }
        self.buckets[c].push(item);
        self.used = self.used.max(c + 1);
    }

    pub(super) fn pop(&mut self) -> Option<(u32, u32)> {
        while self.current < self.used {
            if let Some(item) = self.buckets[self.current].pop() {
                return Some((self.current as u32, item));
            }
            self.current += 1;
        }
        self.overflow.pop().map(|Reverse(x)| x)
    }
}
