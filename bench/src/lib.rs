//! Running a Moving AI scenario file through a planner and checking every answer.

use maps::movingai::{Scenario, ScenarioFile};
use planner::{AnsweredBy, GroupStats, PlanError, PlanOutcome, PlanRequest, Planner, Settings};
use search::{Cell, Engine, Heuristic};
use std::path::PathBuf;
use std::time::Instant;

pub mod costs;
mod judge;
pub mod pair_bound;
pub mod paper_table;
pub mod patch_times;
pub mod smooth;

pub use judge::{Optima, Verdict, judge};

/// How many mismatches a report lists in full.
pub const LISTED_MISMATCHES: usize = 10;

/// A scenario whose answer differs from the published optimum.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Mismatch {
    /// Line in the scenario file.
    pub line: usize,
    pub start: Cell,
    pub goal: Cell,
    pub expected: f64,
    /// `None` when the planner found no path.
    pub found: Option<f64>,
    /// What is wrong with the answer.
    pub problem: String,
}

/// Summary of a benchmark run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BenchReport {
    pub scen: PathBuf,
    pub mode: &'static str,
    /// The engine that ran.
    pub engine: Engine,
    pub heuristic: Heuristic,
    pub scenarios: usize,
    pub matched: usize,
    pub mismatched: usize,
    /// The first [`LISTED_MISMATCHES`] mismatches.
    pub mismatches: Vec<Mismatch>,
    /// Answers that are valid paths shorter than the published length (errata of the data,
    /// not failures of the planner).
    pub shorter_than_published: usize,
    pub shorter: Vec<Mismatch>,
    pub mean_ms: f64,
    pub median_ms: f64,
    pub p99_ms: f64,
    /// Sum of the query times.
    pub total_ms: f64,
    /// Time from the first query handed out to the last answer (less than `total_ms` when
    /// several queries run at once).
    pub wall_ms: f64,
    pub queries_per_s: f64,
    pub expansions: u64,
    /// Expansions per second of query time.
    pub expansions_per_s: f64,
    /// The path furthest above its published optimum (only the non-optimal `paper` rule
    /// and inadmissible heuristics produce any beyond the rounding of the published values).
    pub worst_excess: Excess,
    /// How the process group shared the work (group mode only).
    pub group: Option<GroupSummary>,
    /// Pairs the group replaced after a worker crash, over the planner's life (their
    /// queries were run again).
    pub worker_restarts: u64,
}

/// The process group's share of the work over a run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GroupSummary {
    /// Queries the coordinator answered itself (within its inline budget); the counts
    /// below are over the others, which a pair answered.
    pub answered_by_coordinator: u64,
    /// Of the queries a pair answered, those it answered with A* (with jump point search
    /// asked for: those the router found faster with A* on both sides).
    pub answered_by_astar_pairs: u64,
    /// Of the queries a pair answered, those whose jump point searches met between jump
    /// points.
    pub answered_by_meeting_pairs: u64,
    pub expansions_fwd: u64,
    pub expansions_bwd: u64,
    pub messages_per_query: f64,
    pub batches_per_query: f64,
    pub reports_per_query: f64,
    pub nodes_streamed_per_query: f64,
    /// Share of the workers' busy time spent sending and receiving.
    pub messaging_share: f64,
}

/// Why a benchmark could not run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error("{}:{line}: scenario is for a {scen_width}x{scen_height} map, the map is {map_width}x{map_height}", scen.display())]
    MapSize {
        scen: PathBuf,
        line: usize,
        scen_width: u32,
        scen_height: u32,
        map_width: u32,
        map_height: u32,
    },
    #[error("{}", scen.display())]
    Planner {
        scen: PathBuf,
        #[source]
        source: PlanError,
    },
    #[error("{}:{line}", scen.display())]
    Query {
        scen: PathBuf,
        line: usize,
        #[source]
        source: PlanError,
    },
}

/// `limit` scenarios spread evenly over the file (every k-th row), or all of them. Scenario
/// files are sorted by path length, so a short run still covers short and long paths.
pub fn select(file: &ScenarioFile, limit: Option<usize>) -> Vec<&Scenario> {
    let all = &file.scenarios;
    match limit {
        Some(n) if n < all.len() => (0..n).map(|i| &all[i * all.len() / n]).collect(),
        _ => all.iter().collect(),
    }
}

/// The queries of `scenarios`.
fn requests<'a>(
    scenarios: impl Iterator<Item = &'a Scenario>,
    settings: Settings,
) -> Vec<PlanRequest> {
    scenarios
        .map(|scenario| settings.request(scenario.start, scenario.goal))
        .collect()
}

