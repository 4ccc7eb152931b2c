//! The goals of one action as ROS 2's action protocol keeps them, without I/O: goals are
//! accepted in order and planned one at a time, as nav2's planner server does; a result
//! asked for before its goal ends is answered when it does; a cancel ends a goal that has not
//! started, turns the one being planned to canceling (it ends canceled when its planner has
//! given up), and one that has ended is reported terminated. Ended goals keep their results for
//! the last [`RESULTS_KEPT`] goals.

use std::collections::{BTreeMap, VecDeque};

/// Ended goals whose results are kept for clients that ask late.
pub const RESULTS_KEPT: usize = 64;

/// action_msgs/GoalStatus's values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(i8)]
pub enum Status {
    Unknown = 0,
    Accepted = 1,
    Executing = 2,
    Canceling = 3,
    Succeeded = 4,
    Canceled = 5,
    Aborted = 6,
}

/// action_msgs/CancelGoal's return codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CancelCode {
    None,
    UnknownGoal,
    Terminated,
}

#[derive(Debug)]
struct Entry<G, R> {
    status: Status,
    /// Until it is planned.
    goal: Option<G>,
    result: Option<R>,
}

/// The goals of one action, by goal id `Id`; `Req` names a client's request for a result.
#[derive(Debug)]
pub struct Goals<Id, Req, G, R> {
    goals: BTreeMap<Id, Entry<G, R>>,
    queue: VecDeque<Id>,
    ended: VecDeque<Id>,
    waiting: Vec<(Req, Id)>,
    /// Counts the changes of any goal's status, so that a status topic is published only
    /// when one changed.
    revision: u64,
}

impl<Id: Ord + Copy, Req, G, R: Clone + Default> Default for Goals<Id, Req, G, R> {
    fn default() -> Self {
        Self {
            goals: BTreeMap::new(),
            queue: VecDeque::new(),
            ended: VecDeque::new(),
            waiting: Vec::new(),
            revision: 0,
        }
    }
}

impl<Id: Ord + Copy, Req, G, R: Clone + Default> Goals<Id, Req, G, R> {
    /// Takes a new goal; a goal id already known is refused (`false`).
    pub fn accept(&mut self, id: Id, goal: G) -> bool {
        if self.goals.contains_key(&id) {
            return false;
        }
        let entry = Entry {
            status: Status::Accepted,
            goal: Some(goal),
            result: None,
        };
        self.goals.insert(id, entry);
        self.queue.push_back(id);
        self.revision += 1;
        true
    }

    /// The next goal to plan, now executing.
    pub fn start_next(&mut self) -> Option<(Id, G)> {
        while let Some(id) = self.queue.pop_front() {
            let entry = self.goals.get_mut(&id).expect("a queued goal is known");
            if let Some(goal) = entry.goal.take() {
                entry.status = Status::Executing;
                self.revision += 1;
                return Some((id, goal));
            }
        }
        None
    }

    /// Ends the executing goal `id` as `status` (succeeded or aborted) with `result`; a goal
    /// canceled while it was planned ends canceled.
    pub fn finish(&mut self, id: Id, status: Status, result: R) {
        if let Some(entry) = self.goals.get_mut(&id) {
            entry.status = match entry.status {
                Status::Canceling => Status::Canceled,
                _ => status,
            };
            entry.result = Some(result);
            self.ended(id);
        }
    }

    fn ended(&mut self, id: Id) {
        self.revision += 1;
        self.ended.push_back(id);
        while self.ended.len() > RESULTS_KEPT {
            let old = self.ended.pop_front().expect("more than kept");
            self.goals.remove(&old);
        }
    }

    /// Whether goal `id` is being planned and was canceled: its planner should give up.
    pub fn is_canceling(&self, id: Id) -> bool {
        self.goals
            .get(&id)
            .is_some_and(|e| e.status == Status::Canceling)
    }

    /// Cancels goal `id`, or every goal when `id` is `None` (ROS's zero goal id); returns
    /// the code and the goals canceled or now canceling.
    pub fn cancel(&mut self, id: Option<Id>) -> (CancelCode, Vec<Id>) {
        let ids: Vec<Id> = match id {
            Some(id) if !self.goals.contains_key(&id) => return (CancelCode::UnknownGoal, vec![]),
            Some(id) => vec![id],
            None => self.goals.keys().copied().collect(),
        };
        let (mut canceled, mut canceling) = (Vec::new(), Vec::new());
        for id in ids {
            let entry = self.goals.get_mut(&id).expect("known");
            match entry.status {
                Status::Accepted => {
                    entry.status = Status::Canceled;
                    entry.goal = None;
                    entry.result = Some(R::default());
                    canceled.push(id);
                }
                Status::Executing | Status::Canceling => {
                    if entry.status == Status::Executing {
                        entry.status = Status::Canceling;
                        self.revision += 1;
                    }
                    canceling.push(id);
                }
                _ => {}
            }
        }
        for &id in &canceled {
            self.ended(id);
        }
        canceled.extend(canceling);
        match (canceled.is_empty(), id) {
            (false, _) | (true, None) => (CancelCode::None, canceled),
            (true, Some(_)) => (CancelCode::Terminated, canceled),
        }
    }

