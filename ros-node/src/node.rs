//! The node's I/O: a thin loop around [`Goals`] and the [`PlanningThread`]. Each turn it
//! hands what the map topics brought to the planning thread (a map or update is a new
//! version before any goal that comes after it is planned), takes `/tf`, then the actions'
//! goals, cancels and result requests; when no goal is being planned, the next one is sent to
//! the thread with the transforms known then. A planned goal's path is published on `/plan`
//! and its result sent to the clients that asked. A cancel of the goal being planned makes
//! its planner give up. The loop sleeps a little only when a turn found nothing.

use crate::goals::{CancelCode, Goals, Status};
use crate::params::NodeParams;
use crate::planning::{MakePlanner, result};
use crate::planning_thread::{Done, PlanningThread, Request};
use crate::transport::{ConfigError, Endpoints};
use nav2_bridge::{MapTopic, TfTree};
use planner::Settings;
use ros_msgs::jazzy::{
    ComputePathThroughPosesGoal, ComputePathToPoseGoal, ComputePathToPoseResult, NoFeedback,
    error_code, through_poses_code,
};
use ros_msgs::{OccupancyGrid, OccupancyGridUpdate, Path, TfMessage, Time};
use ros2_client::action_msgs::{CancelGoalResponseEnum, GoalInfo, GoalStatus, GoalStatusEnum};
use ros2_client::builtin_interfaces::Time as RosTime;
use ros2_client::ros2::QosProfile;
use ros2_client::zenoh::{
    ActionServer, Context, ContextOptions, GoalId, Node, Publisher, Subscription, Topic,
};
use ros2_client::{ActionTypeName, MessageTypeName, Name, NodeName, NodeOptions, RmwRequestId};
use serde::de::DeserializeOwned;
use std::time::{Duration, Instant, SystemTime};

/// How long an idle turn sleeps: short against a goal's round trip (the target is 1 ms
/// added), long enough that an idle node costs little.
const IDLE_SLEEP: Duration = Duration::from_micros(100);

/// Where the node takes its map from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum MapSource {
    /// map_server's occupancy (`/map`).
    Occupancy(String),
    /// A costmap topic and its `_updates` (`/global_costmap/costmap`).
    Costmap(String),
}

/// What the node is called and where it listens.
#[derive(Debug, Clone)]
pub struct NodeSetup {
    pub name: String,
    pub endpoints: Endpoints,
    pub map: MapSource,
    /// The robot's frame, for goals that do not give a start (`use_start` false).
    pub robot_frame: String,
}

#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("ROS 2 over zenoh: {what}: {reason}")]
    Ros { what: &'static str, reason: String },
}

fn ros(what: &'static str) -> impl FnOnce(String) -> NodeError {
    move |reason| NodeError::Ros { what, reason }
}

type Table = Goals<GoalId, RmwRequestId, Request, ComputePathToPoseResult>;

/// One planner action: its server and its goals.
struct Action<G> {
    server: ActionServer<G, ComputePathToPoseResult, NoFeedback>,
    goals: Table,
    into: fn(G) -> Request,
    /// The goals' [`Goals::revision`] last published on the status topic (0: none yet,
    /// nor any goal to publish).
    status_sent: u64,
}

/// A goal of either action (`through`: compute_path_through_poses).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ticket {
    through: bool,
    id: GoalId,
}

/// The goal the planning thread works on, and when it was sent.
#[derive(Debug, Clone, Copy)]
struct Executing {
    ticket: Ticket,
    started: Instant,
}

/// What the node did, for its last log line.
#[derive(Debug, Clone, Copy, Default)]
pub struct Ran {
    pub maps: u64,
    pub updates: u64,
    pub refused_maps: u64,
    pub goals: u64,
}

/// The node, open on its topics and actions.
pub struct RosNode {
    _context: Context,
    _node: Node,
    to_pose: Action<ComputePathToPoseGoal>,
    through_poses: Action<ComputePathThroughPosesGoal>,
    map: Subscription<OccupancyGrid>,
    topic: MapTopic,
    updates: Option<Subscription<OccupancyGridUpdate>>,
    tf: Subscription<TfMessage>,
    tf_static: Subscription<TfMessage>,
    plan: Publisher<Path>,
    tree: TfTree,
    planning: PlanningThread<Ticket>,
    executing: Option<Executing>,
    /// How often planning is expected, to say when it is slower.
    expected_period: f64,
    ran: Ran,
}