/// Runs `scenarios` through `planner`, calling `progress` after each one.
pub fn run(
    planner: &mut dyn Planner,
    file: &ScenarioFile,
    scenarios: &[&Scenario],
    settings: Settings,
    optima: Optima,
    progress: &mut dyn FnMut(),
) -> Result<BenchReport, BenchError> {
    let mut tally = Tally {
        optima,
        ..Tally::default()
    };
    tally.run(planner, file, scenarios, settings, progress)?;
    Ok(tally.report(file, &*planner, settings))
}

/// One planner and how it is asked, in a comparison.
pub struct Contender<'a> {
    pub planner: &'a mut dyn Planner,
    pub settings: Settings,
}

/// Runs the same scenarios through every contender, taking turns in chunks of `chunk`
/// scenarios so that all see the same machine load, and reports each, in order. `progress`
/// is called once a scenario has been through all of them.
pub fn compare(
    contenders: &mut [Contender<'_>],
    file: &ScenarioFile,
    scenarios: &[&Scenario],
    chunk: usize,
    optima: Optima,
    progress: &mut dyn FnMut(),
) -> Result<Vec<BenchReport>, BenchError> {
    let tally = || Tally {
        optima,
        ..Tally::default()
    };
    let mut tallies: Vec<Tally> = contenders.iter().map(|_| tally()).collect();
    for part in scenarios.chunks(chunk.max(1)) {
        for (contender, tally) in contenders.iter_mut().zip(&mut tallies) {
            tally.run(
                contender.planner,
                file,
                part,
                contender.settings,
                &mut || {},
            )?;
        }
        part.iter().for_each(|_| progress());
    }
    Ok(contenders
        .iter()
        .zip(tallies)
        .map(|(contender, tally)| tally.report(file, &*contender.planner, contender.settings))
        .collect())
}

/// What one planner's answers add up to, over one or more runs.
#[derive(Debug, Default)]
struct Tally {
    optima: Optima,
    scenarios: usize,
    times_ms: Vec<f64>,
    wall_ms: f64,
    expansions: u64,
    mismatches: Vec<Mismatch>,
    shorter: Vec<Mismatch>,
    excess: Excess,
    group: GroupTotals,
}

/// The largest amount by which a found path is longer than the published optimum.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Excess {
    /// In cells.
    pub cost: f64,
    /// As a fraction of the optimum.
    pub ratio: f64,
    /// The scenario's line (0 when no path was longer).
    pub line: usize,
}

impl Tally {
    fn run(
        &mut self,
        planner: &mut dyn Planner,
        file: &ScenarioFile,
        scenarios: &[&Scenario],
        settings: Settings,
        progress: &mut dyn FnMut(),
    ) -> Result<(), BenchError> {
        let (map_width, map_height) = (planner.grid().width(), planner.grid().height());
        if let Some(scenario) = scenarios
            .iter()
            .find(|s| (s.width, s.height) != (map_width, map_height))
        {
            return Err(BenchError::MapSize {
                scen: file.path.clone(),
                line: scenario.line,
                scen_width: scenario.width,
                scen_height: scenario.height,
                map_width,
                map_height,
            });
        }
        let requests = requests(scenarios.iter().copied(), settings);
        let mut outcomes: Vec<Option<Result<PlanOutcome, PlanError>>> =
            (0..requests.len()).map(|_| None).collect();
        let wall = Instant::now();
        planner
            .plan_all(&requests, &mut |index, outcome| {
                outcomes[index] = Some(outcome);
                progress();
            })
            .map_err(|source| BenchError::Planner {
                scen: file.path.clone(),
                source,
            })?;
        self.wall_ms += wall.elapsed().as_secs_f64() * 1e3;
        self.scenarios += scenarios.len();
        for (scenario, outcome) in scenarios.iter().zip(outcomes) {
            let outcome = outcome
                .expect("the planner answers every request")
                .map_err(|source| BenchError::Query {
                    scen: file.path.clone(),
                    line: scenario.line,
                    source,
                })?;
            self.times_ms.push(outcome.elapsed.as_secs_f64() * 1e3);
            self.expansions += outcome.expansions;
            match (&outcome.group, outcome.answered_by) {
                (Some(stats), _) => self.group.add(stats, outcome.engine),
                (None, AnsweredBy::Coordinator) => self.group.inline += 1,
                (None, _) => {}
            }
            if let Some(path) = &outcome.path {
                let over = self.optima.scaled(path.cost) - scenario.optimal_length;
                if over > self.excess.cost {
                    self.excess = Excess {
                        cost: over,
                        ratio: over / scenario.optimal_length.max(f64::MIN_POSITIVE),
                        line: scenario.line,
                    };
                }
            }
            let verdict = judge(
                planner.grid(),
                planner.rules(),
                file,
                scenario,
                outcome.path.as_ref(),
                self.optima,
            );
            let entry = |problem: String| Mismatch {
                line: scenario.line,
                start: scenario.start,
                goal: scenario.goal,
                expected: scenario.optimal_length,
                found: outcome.path.as_ref().map(|p| p.cost),
                problem,
            };
            match verdict {
                Verdict::Matched => {}
                Verdict::ShorterThanPublished => self.shorter.push(entry(
                    "valid path shorter than the published optimum".to_string(),
                )),
                Verdict::Mismatch(problem) => self.mismatches.push(entry(problem)),
            }
        }
        Ok(())
    }

