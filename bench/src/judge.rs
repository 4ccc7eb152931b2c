//! Judging one answer against a scenario file's published optimum: the path checked move by
//! move against the map, then its length (or, on a weighted map, its cost) against the
//! printed optimum.

use maps::movingai::{Scenario, ScenarioFile};
use search::moves::check_path;
use search::{Grid, MoveRules, Path};

/// How one answer compares with the published optimum.
pub enum Verdict {
    Matched,
    /// A valid path, checked move by move against the map, that is shorter than the published
    /// length: proof that the published length is not the optimum on this map.
    ShorterThanPublished,
    Mismatch(String),
}

/// How answers are held against a scenario file's optima.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub enum Optima {
    /// Uniform moves: a path's length, told by its move counts ([`ScenarioFile::matches`]).
    #[default]
    Lengths,
    /// Weighted moves: a path's cost times `scale` (a weighted map's lowest cost, to which
    /// its factors are relative: [`maps::movingai::weighted`]), in the file's units.
    Costs { scale: f64 },
}

impl Optima {
    /// A path's cost in the optima's units.
    pub(crate) fn scaled(self, cost: f64) -> f64 {
        match self {
            Optima::Lengths => cost,
            Optima::Costs { scale } => cost * scale,
        }
    }
}

/// Checks the path move by move against the map `grid` under `rules`, then its cost
/// against the published one.
pub fn judge(
    grid: &Grid,
    rules: MoveRules,
    file: &ScenarioFile,
    scenario: &Scenario,
    path: Option<&Path>,
    optima: Optima,
) -> Verdict {
    let Some(path) = path else {
        return Verdict::Mismatch("no path found".to_string());
    };
    if path.cells.first() != Some(&scenario.start) || path.cells.last() != Some(&scenario.goal) {
        return Verdict::Mismatch("path does not join start and goal".to_string());
    }
    if let Err(e) = check_path(grid, rules, &path.cells) {
        return Verdict::Mismatch(format!("invalid path: {e}"));
    }
    let matched = match optima {
        Optima::Lengths => {
            let (straight, diagonal) = path.move_counts();
            file.matches(scenario, straight, diagonal)
        }
        Optima::Costs { .. } => file.matches_cost(scenario, optima.scaled(path.cost)),
    };
    if matched {
        Verdict::Matched
    } else if optima.scaled(path.cost) < scenario.optimal_length {
        Verdict::ShorterThanPublished
    } else {
        Verdict::Mismatch("cost differs from the published optimum".to_string())
    }
}
