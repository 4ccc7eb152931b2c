//! Long searches taking turns. A server answers one query at a time in its thread; a
//! search that takes long would hold every query behind it. So a search that has not
//! finished when another query waits is set aside ([`InProcessPlanner::park`]) with its
//! state, and goes on later a turn at a time ([`InProcessPlanner::take_turn`]): a short
//! query behind a long one waits for a turn, not for the whole search, and long ones share
//! the time. Each search set aside keeps its own state (up to 40 bytes a cell of the map for
//! weighted jump point search, touched as it searches), so a server sets a bound on how many
//! it keeps at once.

use crate::in_process::Scratch;
use crate::{InProcessPlanner, PlanError, PlanOutcome, PlanRequest};
use std::time::Instant;

/// A search set aside between two turns, with its query.
#[derive(Debug)]
pub struct Parked {
    pub request: PlanRequest,
    /// When the query was taken up: its time and its deadline count from here.
    pub taken: Instant,
    scratch: Scratch,
}

impl InProcessPlanner {
    /// Sets aside the search for `request` that [`Self::plan_within`] gave up on (no other
    /// query since), taken up at `taken`, to be gone on with by [`Self::take_turn`].
    pub fn park(&mut self, request: PlanRequest, taken: Instant) -> Parked {
        let mut scratch = self.spares.pop().unwrap_or_default();
        std::mem::swap(&mut self.scratch, &mut scratch);
        Parked {
            request,
            taken,
            scratch,
        }
    }

    /// Goes on with `parked` for at most `limit` expansions: its answer when it finished
    /// (its time counted from when it was taken up), `None` when it has more to do, and
    /// [`PlanError::OutOfTime`] once its deadline has passed.
    pub fn take_turn(
        &mut self,
        parked: &mut Parked,
        limit: u64,
    ) -> Result<Option<PlanOutcome>, PlanError> {
        std::mem::swap(&mut self.scratch, &mut parked.scratch);
        let turn = self.search_within(parked.request, limit, false);
        std::mem::swap(&mut self.scratch, &mut parked.scratch);
        let request = parked.request;
        match turn? {
            Some(outcome) => Ok(Some(PlanOutcome {
                elapsed: parked.taken.elapsed(),
                ..outcome
            })),
            None if request
                .deadline(parked.taken)
                .is_some_and(|at| Instant::now() >= at) =>
            {
                let limit = request.time_limit.unwrap_or_default();
                Err(PlanError::OutOfTime { limit })
            }
            None => Ok(None),
        }
    }

    /// Takes back the state of a search set aside that has ended, for the next one.
    pub fn unpark(&mut self, parked: Parked) {
        self.spares.push(parked.scratch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Planner;
    use crate::in_process::tests::octile;
    use search::random::random_grid;
    use search::{Cell, Engine, MoveRules};

    /// Searches set aside and taken turn about, with short queries between their turns,
    /// each give the answer of a search that ran through alone, with every engine.
    #[test]
    fn searches_taking_turns_give_their_own_answers() {
        let mut grid = random_grid(120, 90, 0.3, 9).unwrap();
        let corners = [(0, 0), (119, 89), (119, 0), (0, 89), (60, 45), (61, 45)];
        for (x, y) in corners {
            grid.set_passable(Cell::new(x, y), true);
        }
        let cell = |k: usize| Cell::new(corners[k].0, corners[k].1);
        let mut planner = InProcessPlanner::new(grid, MoveRules::default());
        for engine in Engine::ALL {
            planner.prepare(engine);
            let request = |start, goal| octile(engine, None).request(start, goal);
            let long = [request(cell(0), cell(1)), request(cell(2), cell(3))];
            let short = request(cell(4), cell(5));
            let alone: Vec<_> = long.iter().map(|&r| planner.plan(r).unwrap()).collect();
            let alone_short = planner.plan(short).unwrap();
            let mut parked: Vec<Parked> = long
                .iter()
                .map(|&r| {
                    assert_eq!(planner.plan_within(r, 2).unwrap(), None, "{engine}");
                    planner.park(r, Instant::now())
                })
                .collect();
            let mut answers = [None, None];
            while answers.iter().any(Option::is_none) {
                for (k, parked) in parked.iter_mut().enumerate() {
                    if answers[k].is_none() {
                        answers[k] = planner.take_turn(parked, 3).unwrap();
                    }
                }
                assert_eq!(planner.plan(short).unwrap().path, alone_short.path);
            }
            for (k, answer) in answers.into_iter().enumerate() {
                let answer = answer.unwrap();
                assert_eq!(answer.path, alone[k].path, "{engine}");
                assert_eq!(answer.expansions, alone[k].expansions, "{engine}");
            }
            parked.into_iter().for_each(|p| planner.unpark(p));
        }
    }

    /// A search set aside fails at its first turn after its deadline.
    #[test]
    fn a_search_set_aside_keeps_to_its_deadline() {
        let mut grid = random_grid(200, 200, 0.3, 4).unwrap();
        grid.set_passable(Cell::new(0, 0), true);
        grid.set_passable(Cell::new(199, 199), true);
        let mut planner = InProcessPlanner::new(grid, MoveRules::default());
        let zero = Some(std::time::Duration::ZERO);
        let request = octile(Engine::Astar, zero).request(Cell::new(0, 0), Cell::new(199, 199));
        assert_eq!(planner.plan_within(request, 2).unwrap(), None);
        let mut parked = planner.park(request, Instant::now());
        match planner.take_turn(&mut parked, 2) {
            Err(PlanError::OutOfTime { .. }) => {}
            other => panic!("{other:?}"),
        }
    }
}