impl RosNode {
    /// Opens the session and the node's topics and actions, and starts its planning thread
    /// (planning with `settings` on the planners `make` builds, as `params` say).
    pub fn open(
        setup: &NodeSetup,
        params: NodeParams,
        settings: Settings,
        make: MakePlanner,
    ) -> Result<Self, NodeError> {
        let options = ContextOptions::new().zenoh_config(setup.endpoints.config()?);
        let context =
            Context::with_options(options).map_err(|e| ros("open the session")(e.to_string()))?;
        let name =
            NodeName::new("/", &setup.name).map_err(|e| ros("the node's name")(e.to_string()))?;
        let node = context
            .new_node(name, NodeOptions::new().enable_rosout(false))
            .map_err(|e| ros("make the node")(e.to_string()))?;
        let (map_topic, topic_kind) = match &setup.map {
            MapSource::Occupancy(name) => (name.clone(), MapTopic::Occupancy),
            MapSource::Costmap(name) => (name.clone(), MapTopic::Costmap),
        };
        let map = subscribe(&node, &map_topic, "nav_msgs", "OccupancyGrid")?;
        let updates = match topic_kind {
            MapTopic::Costmap => Some(subscribe(
                &node,
                &format!("{map_topic}_updates"),
                "map_msgs",
                "OccupancyGridUpdate",
            )?),
            MapTopic::Occupancy => None,
        };
        let tf = subscribe(&node, "/tf", "tf2_msgs", "TFMessage")?;
        let tf_static = subscribe(&node, "/tf_static", "tf2_msgs", "TFMessage")?;
        let plan = node
            .create_publisher(&topic(&node, "/plan", "nav_msgs", "Path")?, None)
            .map_err(|e| ros("publish /plan")(e.to_string()))?;
        let to_pose = Action {
            server: open_action(&node, "compute_path_to_pose", "ComputePathToPose")?,
            goals: Table::default(),
            into: |goal: ComputePathToPoseGoal| Request {
                goals: vec![goal.goal],
                start: goal.use_start.then_some(goal.start),
                planner_id: goal.planner_id,
            },
            status_sent: 0,
        };
        let through_poses = Action {
            server: open_action(
                &node,
                "compute_path_through_poses",
                "ComputePathThroughPoses",
            )?,
            goals: Table::default(),
            into: |goal: ComputePathThroughPosesGoal| Request {
                goals: goal.goals,
                start: goal.use_start.then_some(goal.start),
                planner_id: goal.planner_id,
            },
            status_sent: 0,
        };
        Ok(Self {
            _context: context,
            _node: node,
            to_pose,
            through_poses,
            map,
            topic: topic_kind,
            updates,
            tf,
            tf_static,
            plan,
            tree: TfTree::default(),
            expected_period: 1.0 / params.expected_planner_frequency,
            planning: PlanningThread::start(params, settings, make, setup.robot_frame.clone()),
            executing: None,
            ran: Ran::default(),
        })
    }

    /// Serves until `stop` says so; returns what it did.
    pub fn run(&mut self, stop: &dyn Fn() -> bool) -> Ran {
        while !stop() {
            if !self.turn() {
                std::thread::sleep(IDLE_SLEEP);
            }
        }
        self.ran
    }

    /// One turn of the loop; whether it found anything to do.
    pub fn turn(&mut self) -> bool {
        let mut busy = self.take_maps();
        for tf in [&self.tf, &self.tf_static] {
            while let Ok(Some((message, _))) = tf.try_take() {
                self.tree.take(&message);
                busy = true;
            }
        }
        busy |= take_requests(&mut self.to_pose);
        busy |= take_requests(&mut self.through_poses);
        if let Some(Executing { ticket, .. }) = self.executing
            && self.goals(ticket.through).is_canceling(ticket.id)
        {
            self.planning.cancel();
        }
        busy |= self.take_done();
        if self.executing.is_none() {
            busy |= self.start_next();
        }
        busy |= answer(&mut self.to_pose);
        busy |= answer(&mut self.through_poses);
        busy
    }

