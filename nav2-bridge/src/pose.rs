//! Poses in the plane, the cells they lie in, and paths as nav2 publishes them.

use maps::rosmap::MapFrame;
use ros_msgs::{Header, Path, Point, Pose, PoseStamped, Quaternion, Transform};
use search::Cell;

/// A pose in the plane: metres and a heading in radians.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Planar {
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
}

impl Planar {
    /// A 3-D pose seen from above (its height and tilt dropped).
    pub fn of_pose(pose: &Pose) -> Self {
        Self {
            x: pose.position.x,
            y: pose.position.y,
            yaw: pose.orientation.yaw(),
        }
    }

    pub fn of_transform(transform: &Transform) -> Self {
        Self {
            x: transform.translation.x,
            y: transform.translation.y,
            yaw: transform.rotation.yaw(),
        }
    }

    /// `other`, given in this pose's frame, in the frame this pose is given in.
    pub fn then(self, other: Self) -> Self {
        let (sin, cos) = self.yaw.sin_cos();
        Self {
            x: self.x + cos * other.x - sin * other.y,
            y: self.y + sin * other.x + cos * other.y,
            yaw: wrap(self.yaw + other.yaw),
        }
    }

    pub fn pose(self) -> Pose {
        Pose {
            position: Point {
                x: self.x,
                y: self.y,
                z: 0.0,
            },
            orientation: Quaternion::from_yaw(self.yaw),
        }
    }
}

/// An angle in (-pi, pi].
fn wrap(angle: f64) -> f64 {
    let wrapped = angle.sin().atan2(angle.cos());
    if wrapped == -std::f64::consts::PI {
        std::f64::consts::PI
    } else {
        wrapped
    }
}

/// The cell of the map at `frame` that `pose` stands in, if it is on the map.
pub fn cell_of(frame: &MapFrame, pose: &Pose) -> Option<Cell> {
    frame.cell_at([pose.position.x, pose.position.y])
}

/// A cell path as poses from where the robot stands: `start` (a map-frame point in the
/// first cell), then the centres of the other `cells`, each facing the next (the last as the
/// one before it).
pub fn along_cells(frame: &MapFrame, start: [f64; 2], cells: &[Cell]) -> Vec<Planar> {
    let centres = cells.iter().skip(1).map(|&cell| frame.cell_centre(cell));
    let points: Vec<[f64; 2]> = cells
        .first()
        .map(|_| start)
        .into_iter()
        .chain(centres)
        .collect();
    along(&points)
}

/// `points`, each facing the next (the last, and points on the one before, as the one
/// before).
pub fn along(points: &[[f64; 2]]) -> Vec<Planar> {
    let mut poses = Vec::with_capacity(points.len());
    let mut yaw = 0.0;
    for (i, &[x, y]) in points.iter().enumerate() {
        if let Some(&[nx, ny]) = points.get(i + 1)
            && (nx, ny) != (x, y)
        {
            yaw = (ny - y).atan2(nx - x);
        }
        poses.push(Planar { x, y, yaw });
    }
    poses
}

/// The `nav_msgs/Path` of `poses` under `header` (the map's frame and the plan's time), the
/// last pose turned to the goal's `orientation`, as nav2's planners end a path.
pub fn path_message(header: &Header, poses: &[Planar], orientation: Quaternion) -> Path {
    let mut stamped: Vec<PoseStamped> = (poses.iter())
        .map(|pose| PoseStamped {
            header: header.clone(),
            pose: pose.pose(),
        })
        .collect();
    if let Some(last) = stamped.last_mut() {
        last.pose.orientation = orientation;
    }
    Path {
        header: header.clone(),
        poses: stamped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

    fn frame() -> MapFrame {
        MapFrame {
            resolution: 0.5,
            origin: [10.0, -4.0, FRAC_PI_2],
            height: 4,
            width: 6,
        }
    }

    #[test]
    fn a_pose_lies_in_the_cell_whose_centre_it_is() {
        let frame = frame();
        for cell in [Cell::new(0, 0), Cell::new(5, 3), Cell::new(2, 1)] {
            let [x, y] = frame.cell_centre(cell);
            let pose = Planar { x, y, yaw: 1.0 }.pose();
            assert_eq!(cell_of(&frame, &pose), Some(cell));
        }
        let off = Planar {
            x: 9.0,
            y: -4.0,
            yaw: 0.0,
        };
        assert_eq!(cell_of(&frame, &off.pose()), None);
    }

    #[test]
    fn poses_face_the_next_and_the_path_ends_as_the_goal() {
        let frame = MapFrame {
            origin: [0.0, 0.0, 0.0],
            ..frame()
        };
        // Right, then up-right (rows run down, so y grows in the world).
        let cells = [Cell::new(0, 3), Cell::new(1, 3), Cell::new(2, 2)];
        let poses = along_cells(&frame, frame.cell_centre(cells[0]), &cells);
        let yaws: Vec<f64> = poses.iter().map(|pose| pose.yaw).collect();
        assert!((yaws[0] - 0.0).abs() < 1e-12 && (yaws[1] - FRAC_PI_4).abs() < 1e-12);
        assert_eq!(yaws[2], yaws[1]);
        let header = Header {
            frame_id: "map".into(),
            ..Header::default()
        };
        let goal = Quaternion::from_yaw(-1.0);
        let path = path_message(&header, &poses, goal);
        assert_eq!(path.poses.len(), 3);
        assert_eq!(path.poses[2].pose.orientation, goal);
        assert!((path.poses[0].pose.position.x - 0.25).abs() < 1e-12);
        assert!((path.poses[0].pose.position.y - 0.25).abs() < 1e-12);
        assert!(path.poses.iter().all(|pose| pose.header.frame_id == "map"));
    }

    #[test]
    fn poses_compose_as_frames_do() {
        let odom = Planar {
            x: 1.0,
            y: 2.0,
            yaw: FRAC_PI_2,
        };
        let robot = Planar {
            x: 3.0,
            y: 0.0,
            yaw: FRAC_PI_2,
        };
        let seen = odom.then(robot);
        assert!((seen.x - 1.0).abs() < 1e-12 && (seen.y - 5.0).abs() < 1e-12);
        assert!((seen.yaw - std::f64::consts::PI).abs() < 1e-12);
    }
}
