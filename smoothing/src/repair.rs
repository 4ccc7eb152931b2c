//! Other key points where a corner has no room for a curve.
//!
//! Greedy line-of-sight key points sit where the path can last see ahead, which is often
//! right at a narrow passage: a turn just before or after a door leaves the curve no room
//! to swing, and the corner ends up sharp. These repairs move the turn to where there is
//! room, keeping every segment free for the robot: drop the key point, merge it with a
//! neighbour, or slide it back along its outgoing line (or on along its incoming one) into
//! open space, so that the path crosses the passage straight and turns before or after it.

use crate::clearance::{Obstacles, Point};
use crate::smooth::{Limits, sharp_corners};

/// Farthest a key point slides, and the step (cells).
const SLIDE_MAX: f64 = 8.0;
const SLIDE_STEP: f64 = 0.5;

/// `keys` with as many sharp corners removed as the repairs find, one corner at a time: a
/// repair is taken when it leaves fewer sharp corners among those it can affect, so the
/// whole path never gets worse.
pub fn repair(keys: Vec<Point>, obstacles: &Obstacles<'_>, limits: Limits) -> Vec<Point> {
    let mut keys = keys;
    // Each repair taken removes at least one sharp corner, so this ends.
    'repairs: loop {
        let sharp = sharp_corners(&keys, obstacles, limits);
        // `sharp[j]` is the corner at key `j + 1`.
        for at in (1..keys.len().saturating_sub(1)).filter(|&k| sharp[k - 1]) {
            let better = candidates(&keys, at, obstacles, limits.radius).find(|c| {
                sharp_between(&c.keys, c.from, c.to, obstacles, limits)
                    < sharp_between(&keys, c.from, c.to_before, obstacles, limits)
            });
            if let Some(c) = better {
                keys = c.keys;
                continue 'repairs;
            }
        }
        return keys;
    }
}

/// Sharp corners at key indices `from..=to` of `keys`, from the window that decides them.
fn sharp_between(
    keys: &[Point],
    from: usize,
    to: usize,
    obstacles: &Obstacles<'_>,
    limits: Limits,
) -> usize {
    let (from, to) = (from.max(1), to.min(keys.len().saturating_sub(2)));
    if from > to {
        return 0;
    }
    let lo = from.saturating_sub(2);
    let hi = (to + 2).min(keys.len() - 1);
    let sharp = sharp_corners(&keys[lo..=hi], obstacles, limits);
    // `sharp[j]` is the corner at key `lo + 1 + j`.
    (from..=to).filter(|&k| sharp[k - lo - 1]).count()
}

/// A changed key-point path, and the corners the change can affect, before and after it.
struct Candidate {
    keys: Vec<Point>,
    from: usize,
    to: usize,
    to_before: usize,
}

/// Replaces `keys[first..=last]` by `with`; a corner depends on two key points either side,
/// so corners from `first - 2` to two past the replacement are the ones that can change.
fn replace(keys: &[Point], first: usize, last: usize, with: &[Point]) -> Candidate {
    let mut changed = keys[..first].to_vec();
    changed.extend_from_slice(with);
    changed.extend_from_slice(&keys[last + 1..]);
    Candidate {
        keys: changed,
        from: first.saturating_sub(2),
        to: first + with.len() + 1,
        to_before: last + 2,
    }
}

/// Repairs of the corner at key `i`, least change first; every new segment is free for a
/// disc of `radius`.
fn candidates<'a>(
    keys: &'a [Point],
    i: usize,
    obstacles: &'a Obstacles<'a>,
    radius: f64,
) -> impl Iterator<Item = Candidate> + 'a {
    let free = move |a: Point, b: Point| obstacles.segment_is_free(a, b, radius);
    let (before, vertex, after) = (keys[i - 1], keys[i], keys[i + 1]);
    let drop = free(before, after).then(|| replace(keys, i, i, &[]));
    // Corners i and a neighbour become one, where the legs around them meet.
    let merges = [(i, i + 1), (i - 1, i)]
        .into_iter()
        .filter_map(move |(a, b)| {
            if a == 0 || b + 1 >= keys.len() {
                return None;
            }
            let meet = intersect(keys[a - 1], keys[a], keys[b + 1], keys[b])?;
            (free(keys[a - 1], meet) && free(meet, keys[b + 1]))
                .then(|| replace(keys, a, b, &[meet]))
        });
    let incoming = (vertex - before).normalize();
    let outgoing = (after - vertex).normalize();
    let steps = (SLIDE_MAX / SLIDE_STEP) as usize;
    let slides = (1..=steps).flat_map(move |k| {
        let t = SLIDE_STEP * k as f64;
        // Back along the outgoing line (the turn moves before the passage the outgoing
        // segment crosses), or on along the incoming one (after the passage it crosses).
        [vertex - outgoing * t, vertex + incoming * t]
            .into_iter()
            .filter(move |&moved| free(before, moved) && free(moved, after))
            .map(move |moved| replace(keys, i, i, &[moved]))
    });
    drop.into_iter().chain(merges).chain(slides)
}

/// Where the ray from `p0` through `p1` meets the ray from `q0` through `q1`, if ahead of
/// both.
fn intersect(p0: Point, p1: Point, q0: Point, q1: Point) -> Option<Point> {
    let (d, e) = (p1 - p0, q1 - q0);
    let denominator = d.perp(&e);
    if denominator.abs() < 1e-12 {
        return None;
    }
    let t = (q0 - p0).perp(&e) / denominator;
    let u = (q0 - p0).perp(&d) / denominator;
    (t >= 1.0 && u >= 1.0).then(|| p0 + d * t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::keypoints::key_points;
    use crate::smooth::smooth;
    use search::{Cell, Grid};

    /// A wall with a one-cell door, and a path that turns right after it: the greedy key
    /// point sits just past the door, where the curve would swing into the door frame.
    #[test]
    fn a_turn_at_a_door_moves_into_the_room() {
        let mut grid = Grid::new(24, 24).unwrap();
        for x in 0..24 {
            if x != 5 {
                grid.set_passable(Cell::new(x, 12), false);
            }
        }
        let obstacles = Obstacles::new(&grid);
        let path: Vec<Cell> = (11..=20)
            .rev()
            .map(|y| Cell::new(5, y))
            .chain((6..=20).map(|x| Cell::new(x, 11)))
            .collect();
        let limits = Limits {
            radius: 0.4,
            max_curvature: 1.0,
        };
        let keys = key_points(&path, &obstacles, &[0.9, 0.4], None);
        let plain = smooth(&keys, &obstacles, limits);
        assert!(!plain.valid, "the plain key points already fit: {keys:?}");
        let repaired = repair(keys.clone(), &obstacles, limits);
        let s = smooth(&repaired, &obstacles, limits);
        assert!(s.valid, "{keys:?} -> {repaired:?}: {:?}", s.corners);
        for pair in repaired.windows(2) {
            assert!(obstacles.segment_is_free(pair[0], pair[1], limits.radius));
        }
    }
}
