//! A ROS 2 client of `twinstar ros` for the tests: ros2-client over zenoh, a peer that
//! listens on a port of 127.0.0.1 with multicast scouting off (the node connects to it, as
//! two hosts joined only by TCP would be), and maps and poses as ROS gives them, written
//! here apart from the node's code.

use super::Run;
use oracle::move_cost;
use ros_msgs::jazzy::{ComputePathToPoseGoal, ComputePathToPoseResult};
use ros_msgs::{Header, MapMetaData, OccupancyGrid, Path, Point, Pose, PoseStamped, Quaternion};
use ros_node::{Endpoints, PlannerClient};
use ros2_client::zenoh::Publisher;
use search::{Cell, Grid};
use serde::Serialize;
use std::time::{Duration, Instant};

pub const RESOLUTION: f32 = 0.05;
pub const ORIGIN: [f64; 2] = [-1.2, 0.8];
/// How long the node may take to come up and hear its map.
pub const PATIENCE: Duration = Duration::from_secs(30);

/// A port nobody listens on now.
pub fn free_port() -> u16 {
    let socket = std::net::TcpListener::bind("127.0.0.1:0").expect("a port");
    socket.local_addr().unwrap().port()
}

/// A map with walls and a closed room: blocked cells top-down as twinstar's grid.
pub fn test_map() -> Grid {
    let (width, height) = (60, 40);
    let mut grid = Grid::new(width, height).unwrap();
    for y in 0..height {
        for x in 0..width {
            let wall =
                (x == 20 && y < 30) || (x == 40 && y > 8) || (y == 20 && (45..58).contains(&x));
            // A closed room in the top right: reachable from nowhere.
            let room = (50..=58).contains(&x) && (1..=6).contains(&y);
            let room_wall = room && (x == 50 || x == 58 || y == 1 || y == 6);
            grid.set_passable(Cell::new(x, y), !(wall || room_wall));
        }
    }
    grid
}

/// Where a test's map lies: its frame, metres a cell, origin (x, y, yaw) and height in cells.
/// Cells are twinstar's (rows from the top); ROS's rows run from the origin upwards.
#[derive(Debug, Clone)]
pub struct Place {
    pub frame: String,
    pub resolution: f64,
    pub origin: [f64; 3],
    pub height: u32,
}

impl Place {
    /// The place of most tests' maps: frame `map`, [`RESOLUTION`], [`ORIGIN`], no yaw.
    pub fn test(height: u32) -> Self {
        Self {
            frame: "map".into(),
            resolution: f64::from(RESOLUTION),
            origin: [ORIGIN[0], ORIGIN[1], 0.0],
            height,
        }
    }

    /// The map-frame position of a cell-unit point (x right, y down from the top).
    pub fn world(&self, x: f64, y: f64) -> [f64; 2] {
        let local = [
            x * self.resolution,
            (f64::from(self.height) - y) * self.resolution,
        ];
        let (sin, cos) = self.origin[2].sin_cos();
        [
            self.origin[0] + cos * local[0] - sin * local[1],
            self.origin[1] + sin * local[0] + cos * local[1],
        ]
    }

    /// A map-frame point in cell units (x right, y down from the top): [`Self::world`]
    /// undone.
    pub fn local(&self, point: Point) -> [f64; 2] {
        let (dx, dy) = (point.x - self.origin[0], point.y - self.origin[1]);
        let (sin, cos) = self.origin[2].sin_cos();
        let (lx, ly) = (cos * dx + sin * dy, -sin * dx + cos * dy);
        [
            lx / self.resolution,
            f64::from(self.height) - ly / self.resolution,
        ]
    }

    /// The twinstar cell a map-frame point lies in.
    pub fn cell_of(&self, point: Point) -> Cell {
        let [x, y] = self.local(point);
        Cell::new(x.floor() as u32, y.floor() as u32)
    }

    /// The map-frame pose at the centre of `cell`, turned `yaw` in the map frame.
    pub fn pose_at(&self, cell: Cell, yaw: f64) -> PoseStamped {
        let [x, y] = self.world(f64::from(cell.x) + 0.5, f64::from(cell.y) + 0.5);
        PoseStamped {
            header: Header {
                frame_id: self.frame.clone(),
                ..Header::default()
            },
            pose: Pose {
                position: Point { x, y, z: 0.0 },
                orientation: Quaternion::from_yaw(yaw),
            },
        }
    }

    /// An OccupancyGrid `width` cells wide whose cell (x, y) holds `value(x, y)`.
    pub fn message(&self, width: u32, value: impl Fn(u32, u32) -> i8) -> OccupancyGrid {
        let height = self.height;
        let mut data = Vec::with_capacity((width * height) as usize);
        for ros_y in 0..height {
            for x in 0..width {
                data.push(value(x, height - 1 - ros_y));
            }
        }
        OccupancyGrid {
            header: Header {
                frame_id: self.frame.clone(),
                ..Header::default()
            },
            info: MapMetaData {
                resolution: self.resolution as f32,
                width,
                height,
                origin: Pose {
                    position: Point {
                        x: self.origin[0],
                        y: self.origin[1],
                        z: 0.0,
                    },
                    orientation: Quaternion::from_yaw(self.origin[2]),
                },
                ..MapMetaData::default()
            },
            data,
        }
    }

