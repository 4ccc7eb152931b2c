//! A ROS 2 client of a planner in nav2's place, on the same wire as the node: its two
//! actions, and publishers for the maps it plans on. `twinstar ros-bench` times the node
//! with it; the tests drive the node with it.

use crate::node::NodeError;
use crate::transport::Endpoints;
use ros_msgs::jazzy::{
    ComputePathThroughPosesGoal, ComputePathToPoseGoal, ComputePathToPoseResult, NoFeedback,
};
use ros2_client::ros2::QosProfile;
use ros2_client::zenoh::{
    ActionClient, Context, ContextOptions, Node, Publisher, Subscription, Topic,
};
use ros2_client::{ActionTypeName, MessageTypeName, Name, NodeName, NodeOptions};
use serde::Serialize;
use serde::de::DeserializeOwned;

pub type ToPose = ActionClient<ComputePathToPoseGoal, ComputePathToPoseResult, NoFeedback>;
pub type ThroughPoses =
    ActionClient<ComputePathThroughPosesGoal, ComputePathToPoseResult, NoFeedback>;

/// A ROS node that asks for paths.
pub struct PlannerClient {
    _context: Context,
    node: Node,
    pub to_pose: ToPose,
    pub through_poses: ThroughPoses,
}

fn failed(what: &'static str) -> impl FnOnce(String) -> NodeError {
    move |reason| NodeError::Ros { what, reason }
}

impl PlannerClient {
    /// A node named `name` on a session at `endpoints`.
    pub fn open(name: &str, endpoints: &Endpoints) -> Result<Self, NodeError> {
        let options = ContextOptions::new().zenoh_config(endpoints.config()?);
        let context = Context::with_options(options)
            .map_err(|e| failed("open the session")(e.to_string()))?;
        let node_name =
            NodeName::new("/", name).map_err(|e| failed("the node's name")(e.to_string()))?;
        let node = (context.new_node(node_name, NodeOptions::new().enable_rosout(false)))
            .map_err(|e| failed("make the node")(e.to_string()))?;
        let action = |name: &str| Name::new("/", name).expect("a valid action name");
        let to_pose = node
            .create_action_client(
                &action("compute_path_to_pose"),
                &ActionTypeName::new("nav2_msgs", "ComputePathToPose"),
            )
            .map_err(|e| failed("call compute_path_to_pose")(e.to_string()))?;
        let through_poses = node
            .create_action_client(
                &action("compute_path_through_poses"),
                &ActionTypeName::new("nav2_msgs", "ComputePathThroughPoses"),
            )
            .map_err(|e| failed("call compute_path_through_poses")(e.to_string()))?;
        Ok(Self {
            _context: context,
            node,
            to_pose,
            through_poses,
        })
    }

    /// Topic `namespace/base` of type `package/type_name`.
    fn topic(
        &self,
        namespace: &str,
        base: &str,
        package: &str,
        type_name: &str,
    ) -> Result<Topic, NodeError> {
        let name =
            Name::new(namespace, base).map_err(|e| failed("a topic's name")(e.to_string()))?;
        let type_name = MessageTypeName::new(package, type_name);
        Ok(self
            .node
            .create_topic(&name, type_name, &QosProfile::default()))
    }

    /// A publisher on topic `namespace/base` of type `package/type_name`.
    pub fn publisher<M: Serialize>(
        &self,
        namespace: &str,
        base: &str,
        package: &str,
        type_name: &str,
    ) -> Result<Publisher<M>, NodeError> {
        let topic = self.topic(namespace, base, package, type_name)?;
        (self.node.create_publisher(&topic, None)).map_err(|e| failed("publish")(e.to_string()))
    }

    /// A subscription to topic `namespace/base` of type `package/type_name` (`/plan`).
    pub fn subscription<M: DeserializeOwned>(
        &self,
        namespace: &str,
        base: &str,
        package: &str,
        type_name: &str,
    ) -> Result<Subscription<M>, NodeError> {
        let topic = self.topic(namespace, base, package, type_name)?;
        (self.node.create_subscription(&topic, None))
            .map_err(|e| failed("subscribe")(e.to_string()))
    }

    /// Takes the goals' statuses and feedback the actions' servers published: their channels
    /// hold 256 messages, and a full one stops the session (replies to calls among them).
    pub fn drain(&self) {
        while self.to_pose.take_status().is_some() || self.to_pose.take_feedback().is_some() {}
        while (self.through_poses.take_status().is_some())
            || (self.through_poses.take_feedback().is_some())
        {}
    }

    /// Sends a goal and waits for its result: the goal's final status (action_msgs'
    /// numbers) and its result; `None` if the node refused the goal.
    pub fn plan(
        &self,
        goal: ComputePathToPoseGoal,
    ) -> Result<Option<(i8, ComputePathToPoseResult)>, NodeError> {
        let (id, accepted) =
            (self.to_pose.send_goal(goal)).map_err(|e| failed("send a goal")(e.to_string()))?;
        if !accepted {
            return Ok(None);
        }
        let answer =
            (self.to_pose.get_result(id)).map_err(|e| failed("get a result")(e.to_string()))?;
        self.drain();
        Ok(Some(answer))
    }
}