    fn report(self, file: &ScenarioFile, planner: &dyn Planner, settings: Settings) -> BenchReport {
        let engine = settings.engine_on(planner);
        let mut report = self.summary(file, planner.mode(), engine, settings.heuristic);
        report.worker_restarts = planner.restarts();
        report
    }

    fn summary(
        mut self,
        file: &ScenarioFile,
        mode: &'static str,
        engine: Engine,
        heuristic: Heuristic,
    ) -> BenchReport {
        // Folded from +0: `sum` of no times is -0, which prints as `-0.00`.
        let total_ms = self.times_ms.iter().fold(0.0, |a, b| a + b);
        let mismatched = self.mismatches.len();
        let shorter_than_published = self.shorter.len();
        self.mismatches.truncate(LISTED_MISMATCHES);
        self.shorter.truncate(LISTED_MISMATCHES);
        self.times_ms.sort_by(f64::total_cmp);
        let times = &self.times_ms;
        BenchReport {
            scen: file.path.clone(),
            mode,
            engine,
            heuristic,
            scenarios: self.scenarios,
            matched: self.scenarios - mismatched - shorter_than_published,
            mismatched,
            mismatches: self.mismatches,
            shorter_than_published,
            shorter: self.shorter,
            mean_ms: if times.is_empty() {
                0.0
            } else {
                total_ms / times.len() as f64
            },
            median_ms: percentile(times, 0.5),
            p99_ms: percentile(times, 0.99),
            total_ms,
            wall_ms: self.wall_ms,
            queries_per_s: per_second(self.scenarios as f64, self.wall_ms),
            expansions: self.expansions,
            expansions_per_s: per_second(self.expansions as f64, total_ms),
            worst_excess: self.excess,
            group: self.group.summary(),
            worker_restarts: 0,
        }
    }
}

fn per_second(count: f64, ms: f64) -> f64 {
    if ms > 0.0 { count / (ms / 1e3) } else { 0.0 }
}

/// Sums of [`GroupStats`] over a run.
#[derive(Debug, Default)]
struct GroupTotals {
    /// Queries answered by a pair.
    queries: u64,
    sum: GroupStats,
    /// Queries the coordinator answered.
    inline: u64,
    /// Queries a pair answered with A* (counted in `queries`).
    astar: u64,
    /// Queries a pair answered meeting between jump points (counted in `queries`).
    meeting: u64,
}

impl GroupTotals {
    fn add(&mut self, stats: &GroupStats, engine: Engine) {
        self.queries += 1;
        self.astar += u64::from(engine == Engine::Astar);
        self.meeting += u64::from(stats.met_at_cells);
        let sum = &mut self.sum;
        sum.expansions_fwd += stats.expansions_fwd;
        sum.expansions_bwd += stats.expansions_bwd;
        sum.batches += stats.batches;
        sum.nodes_streamed += stats.nodes_streamed;
        sum.reports += stats.reports;
        sum.messages += stats.messages;
        sum.messaging_ns += stats.messaging_ns;
        sum.search_ns += stats.search_ns;
    }

    fn summary(&self) -> Option<GroupSummary> {
        (self.queries + self.inline > 0).then(|| {
            let q = self.queries.max(1) as f64;
            let s = &self.sum;
            let busy = (s.messaging_ns + s.search_ns) as f64;
            GroupSummary {
                answered_by_coordinator: self.inline,
                answered_by_astar_pairs: self.astar,
                answered_by_meeting_pairs: self.meeting,
                expansions_fwd: s.expansions_fwd,
                expansions_bwd: s.expansions_bwd,
                messages_per_query: s.messages as f64 / q,
                batches_per_query: s.batches as f64 / q,
                reports_per_query: s.reports as f64 / q,
                nodes_streamed_per_query: s.nodes_streamed as f64 / q,
                messaging_share: if busy > 0.0 {
                    s.messaging_ns as f64 / busy
                } else {
                    0.0
                },
            }
        })
    }
}

/// Nearest-rank percentile of sorted values (0 for none): the one convention of every figure
/// twinstar reports (medians, p99, quantiles).
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let rank = (q * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

#[cfg(test)]
mod tests;
