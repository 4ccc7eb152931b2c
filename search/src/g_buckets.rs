//! The open list's smallest g, as a lower bound kept by counting.
//!
//! A second heap ordered by g doubled the cost of every push and of every stale pop, and cost
//! the bidirectional search about 40 % of its time. The stopping rule needs only a lower
//! bound on gmin, so open nodes are counted per bucket of g instead: a push or a close is
//! one increment or decrement, and the smallest non-empty bucket moves forward almost always
//! (gmin never falls with a consistent heuristic).

/// Buckets per unit of cost: the bound is at most this much below the exact gmin.
pub const G_RESOLUTION: f64 = 1.0 / 8.0;

#[derive(Debug, Default, Clone)]
pub struct GBuckets {
    counts: Vec<u32>,
    /// No bucket below this one holds a node.
    lowest: usize,
    /// Buckets at and above this one are all zero (for a cheap reset).
    used: usize,
}

impl GBuckets {
    fn bucket(g: f64) -> usize {
        (g / G_RESOLUTION) as usize
    }

    pub fn clear(&mut self) {
        self.counts[..self.used].fill(0);
        self.lowest = 0;
        self.used = 0;
    }

    /// A node became open with `g`.
    #[inline]
    pub fn add(&mut self, g: f64) {
        let b = Self::bucket(g);
        if b >= self.counts.len() {
            self.counts.resize((b + 1).next_power_of_two(), 0);
        }
        self.counts[b] += 1;
        self.lowest = self.lowest.min(b);
        self.used = self.used.max(b + 1);
    }

    /// A node with `g` stopped being open (closed, or improved to another g).
    #[inline]
    pub fn remove(&mut self, g: f64) {
        let b = Self::bucket(g);
        debug_assert!(self.counts[b] > 0, "removing a g that was never added");
        self.counts[b] -= 1;
    }

    /// A lower bound on the smallest g counted (within [`G_RESOLUTION`]), or `None`.
    pub fn min(&mut self) -> Option<f64> {
        while self.lowest < self.used && self.counts[self.lowest] == 0 {
            self.lowest += 1;
        }
        (self.lowest < self.used).then_some(self.lowest as f64 * G_RESOLUTION)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_is_a_lower_bound_within_the_resolution() {
        let mut buckets = GBuckets::default();
        assert_eq!(buckets.min(), None);
        buckets.add(3.3);
        buckets.add(1.5);
        assert_eq!(buckets.min(), Some(1.5));
        buckets.remove(1.5);
        let min = buckets.min().unwrap();
        assert!(min <= 3.3 && 3.3 - min < G_RESOLUTION);
        // A smaller g after the bound moved on (a reopened node) moves it back.
        buckets.add(0.2);
        assert_eq!(buckets.min(), Some(0.125));
        buckets.remove(0.2);
        buckets.remove(3.3);
        assert_eq!(buckets.min(), None);
        buckets.add(100.0);
        buckets.clear();
        assert_eq!(buckets.min(), None);
    }
}
