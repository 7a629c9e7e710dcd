//! One direction's envelope of the one-way delays (steps 1–3 of the parent module's method, for
//! one direction): the tightest point of each bucket of board time over the window, the slope of
//! their convex hull (Moon et al.) and the intercept for a given slope.

use std::collections::VecDeque;

/// One point of an envelope: board time, and board − host as that datagram saw it [µs].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Point {
    pub(super) x_us: f64,
    pub(super) y_us: f64,
}

/// Which side of θ a direction's points lie on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Side {
    /// host → board: u ≥ θ, the tightest point of a bucket is the smallest.
    Above,
    /// board → host: v ≤ θ, the tightest is the largest.
    Below,
}

/// The tightest point of each bucket of one direction, in board-time order, over the window.
#[derive(Debug, Clone)]
pub(super) struct Envelope {
    side: Side,
    /// (bucket index, its tightest point), bucket indices increasing.
    pub(super) buckets: VecDeque<(i64, Point)>,
    capacity: usize,
}

impl Envelope {
    pub(super) fn new(side: Side, capacity: usize) -> Self {
        Self { side, buckets: VecDeque::with_capacity(capacity), capacity }
    }

    fn tighter(&self, a: Point, b: Point) -> bool {
        match self.side {
            Side::Above => a.y_us < b.y_us,
            Side::Below => a.y_us > b.y_us,
        }
    }

    /// Adds a point; returns true when it opened a new bucket (the previous newest is final).
    pub(super) fn add(&mut self, p: Point, bucket_us: i64, window_us: i64) -> bool {
        let index = (p.x_us / bucket_us as f64).floor() as i64;
        // Reordered datagrams are rare and near the end: search from the back.
        let pos = self.buckets.iter().rposition(|(i, _)| *i <= index);
        let opened = match pos {
            Some(k) if self.buckets[k].0 == index => {
                if self.tighter(p, self.buckets[k].1) {
                    self.buckets[k].1 = p;
                }
                false
            }
            Some(k) => {
                self.buckets.insert(k + 1, (index, p));
                k + 1 == self.buckets.len() - 1
            }
            None => {
                self.buckets.push_front((index, p));
                self.buckets.len() == 1
            }
        };
        let newest = self.buckets.back().map_or(index, |(i, _)| *i);
        let oldest_kept = newest - window_us / bucket_us;
        while self.buckets.len() > self.capacity
            || self.buckets.front().is_some_and(|(i, _)| *i < oldest_kept)
        {
            self.buckets.pop_front();
        }
        opened
    }

    fn points(&self) -> impl Iterator<Item = Point> + '_ {
        self.buckets.iter().map(|(_, p)| *p)
    }

    pub(super) fn span_us(&self) -> f64 {
        match (self.buckets.front(), self.buckets.back()) {
            (Some((_, a)), Some((_, b))) => b.x_us - a.x_us,
            _ => 0.0,
        }
    }

    /// With slope `b`, the intercept of the line through the tightest point: θ(x) ≤ a + b·x for
    /// the points above, ≥ for the points below.
    pub(super) fn intercept(&self, b: f64) -> Option<f64> {
        let values = self.points().map(|p| p.y_us - b * p.x_us);
        match self.side {
            Side::Above => values.reduce(f64::min),
            Side::Below => values.reduce(f64::max),
        }
    }

    /// The slope of the hull edge above the points' mean board time (Moon et al.): the line on
    /// the envelope's side of every point with the least total distance to them. `hull` is
    /// scratch space.
    pub(super) fn hull_slope(&self, hull: &mut Vec<Point>) -> Option<f64> {
        let n = self.buckets.len();
        if n < 2 {
            return None;
        }
        hull.clear();
        // Andrew's monotone chain on the points in x order: for the upper hull (points below θ)
        // drop a middle point that lies on or below the chord, for the lower hull on or above.
        let sign = match self.side {
            Side::Below => 1.0,
            Side::Above => -1.0,
        };
        for p in self.points() {
            while hull.len() >= 2 {
                let (a, b) = (hull[hull.len() - 2], hull[hull.len() - 1]);
                let cross = (b.x_us - a.x_us) * (p.y_us - a.y_us) - (b.y_us - a.y_us) * (p.x_us - a.x_us);
                if sign * cross >= 0.0 {
                    hull.pop();
                } else {
                    break;
                }
            }
            hull.push(p);
        }
        let mean_x = self.points().map(|p| p.x_us).sum::<f64>() / n as f64;
        let edge = hull.windows(2).find(|w| w[1].x_us >= mean_x).or_else(|| hull.windows(2).last())?;
        Some((edge[1].y_us - edge[0].y_us) / (edge[1].x_us - edge[0].x_us))
    }
}
