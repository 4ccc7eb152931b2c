//! The node's planner in a thread of its own, so that the node goes on taking goals, cancels
//! and result requests while a goal is planned. Work is done in the order it is sent: a map
//! or an update sent before a goal is the version that goal is planned on. A cancel raises
//! the planner's [`Cancel`] (its search gives up within some hundred expansions, a pair's
//! try at the group's next wake-up); the node lowers it before it sends the next goal.

use crate::params::NodeParams;
use crate::planning::{MakePlanner, MapError, Planned, Planning, Refusal};
use crossbeam_channel::{Receiver, Sender};
use nav2_bridge::{MapTopic, Planar, TfTree};
use planner::{Cancel, Settings};
use ros_msgs::jazzy::error_code;
use ros_msgs::{Header, OccupancyGrid, OccupancyGridUpdate, Pose, PoseStamped, Time};
use std::thread::JoinHandle;

/// A goal of either action: poses to reach in turn, and where from (`None`: the robot's
/// pose in TF).
#[derive(Debug, Clone)]
pub struct Request {
    pub goals: Vec<PoseStamped>,
    pub start: Option<PoseStamped>,
    pub planner_id: String,
}

/// What the thread is asked to do, in order.
enum Work<T> {
    Map(OccupancyGrid, MapTopic),
    Update(OccupancyGridUpdate),
    /// Plan `request` with the transforms of `tree` as they were when it was sent.
    Plan {
        ticket: T,
        request: Request,
        tree: TfTree,
        stamp: Time,
    },
}

/// What the thread did.
#[derive(Debug)]
pub enum Done<T> {
    /// A whole map (`whole`) or an update was taken as map version `Ok(version)`.
    Map {
        whole: bool,
        taken: Result<u64, MapError>,
    },
    /// The goal of `ticket` was planned (or refused); `header` is its path's, in the map's
    /// frame.
    Planned {
        ticket: T,
        planned: Result<Planned, Refusal>,
        header: Header,
    },
}

/// The thread and its two channels; `T` names a goal.
pub struct PlanningThread<T> {
    work: Option<Sender<Work<T>>>,
    done: Receiver<Done<T>>,
    cancel: Cancel,
    thread: Option<JoinHandle<()>>,
}

impl<T: Send + 'static> PlanningThread<T> {
    /// Starts the thread: it plans with the planners `make` builds for each new map (in
    /// the thread, which then owns them), placing goals with TF in `robot_frame`'s map.
    pub fn start(
        params: NodeParams,
        settings: Settings,
        make: MakePlanner,
        robot_frame: String,
    ) -> Self {
        let (work, jobs) = crossbeam_channel::unbounded::<Work<T>>();
        let (report, done) = crossbeam_channel::unbounded();
        let cancel = Cancel::default();
        let watched = cancel.clone();
        let thread = std::thread::spawn(move || {
            let mut planning = Planning::new(params, settings, make, watched);
            for job in jobs {
                let done = match job {
                    Work::Map(message, topic) => Done::Map {
                        whole: true,
                        taken: planning.take_map(&message, topic),
                    },
                    Work::Update(update) => Done::Map {
                        whole: false,
                        taken: planning.take_update(&update),
                    },
                    Work::Plan {
                        ticket,
                        request,
                        tree,
                        stamp,
                    } => Done::Planned {
                        ticket,
                        planned: plan(&mut planning, &tree, &robot_frame, &request, stamp),
                        header: Header {
                            stamp,
                            frame_id: planning.frame_id().into(),
                        },
                    },
                };
                if report.send(done).is_err() {
                    break; // the node has gone
                }
            }
        });
        Self {
            work: Some(work),
            done,
            cancel,
            thread: Some(thread),
        }
    }

    fn send(&self, work: Work<T>) {
        let work_channel = self.work.as_ref().expect("open until dropped");
        // The thread ends only when this side closes, or when it panicked: then its join
        // in `drop` says so.
        let _ = work_channel.send(work);
    }

    /// A whole map from `topic`: the next version.
    pub fn take_map(&self, message: OccupancyGrid, topic: MapTopic) {
        self.send(Work::Map(message, topic));
    }

    /// An update of the map: the next version.
    pub fn take_update(&self, update: OccupancyGridUpdate) {
        self.send(Work::Update(update));
    }

    /// Plans `request` (goal `ticket`) after the work sent before it, with the cancel
    /// lowered.
    pub fn plan(&self, ticket: T, request: Request, tree: TfTree, stamp: Time) {
        self.cancel.lower();
        self.send(Work::Plan {
            ticket,
            request,
            tree,
            stamp,
        });
    }

    /// Makes the goal being planned give up soon.
    pub fn cancel(&self) {
        self.cancel.raise();
    }

    /// What the thread has done since the last call.
    pub fn done(&self) -> Vec<Done<T>> {
        self.done.try_iter().collect()
    }
}

impl<T> Drop for PlanningThread<T> {
    /// Gives up the goal being planned, closes the work channel and waits for the thread:
    /// its planner (a process group) shuts down with it.
    fn drop(&mut self) {
        self.cancel.raise();
        self.work = None;
        if let Some(thread) = self.thread.take()
            && thread.join().is_err()
        {
            tracing::error!("the planning thread panicked");
        }
    }
}

/// Plans `request`: its planner id and goals checked, its poses placed in the map's frame
/// with `tree` (the start from the robot's pose, `robot_frame`, when it gives none).
fn plan(
    planning: &mut Planning,
    tree: &TfTree,
    robot_frame: &str,
    request: &Request,
    stamp: Time,
) -> Result<Planned, Refusal> {
    let id = &request.planner_id;
    let ours = &planning.params().planner_id;
    if !id.is_empty() && id != ours {
        return Err(Refusal::new(
            error_code::INVALID_PLANNER,
            format!("planner `{id}` is not served here: `{ours}` is"),
        ));
    }
    if request.goals.is_empty() {
        // Before the start is looked up in TF: no goal is the first thing wrong.
        return Err(Refusal::new(
            error_code::NO_VIAPOINTS_GIVEN,
            "no goal given",
        ));
    }
    let map_frame = planning.frame_id();
    let in_map = |pose: &PoseStamped| -> Result<Pose, Refusal> {
        let frame = pose.header.frame_id.as_str();
        if frame.is_empty() || frame.trim_start_matches('/') == map_frame {
            return Ok(pose.pose);
        }
        let frame_pose = tree
            .pose_in(map_frame, frame)
            .map_err(|e| Refusal::new(error_code::TF_ERROR, e.to_string()))?;
        let mut placed = frame_pose.then(Planar::of_pose(&pose.pose)).pose();
        placed.position.z = pose.pose.position.z;
        Ok(placed)
    };
    let start = match &request.start {
        Some(start) => in_map(start)?,
        None => {
            let robot = tree.pose_in(map_frame, robot_frame).map_err(|e| {
                Refusal::new(error_code::TF_ERROR, format!("the robot's pose: {e}"))
            })?;
            robot.pose()
        }
    };
    let goals: Vec<Pose> = request.goals.iter().map(in_map).collect::<Result<_, _>>()?;
    planning.plan(&start, &goals, stamp)
}