    /// A client asks for goal `id`'s result with request `request`.
    pub fn ask(&mut self, request: Req, id: Id) {
        self.waiting.push((request, id));
    }

    /// The result requests that can be answered now: the goal's final status and result (an
    /// unknown goal's is `Unknown` and an empty result, as ROS answers it).
    pub fn answers(&mut self) -> Vec<(Req, Status, R)> {
        let mut answers = Vec::new();
        let mut still = Vec::new();
        for (request, id) in self.waiting.drain(..) {
            match self.goals.get(&id) {
                None => answers.push((request, Status::Unknown, R::default())),
                Some(Entry {
                    status,
                    result: Some(result),
                    ..
                }) => answers.push((request, *status, result.clone())),
                Some(_) => still.push((request, id)),
            }
        }
        self.waiting = still;
        answers
    }

    /// Changes whenever a goal's status does (and only then).
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Every known goal's status, for the status topic.
    pub fn statuses(&self) -> Vec<(Id, Status)> {
        self.goals.iter().map(|(&id, e)| (id, e.status)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type Table = Goals<u32, &'static str, &'static str, String>;

    #[test]
    fn goals_run_in_order_and_results_wait_for_them() {
        let mut goals = Table::default();
        assert!(goals.accept(1, "a") && goals.accept(2, "b"));
        assert!(!goals.accept(1, "again"), "a goal id is taken once");
        goals.ask("early", 2);
        let asked = goals.revision();
        assert!(goals.answers().is_empty(), "goal 2 has not ended");
        assert_eq!(goals.revision(), asked, "asking changes no status");
        assert_eq!(goals.start_next(), Some((1, "a")));
        goals.finish(1, Status::Succeeded, "path a".into());
        assert_eq!(goals.start_next(), Some((2, "b")));
        assert_eq!(
            goals.statuses(),
            [(1, Status::Succeeded), (2, Status::Executing)]
        );
        goals.finish(2, Status::Aborted, "no path".into());
        goals.ask("late", 1);
        goals.ask("unknown", 9);
        let answers = goals.answers();
        assert_eq!(
            answers,
            [
                ("early", Status::Aborted, "no path".to_string()),
                ("late", Status::Succeeded, "path a".into()),
                ("unknown", Status::Unknown, String::new()),
            ]
        );
        assert_eq!(goals.start_next(), None);
    }

    #[test]
    fn a_cancel_ends_a_waiting_goal_and_reports_an_ended_one() {
        let mut goals = Table::default();
        goals.accept(1, "a");
        goals.accept(2, "b");
        goals.accept(3, "c");
        assert_eq!(goals.start_next(), Some((1, "a")));
        goals.finish(1, Status::Succeeded, "path".into());
        assert_eq!(goals.cancel(Some(2)), (CancelCode::None, vec![2]));
        assert_eq!(goals.cancel(Some(1)), (CancelCode::Terminated, vec![]));
        assert_eq!(goals.cancel(Some(7)), (CancelCode::UnknownGoal, vec![]));
        assert_eq!(
            goals.start_next(),
            Some((3, "c")),
            "the canceled goal is skipped"
        );
        goals.accept(4, "d");
        assert_eq!(goals.cancel(None), (CancelCode::None, vec![4, 3]));
        goals.ask("r", 2);
        assert_eq!(goals.answers(), [("r", Status::Canceled, String::new())]);
        // Goal 3 was being planned: canceling until its planner gives up, then canceled with
        // what the planner said.
        assert!(goals.is_canceling(3) && !goals.is_canceling(4));
        goals.ask("c", 3);
        assert!(goals.answers().is_empty());
        let seen = goals.revision();
        assert_eq!(
            goals.cancel(Some(3)),
            (CancelCode::None, vec![3]),
            "asked again"
        );
        assert_eq!(goals.revision(), seen, "no status changed");
        goals.finish(3, Status::Aborted, "canceled".into());
        assert_eq!(
            goals.answers(),
            [("c", Status::Canceled, "canceled".into())]
        );
    }

    #[test]
    fn only_the_latest_results_are_kept() {
        let mut goals = Table::default();
        for id in 0..(RESULTS_KEPT as u32 + 5) {
            goals.accept(id, "g");
            let (next, _) = goals.start_next().unwrap();
            goals.finish(next, Status::Succeeded, id.to_string());
        }
        goals.ask("old", 0);
        goals.ask("new", RESULTS_KEPT as u32 + 4);
        let answers = goals.answers();
        assert_eq!(answers[0].1, Status::Unknown);
        assert_eq!(answers[1].2, (RESULTS_KEPT + 4).to_string());
        assert_eq!(goals.statuses().len(), RESULTS_KEPT);
    }
}