    fn goals(&mut self, through: bool) -> &mut Table {
        match through {
            true => &mut self.through_poses.goals,
            false => &mut self.to_pose.goals,
        }
    }

    /// Hands the maps and updates that arrived to the planning thread.
    fn take_maps(&mut self) -> bool {
        let mut busy = false;
        // The newest whole map is the one that counts.
        let mut newest = None;
        while let Ok(Some((message, _))) = self.map.try_take() {
            newest = Some(message);
        }
        if let Some(message) = newest {
            busy = true;
            let (width, height) = (message.info.width, message.info.height);
            tracing::debug!(width, height, "a map arrived");
            self.planning.take_map(message, self.topic);
        }
        if let Some(updates) = &self.updates {
            while let Ok(Some((update, _))) = updates.try_take() {
                busy = true;
                self.planning.take_update(update);
            }
        }
        busy
    }

    /// Sends the next goal of either action to the planning thread.
    fn start_next(&mut self) -> bool {
        let next = (self.to_pose.goals.start_next().map(|goal| (false, goal)))
            .or_else(|| (self.through_poses.goals.start_next()).map(|goal| (true, goal)));
        let Some((through, (id, request))) = next else {
            return false;
        };
        let ticket = Ticket { through, id };
        self.planning
            .plan(ticket, request, self.tree.clone(), now());
        self.executing = Some(Executing {
            ticket,
            started: Instant::now(),
        });
        true
    }

    /// Takes what the planning thread did: maps taken, goals planned.
    fn take_done(&mut self) -> bool {
        let done = self.planning.done();
        let busy = !done.is_empty();
        for done in done {
            match done {
                Done::Map { whole, taken } => self.took_map(whole, taken),
                Done::Planned {
                    ticket,
                    planned,
                    header,
                } => {
                    let Some(executing) = self.executing.take_if(|e| e.ticket == ticket) else {
                        tracing::error!(?ticket, "planned a goal the node did not send");
                        continue;
                    };
                    let canceled = self.goals(ticket.through).is_canceling(ticket.id);
                    if let Ok(planned) = &planned
                        && !canceled
                        && let Err(error) = self.plan.publish(planned.path.clone())
                    {
                        tracing::warn!(%error, "could not publish /plan");
                    }
                    let answer = result(planned, executing.started, &header);
                    self.finish(executing, answer);
                }
            }
        }
        busy
    }

    fn took_map(&mut self, whole: bool, taken: Result<u64, crate::planning::MapError>) {
        match (taken, whole) {
            (Ok(version), true) => {
                self.ran.maps += 1;
                tracing::info!(version, "took a map");
            }
            (Ok(_), false) => self.ran.updates += 1,
            (Err(error), _) => {
                self.ran.refused_maps += 1;
                tracing::warn!(%error, whole, "refused a map or update");
            }
        }
    }

    /// Ends the goal planned with its result.
    fn finish(&mut self, executing: Executing, mut answer: ComputePathToPoseResult) {
        // As nav2's planner server does: say when planning is slower than it is asked for.
        let took = executing.started.elapsed().as_secs_f64();
        if took > self.expected_period {
            let period = self.expected_period;
            tracing::warn!(
                took,
                period,
                "planning took longer than expected_planner_frequency allows"
            );
        }
        let status = match answer.error_code {
            error_code::NONE => Status::Succeeded,
            _ => Status::Aborted,
        };
        let Ticket { through, id } = executing.ticket;
        if through {
            answer.error_code = through_poses_code(answer.error_code);
        }
        self.ran.goals += 1;
        self.goals(through).finish(id, status, answer);
    }
}

fn topic(node: &Node, name: &str, package: &str, type_name: &str) -> Result<Topic, NodeError> {
    let (namespace, base) = split_name(name);
    let name =
        Name::new(namespace, base).map_err(|e| ros("a topic's name")(format!("{name}: {e}")))?;
    Ok(node.create_topic(
        &name,
        MessageTypeName::new(package, type_name),
        &QosProfile::default(),
    ))
}