    /// The cost of a path's poses as cell moves on `grid` (each cell's factor `factor`),
    /// after checking that each is a legal move and that the path is in this map's frame.
    pub fn path_cost(&self, grid: &Grid, path: &Path, factor: impl Fn(Cell) -> f64) -> f64 {
        assert_eq!(path.header.frame_id, self.frame, "the path's frame");
        let cells: Vec<Cell> = (path.poses.iter())
            .map(|p| self.cell_of(p.pose.position))
            .collect();
        let price = move_cost(grid, factor);
        let mut cost = 0.0;
        for pair in cells.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let (dx, dy) = (b.x as i64 - a.x as i64, b.y as i64 - a.y as i64);
            assert!(
                dx.abs() <= 1 && dy.abs() <= 1 && (dx, dy) != (0, 0),
                "{a} to {b} is no move"
            );
            assert!(grid.is_passable(b), "{b} is blocked");
            let mut length = 1.0;
            if dx != 0 && dy != 0 {
                let sides = [Cell::new(b.x, a.y), Cell::new(a.x, b.y)];
                assert!(
                    sides.iter().all(|&c| grid.is_passable(c)),
                    "{a} to {b} cuts a corner"
                );
                length = std::f64::consts::SQRT_2;
            }
            cost += price(a, b, length);
        }
        cost
    }
}

/// The grid as map_server publishes it: 100 occupied, 0 free.
pub fn occupancy(grid: &Grid) -> OccupancyGrid {
    Place::test(grid.height()).message(grid.width(), |x, y| {
        match grid.is_passable(Cell::new(x, y)) {
            true => 0,
            false => 100,
        }
    })
}

/// costmap_2d's translation of a cost into an OccupancyGrid value.
pub fn published(cost: u8) -> i8 {
    match cost {
        0 => 0,
        253 => 99,
        254 => 100,
        255 => -1,
        c => (1 + 97 * (i32::from(c) - 1) / 251) as i8,
    }
}

/// The cost a planner reads back from a published value: the least cost that publishes so.
pub fn read_back(cost: u8) -> u8 {
    (0..=255u8)
        .find(|&c| published(c) == published(cost))
        .unwrap()
}

/// A ROS node of the test, on its own zenoh session.
pub struct Ros {
    client: PlannerClient,
}

impl std::ops::Deref for Ros {
    type Target = PlannerClient;

    fn deref(&self) -> &PlannerClient {
        &self.client
    }
}

impl Ros {
    /// A peer listening on `port` of this host only.
    pub fn new(port: u16) -> Self {
        let endpoints = Endpoints {
            mode: "peer".into(),
            listen: vec![format!("tcp/127.0.0.1:{port}")],
            connect: Vec::new(),
        };
        let client = PlannerClient::open("twinstar_test_client", &endpoints).unwrap();
        Self { client }
    }

    /// A publisher on topic `namespace/base` of type `package/type_name`.
    pub fn publisher<M: Serialize>(
        &self,
        namespace: &str,
        base: &str,
        package: &str,
        type_name: &str,
    ) -> Publisher<M> {
        (self.client.publisher(namespace, base, package, type_name)).unwrap()
    }

    /// Starts `twinstar ros` with the params file `params` (in `dir`) and `args`,
    /// connecting to this node's `port`.
    pub fn start_node(dir: &std::path::Path, port: u16, params: &str, args: &[&str]) -> Run {
        let params = super::write(dir, "nav2_params.yaml", params);
        let connect = format!("tcp/127.0.0.1:{port}");
        let mut command = vec![
            "ros",
            "--params",
            params.to_str().unwrap(),
            "--zenoh-connect",
            &connect,
        ];
        command.extend_from_slice(args);
        Run::start(&command)
    }

    /// Sends a goal and waits for its result: its status and result.
    pub fn plan(&self, goal: ComputePathToPoseGoal) -> (i8, ComputePathToPoseResult) {
        let answer = self.client.plan(goal).expect("a result");
        answer.expect("the node accepts goals")
    }

    /// Calls `publish` until `goal` is planned (the node is up and took the map), within
    /// [`PATIENCE`].
    pub fn until_planned(&self, publish: impl Fn(), goal: ComputePathToPoseGoal) {
        let deadline = Instant::now() + PATIENCE;
        loop {
            publish();
            std::thread::sleep(Duration::from_millis(100));
            if let Ok(Some((_, answer))) = self.client.plan(goal.clone())
                && answer.error_code == ros_msgs::jazzy::error_code::NONE
            {
                return;
            }
            assert!(
                Instant::now() < deadline,
                "the node never planned on the map"
            );
        }
    }
}
