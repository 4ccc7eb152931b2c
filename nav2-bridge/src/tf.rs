//! The robot's pose from `/tf` and `/tf_static`: the latest transform of each frame from its
//! parent, composed along the tree (map -> odom -> base_link), in the plane. Stamps are not
//! interpolated: a planner asks where the robot is now, and the newest transform says it.

use crate::pose::Planar;
use ros_msgs::TfMessage;
use std::collections::HashMap;

/// The latest transform of every frame from its parent.
#[derive(Debug, Clone, Default)]
pub struct TfTree {
    /// Child frame -> (parent frame, the child's pose in the parent).
    parents: HashMap<String, (String, Planar)>,
}

/// Why a frame's pose in another is not known.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TfError {
    #[error("no transform reaches frame `{frame}` from `{target}` (frames known: {known})")]
    NotConnected {
        frame: String,
        target: String,
        known: String,
    },
    #[error("the transforms from `{frame}` go round in a loop")]
    Loop { frame: String },
}

impl TfTree {
    /// Takes a `/tf` or `/tf_static` message: each transform replaces its child's earlier one.
    pub fn take(&mut self, message: &TfMessage) {
        for transform in &message.transforms {
            let parent = strip(&transform.header.frame_id).to_owned();
            let child = strip(&transform.child_frame_id).to_owned();
            let pose = Planar::of_transform(&transform.transform);
            self.parents.insert(child, (parent, pose));
        }
    }

    /// The pose of `frame`'s origin in `target` (`frame` must lie below `target` in the
    /// tree, as base_link lies below map).
    pub fn pose_in(&self, target: &str, frame: &str) -> Result<Planar, TfError> {
        let (target, start) = (strip(target), strip(frame));
        let mut pose = Planar::default();
        let mut at = start;
        for _ in 0..=self.parents.len() {
            if at == target {
                return Ok(pose);
            }
            let Some((parent, step)) = self.parents.get(at) else {
                let mut known: Vec<&str> = self.parents.keys().map(String::as_str).collect();
                known.sort_unstable();
                return Err(TfError::NotConnected {
                    frame: start.into(),
                    target: target.into(),
                    known: known.join(", "),
                });
            };
            pose = step.then(pose);
            at = parent;
        }
        Err(TfError::Loop {
            frame: start.into(),
        })
    }
}

/// A frame's name without tf1's leading slash.
fn strip(frame: &str) -> &str {
    frame.strip_prefix('/').unwrap_or(frame)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ros_msgs::{Header, Quaternion, Transform, TransformStamped, Vector3};
    use std::f64::consts::FRAC_PI_2;

    fn transform(parent: &str, child: &str, x: f64, y: f64, yaw: f64) -> TfMessage {
        TfMessage {
            transforms: vec![TransformStamped {
                header: Header {
                    frame_id: parent.into(),
                    ..Header::default()
                },
                child_frame_id: child.into(),
                transform: Transform {
                    translation: Vector3 { x, y, z: 0.0 },
                    rotation: Quaternion::from_yaw(yaw),
                },
            }],
        }
    }

    #[test]
    fn the_robot_is_where_map_odom_and_odom_base_link_put_it() {
        let mut tree = TfTree::default();
        tree.take(&transform("map", "odom", 1.0, 2.0, FRAC_PI_2));
        tree.take(&transform("odom", "base_link", 3.0, 0.0, 0.0));
        let robot = tree.pose_in("map", "base_link").unwrap();
        assert!((robot.x - 1.0).abs() < 1e-12 && (robot.y - 5.0).abs() < 1e-12);
        assert!((robot.yaw - FRAC_PI_2).abs() < 1e-12);
        // The odometry moves on: the newest transform counts.
        tree.take(&transform("/odom", "/base_link", 4.0, 0.0, 0.0));
        assert!((tree.pose_in("/map", "base_link").unwrap().y - 6.0).abs() < 1e-12);
    }

    #[test]
    fn unknown_and_looping_frames_are_refused() {
        let mut tree = TfTree::default();
        tree.take(&transform("odom", "base_link", 0.0, 0.0, 0.0));
        let missing = tree.pose_in("map", "base_link").unwrap_err();
        assert!(matches!(missing, TfError::NotConnected { .. }), "{missing}");
        tree.take(&transform("base_link", "odom", 0.0, 0.0, 0.0));
        let round = tree.pose_in("map", "base_link").unwrap_err();
        assert!(matches!(round, TfError::Loop { .. }), "{round}");
    }
}