fn subscribe<M: DeserializeOwned>(
    node: &Node,
    name: &str,
    package: &str,
    type_name: &str,
) -> Result<Subscription<M>, NodeError> {
    node.create_subscription(&topic(node, name, package, type_name)?, None)
        .map_err(|e| ros("subscribe")(format!("{name}: {e}")))
}

fn open_action<G: DeserializeOwned>(
    node: &Node,
    name: &str,
    type_name: &str,
) -> Result<ActionServer<G, ComputePathToPoseResult, NoFeedback>, NodeError> {
    let name = Name::new("/", name).map_err(|e| ros("an action's name")(e.to_string()))?;
    node.create_action_server(&name, &ActionTypeName::new("nav2_msgs", type_name))
        .map_err(|e| ros("serve an action")(format!("{type_name}: {e}")))
}

/// Takes the action's new goals, cancels and result requests.
fn take_requests<G: DeserializeOwned>(action: &mut Action<G>) -> bool {
    let mut busy = false;
    while let Some((request, id, goal)) = action.server.try_receive_goal() {
        busy = true;
        let accepted = action.goals.accept(id, (action.into)(goal));
        if let Err(error) = action.server.respond_goal(request, accepted) {
            tracing::warn!(%error, "could not answer a goal (its client gone?)");
        }
    }
    while let Some((request, id)) = action.server.try_receive_cancel() {
        busy = true;
        let all = id == ros2_client::unique_identifier_msgs::UUID::ZERO;
        let (code, canceled) = action.goals.cancel((!all).then_some(id));
        let code = match code {
            CancelCode::None => CancelGoalResponseEnum::None,
            CancelCode::UnknownGoal => CancelGoalResponseEnum::UnknownGoal,
            CancelCode::Terminated => CancelGoalResponseEnum::GoalTerminated,
        };
        let infos = (canceled.into_iter())
            .map(|goal_id| GoalInfo {
                goal_id,
                stamp: RosTime::ZERO,
            })
            .collect();
        if let Err(error) = action.server.respond_cancel(request, code, infos) {
            tracing::warn!(%error, "could not answer a cancel (its client gone?)");
        }
    }
    while let Some((request, id)) = action.server.try_receive_result_request() {
        busy = true;
        action.goals.ask(request, id);
    }
    busy
}

/// Answers the result requests that can be, and publishes the goals' statuses when they
/// changed.
fn answer<G: DeserializeOwned>(action: &mut Action<G>) -> bool {
    let answers = action.goals.answers();
    let busy = !answers.is_empty();
    for (request, status, result) in answers {
        if let Err(error) = action.server.respond_result(request, status as i8, result) {
            tracing::warn!(%error, "could not send a result (its client gone?)");
        }
    }
    let revision = action.goals.revision();
    if action.status_sent != revision {
        let list = (action.goals.statuses().into_iter())
            .map(|(goal_id, status)| GoalStatus {
                goal_info: GoalInfo {
                    goal_id,
                    stamp: RosTime::ZERO,
                },
                status: goal_status(status),
            })
            .collect();
        if let Err(error) = action.server.publish_status(list) {
            tracing::warn!(%error, "could not publish the goals' statuses");
        }
        action.status_sent = revision;
    }
    busy
}

fn goal_status(status: Status) -> GoalStatusEnum {
    match status {
        Status::Unknown => GoalStatusEnum::Unknown,
        Status::Accepted => GoalStatusEnum::Accepted,
        Status::Executing => GoalStatusEnum::Executing,
        Status::Canceling => GoalStatusEnum::Canceling,
        Status::Succeeded => GoalStatusEnum::Succeeded,
        Status::Canceled => GoalStatusEnum::Canceled,
        Status::Aborted => GoalStatusEnum::Aborted,
    }
}

/// A topic's namespace and base name (`/global_costmap/costmap` -> `/global_costmap`,
/// `costmap`).
fn split_name(name: &str) -> (&str, &str) {
    match name.rfind('/') {
        Some(0) | None => ("/", name.trim_start_matches('/')),
        Some(i) => (&name[..i], &name[i + 1..]),
    }
}

/// The wall clock's time, as ROS stamps it.
fn now() -> Time {
    let since = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .unwrap_or_default();
    Time {
        sec: i32::try_from(since.as_secs()).unwrap_or(i32::MAX),
        nanosec: since.subsec_nanos(),
    }
}
