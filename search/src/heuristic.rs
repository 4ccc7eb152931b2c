//! Distance estimates to the target cell.
//!
//! Each heuristic is also a zero-sized type implementing [`Estimate`], so that the search loop
//! is compiled once per heuristic with the formula inlined instead of branching per node.

use crate::moves::{Connectivity, MoveRules};
use std::f64::consts::SQRT_2;

/// The heuristics the planner offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Heuristic {
    /// Exact distance on an empty 8-connected grid: tight and consistent. The default.
    #[default]
    Octile,
    /// Straight-line distance (the paper's eq. 1).
    Euclidean,
    /// `max(|dx|, |dy|)`: the paper's "larger value" heuristic.
    Chebyshev,
    /// `|dx| + |dy|`: the paper's classic one. Overestimates diagonal moves, so with
    /// 8-connected moves the path found may not be optimal.
    Manhattan,
    /// No estimate: Dijkstra's algorithm.
    Zero,
}

impl Heuristic {
    pub const ALL: [Heuristic; 5] = [
        Heuristic::Octile,
        Heuristic::Euclidean,
        Heuristic::Chebyshev,
        Heuristic::Manhattan,
        Heuristic::Zero,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Heuristic::Octile => "octile",
            Heuristic::Euclidean => "euclidean",
            Heuristic::Chebyshev => "chebyshev",
            Heuristic::Manhattan => "manhattan",
            Heuristic::Zero => "zero",
        }
    }

    /// The code carried in messages between processes: from 1, as the service's wire
    /// carries it (`twinstar_api::HeuristicChoice`, whose 0 is "the server's").
    pub fn code(self) -> u32 {
        self as u32 + 1
    }

    pub fn from_code(code: u32) -> Option<Heuristic> {
        Self::ALL.get(code.checked_sub(1)? as usize).copied()
    }

    /// The heuristic called `name` ([`Self::name`]).
    pub fn from_name(name: &str) -> Option<Heuristic> {
        Self::ALL.into_iter().find(|h| h.name() == name)
    }

    /// Never overestimates under these move rules, so A* returns optimal paths.
    /// The admissible heuristics here are also consistent.
    pub fn is_admissible(self, rules: MoveRules) -> bool {
        self != Heuristic::Manhattan || rules.connectivity == Connectivity::Four
    }

    /// The estimate for absolute coordinate differences `dx`, `dy`.
    pub fn estimate(self, dx: f64, dy: f64) -> f64 {
        match self {
            Heuristic::Octile => Octile::estimate(dx, dy),
            Heuristic::Euclidean => Euclidean::estimate(dx, dy),
            Heuristic::Chebyshev => Chebyshev::estimate(dx, dy),
            Heuristic::Manhattan => Manhattan::estimate(dx, dy),
            Heuristic::Zero => Zero::estimate(dx, dy),
        }
    }
}

impl std::fmt::Display for Heuristic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A heuristic formula, resolved at compile time.
pub trait Estimate {
    /// The estimate for absolute coordinate differences `dx`, `dy` (both >= 0).
    fn estimate(dx: f64, dy: f64) -> f64;
}

pub struct Octile;
pub struct Euclidean;
pub struct Chebyshev;
pub struct Manhattan;
pub struct Zero;

impl Estimate for Octile {
    #[inline(always)]
    fn estimate(dx: f64, dy: f64) -> f64 {
        dx.max(dy) + (SQRT_2 - 1.0) * dx.min(dy)
    }
}

impl Estimate for Euclidean {
    #[inline(always)]
    fn estimate(dx: f64, dy: f64) -> f64 {
        (dx * dx + dy * dy).sqrt()
    }
}

impl Estimate for Chebyshev {
    #[inline(always)]
    fn estimate(dx: f64, dy: f64) -> f64 {
        dx.max(dy)
    }
}

impl Estimate for Manhattan {
    #[inline(always)]
    fn estimate(dx: f64, dy: f64) -> f64 {
        dx + dy
    }
}

impl Estimate for Zero {
    #[inline(always)]
    fn estimate(_dx: f64, _dy: f64) -> f64 {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip() {
        for h in Heuristic::ALL {
            assert_eq!(Heuristic::from_code(h.code()), Some(h));
        }
        assert_eq!(Heuristic::from_code(0), None);
        assert_eq!(Heuristic::from_code(6), None);
    }

    #[test]
    fn formulas() {
        let (dx, dy) = (3.0, 4.0);
        assert!((Heuristic::Octile.estimate(dx, dy) - (4.0 + 3.0 * (SQRT_2 - 1.0))).abs() < 1e-12);
        assert_eq!(Heuristic::Euclidean.estimate(dx, dy), 5.0);
        assert_eq!(Heuristic::Chebyshev.estimate(dx, dy), 4.0);
        assert_eq!(Heuristic::Manhattan.estimate(dx, dy), 7.0);
        assert_eq!(Heuristic::Zero.estimate(dx, dy), 0.0);
    }

    #[test]
    fn manhattan_is_admissible_only_on_four_connected_grids() {
        let eight = MoveRules::default();
        let four = MoveRules {
            connectivity: Connectivity::Four,
            ..eight
        };
        assert!(!Heuristic::Manhattan.is_admissible(eight));
        assert!(Heuristic::Manhattan.is_admissible(four));
        for h in Heuristic::ALL
            .into_iter()
            .filter(|&h| h != Heuristic::Manhattan)
        {
            assert!(h.is_admissible(eight) && h.is_admissible(four), "{h}");
        }
    }
}
