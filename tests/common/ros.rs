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

/// An OccupancyGrid of `width` x `height` whose cell (x, y) of twinstar's rows (from the
/// top) holds `value(x, y)`: ROS's rows run from the origin upwards.
pub fn grid_message(width: u32, height: u32, value: impl Fn(u32, u32) -> i8) -> OccupancyGrid {
    let mut data = Vec::with_capacity((width * height) as usize);
    for ros_y in 0..height {
        for x in 0..width {
            data.push(value(x, height - 1 - ros_y));
        }
    }
    OccupancyGrid {
        header: Header {
            frame_id: "map".into(),
            ..Header::default()
        },
        info: MapMetaData {
            resolution: RESOLUTION,
            width,
            height,
            origin: Pose {
                position: Point {
                    x: ORIGIN[0],
                    y: ORIGIN[1],
                    z: 0.0,
                },
                orientation: Quaternion::default(),
            },
            ..MapMetaData::default()
        },
        data,
    }
}

/// The grid as map_server publishes it: 100 occupied, 0 free.
pub fn occupancy(grid: &Grid) -> OccupancyGrid {
    grid_message(grid.width(), grid.height(), |x, y| {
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

/// The map-frame pose at the centre of twinstar cell `cell` of a map `height` cells high.
pub fn pose_at(height: u32, cell: Cell, yaw: f64) -> PoseStamped {
    let resolution = f64::from(RESOLUTION);
    let ros_y = height - 1 - cell.y;
    PoseStamped {
        header: Header {
            frame_id: "map".into(),
            ..Header::default()
        },
        pose: Pose {
            position: Point {
                x: ORIGIN[0] + (f64::from(cell.x) + 0.5) * resolution,
                y: ORIGIN[1] + (f64::from(ros_y) + 0.5) * resolution,
                z: 0.0,
            },
            orientation: Quaternion::from_yaw(yaw),
        },
    }
}

/// The twinstar cell a map-frame point lies in.
pub fn cell_of(height: u32, point: Point) -> Cell {
    let resolution = f64::from(RESOLUTION);
    let x = ((point.x - ORIGIN[0]) / resolution).floor() as u32;
    let ros_y = ((point.y - ORIGIN[1]) / resolution).floor() as u32;
    Cell::new(x, height - 1 - ros_y)
}

/// The cost of a path's poses as cell moves on `grid` (each cell's factor `factor`), after
/// checking that each is a legal move.
pub fn path_cost(grid: &Grid, path: &Path, factor: impl Fn(Cell) -> f64) -> f64 {
    let height = grid.height();
    let cells: Vec<Cell> = (path.poses.iter())
        .map(|p| cell_of(height, p.pose.position))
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
