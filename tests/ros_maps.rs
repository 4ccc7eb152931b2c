//! `twinstar ros` on real maps, as a robot would use it: the TurtleBot3-style arena of
//! [`common::arena`] (an origin with a yaw, unknown space around it) from `/map` with the
//! robot's pose from `/tf` and `/tf_static`, and a Moving AI street map published as an
//! OccupancyGrid. The client is a separate process joined to the node only by zenoh over TCP
//! on 127.0.0.1, as two hosts would be. Every path is checked against a Dijkstra on the map
//! or the published optimum, and the node's answers against `twinstar serve`'s in process.
//!
//! `TWINSTAR_ROS_PICTURE_OUT=FILE.png` draws the first `/plan` path on the arena there (the
//! README's picture).

mod common;

use common::arena::{self, Seen};
use common::ros::*;
use oracle::dijkstra;
use ros_msgs::jazzy::{ComputePathToPoseGoal, error_code};
use ros_msgs::{
    Header, OccupancyGrid, Path, Point, Quaternion, TfMessage, Transform, TransformStamped, Vector3,
};
use ros2_client::action_msgs::GoalStatusEnum;
use search::{Cell, Grid, MoveRules};
use std::time::{Duration, Instant};

/// A planar transform (x, y, yaw) of `child` in `parent`, as tf publishes it.
fn transform(parent: &str, child: &str, [x, y, yaw]: [f64; 3]) -> TfMessage {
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

/// `[x, y]` of frame `pose` (x, y, yaw) mapped into its parent.
fn apply([px, py, yaw]: [f64; 3], [x, y]: [f64; 2]) -> [f64; 2] {
    let (sin, cos) = yaw.sin_cos();
    [px + cos * x - sin * y, py + sin * x + cos * y]
}

/// The pose in frame `pose`'s own frame of a map-frame point: the inverse of [`apply`].
fn unapply([px, py, yaw]: [f64; 3], [x, y]: [f64; 2]) -> [f64; 2] {
    let (sin, cos) = yaw.sin_cos();
    let (dx, dy) = (x - px, y - py);
    [cos * dx + sin * dy, -sin * dx + cos * dy]
}

/// The arena's cells as a robot that may not enter unknown space sees them.
fn arena_grid() -> Grid {
    let mut grid = Grid::new(arena::WIDTH, arena::HEIGHT).unwrap();
    for y in 0..arena::HEIGHT {
        for x in 0..arena::WIDTH {
            grid.set_passable(Cell::new(x, y), arena::seen(x, y) == Seen::Free);
        }
    }
    grid
}

/// Draws a `/plan` path on the arena with twinstar's picture code (the README's picture).
fn draw(plan: &Path, start: Cell, goal: Cell, png: &std::path::Path) {
    let place = arena::place();
    let mut obstacles = Grid::new(arena::WIDTH, arena::HEIGHT).unwrap();
    let mut unknown = Vec::new();
    for y in 0..arena::HEIGHT {
        for x in 0..arena::WIDTH {
            let seen = arena::seen(x, y);
            obstacles.set_passable(Cell::new(x, y), seen != Seen::Occupied);
            unknown.push(seen == Seen::Unknown);
        }
    }
    let path: Vec<Cell> = (plan.poses.iter())
        .map(|pose| place.cell_of(pose.pose.position))
        .collect();
    let frame = search::frame::MapFrame {
        resolution: arena::RESOLUTION,
        origin: arena::ORIGIN,
        height: arena::HEIGHT,
        width: arena::WIDTH,
    };
    let scene = picture::Scene {
        title: "/plan from twinstar ros on a TurtleBot3-style map, the robot's start from /tf"
            .into(),
        obstacles: &obstacles,
        frame: &frame,
        unknown: Some(&unknown),
        grown: None,
        start,
        goal,
        path: &path,
        explored: None,
        smooth: None,
        robot: None,
        costs: None,
    };
    picture::write_png(png, &scene, picture::Options::default()).unwrap();
}

#[test]
fn on_a_turtlebot_map_the_robot_starts_where_tf_puts_it() {
    let port = free_port();
    let ros = Ros::new(port);
    let dir = tempfile::tempdir().unwrap();
    let params = "planner_server:\n  ros__parameters:\n    GridBased:\n      \
                  allow_unknown: false\n      tolerance: 0.0\n      pairs: 1\n";
    let node = Ros::start_node(dir.path(), port, params, &[]);
    let map = ros.publisher::<OccupancyGrid>("/", "map", "nav_msgs", "OccupancyGrid");
    let tf = ros.publisher::<TfMessage>("/", "tf", "tf2_msgs", "TFMessage");
    let tf_static = ros.publisher::<TfMessage>("/", "tf_static", "tf2_msgs", "TFMessage");
    let plans = (ros.subscription::<Path>("/", "plan", "nav_msgs", "Path")).unwrap();
    let place = arena::place();
    let message = place.message(arena::WIDTH, |x, y| match arena::seen(x, y) {
        Seen::Unknown => -1,
        Seen::Free => 0,
        Seen::Occupied => 100,
    });
    let grid = arena_grid();
    // map -> odom as localisation leaves it; odom -> base_link wherever the robot is asked
    // to be in the map.
    let odom = [0.4, -0.3, 0.2];
    let at = |[x, y]: [f64; 2]| {
        let [ox, oy] = unapply(odom, [x, y]);
        transform("odom", "base_link", [ox, oy, 1.0])
    };
    let goal_m = [1.4, 0.9];
    let goal_cell = place.cell_of(Point {
        x: goal_m[0],
        y: goal_m[1],
        z: 0.0,
    });
    let to_goal = ComputePathToPoseGoal {
        goal: ros_msgs::PoseStamped {
            pose: ros_msgs::Pose {
                position: Point {
                    x: goal_m[0],
                    y: goal_m[1],
                    z: 0.0,
                },
                orientation: Quaternion::from_yaw(-0.5),
            },
            header: Header {
                frame_id: "map".into(),
                ..Header::default()
            },
        },
        use_start: false,
        ..ComputePathToPoseGoal::default()
    };
    let robots = [[-1.4, -0.6], [0.9, -0.7], [-0.2, 1.0]];
    let publish = |robot: [f64; 2]| {
        map.publish(message.clone()).unwrap();
        tf_static.publish(transform("map", "odom", odom)).unwrap();
        tf.publish(at(robot)).unwrap();
    };
    ros.until_planned(|| publish(robots[0]), to_goal.clone());
    for robot in robots {
        let robot_cell = place.cell_of(Point {
            x: robot[0],
            y: robot[1],
            z: 0.0,
        });
        assert!(
            grid.is_passable(robot_cell),
            "the test's robot at {robot:?}"
        );
        // The robot moved: plan until the node has heard of it.
        let deadline = Instant::now() + PATIENCE;
        let answer = loop {
            tf.publish(at(robot)).unwrap();
            std::thread::sleep(Duration::from_millis(50));
            let (status, answer) = ros.plan(to_goal.clone());
            assert_eq!(
                status,
                GoalStatusEnum::Succeeded as i8,
                "{}",
                answer.error_msg
            );
            let first = answer.path.poses[0].pose.position;
            if (first.x - robot[0]).hypot(first.y - robot[1]) < 1e-9 {
                break answer;
            }
            assert!(
                Instant::now() < deadline,
                "the robot never moved to {robot:?}"
            );
        };
        let optimum =
            dijkstra(&grid, MoveRules::default(), robot_cell)[oracle::index(&grid, goal_cell)];
        let cost = place.path_cost(&grid, &answer.path, |_| 1.0);
        assert!(
            (cost - optimum).abs() < 1e-9,
            "from {robot:?}: {cost} against {optimum}"
        );
        let poses = &answer.path.poses;
        assert_eq!(place.cell_of(poses[0].pose.position), robot_cell);
        // The path went out on /plan too, as RViz gets it.
        let deadline = Instant::now() + PATIENCE;
        let published = loop {
            match plans.try_take() {
                Ok(Some((path, _))) if path == answer.path => break path,
                Ok(Some(_)) => {}
                _ => std::thread::sleep(Duration::from_millis(10)),
            }
            assert!(Instant::now() < deadline, "the path never came on /plan");
        };
        if robot == robots[0]
            && let Some(png) = std::env::var_os("TWINSTAR_ROS_PICTURE_OUT")
        {
            draw(
                &published,
                robot_cell,
                goal_cell,
                std::path::Path::new(&png),
            );
        }
        let last = poses.last().unwrap().pose;
        assert_eq!(place.cell_of(last.position), goal_cell);
        assert!((last.orientation.yaw() + 0.5).abs() < 1e-9);
        // Each pose faces the next in the map frame (the map's own yaw is not theirs), the
        // first from where the robot stands.
        for pair in poses.windows(2).take(poses.len() - 2) {
            let (a, b) = (pair[0].pose.position, pair[1].pose.position);
            let heading = (b.y - a.y).atan2(b.x - a.x);
            let turn = pair[0].pose.orientation.yaw() - heading;
            assert!(turn.sin().abs() < 1e-9 && turn.cos() > 0.0, "{turn}");
        }
    }
    // A goal in the odom frame is the same place in the map frame.
    let goal_in_odom = unapply(odom, goal_m);
    let mut in_odom = to_goal.clone();
    in_odom.goal.header.frame_id = "odom".into();
    in_odom.goal.pose.position = Point {
        x: goal_in_odom[0],
        y: goal_in_odom[1],
        z: 0.0,
    };
    let (_, answer) = ros.plan(in_odom);
    assert_eq!(answer.error_code, error_code::NONE, "{}", answer.error_msg);
    let end = answer.path.poses.last().unwrap().pose.position;
    let back = apply(odom, goal_in_odom);
    assert!((back[0] - goal_m[0]).hypot(back[1] - goal_m[1]) < 1e-9);
    assert_eq!(place.cell_of(end), goal_cell);
    // Unknown space is closed (allow_unknown: false), and a frame TF does not know fails.
    let mut into_unknown = to_goal.clone();
    into_unknown.goal.pose.position = Point {
        x: -6.0,
        y: 4.0,
        z: 0.0,
    };
    let (_, answer) = ros.plan(into_unknown);
    assert_eq!(
        answer.error_code,
        error_code::GOAL_OCCUPIED,
        "{}",
        answer.error_msg
    );
    let mut lost = to_goal;
    lost.goal.header.frame_id = "camera".into();
    let (_, answer) = ros.plan(lost);
    assert_eq!(
        answer.error_code,
        error_code::TF_ERROR,
        "{}",
        answer.error_msg
    );
    node.signal(libc::SIGTERM);
    assert_eq!(common::code(&node.finish()), 130);
}

/// A Moving AI map's passable cells.
fn read_movingai(text: &str) -> Grid {
    let ((width, height), rows) = common::movingai_rows(text);
    let mut grid = Grid::new(width as u32, height as u32).unwrap();
    for (y, row) in rows.iter().enumerate() {
        for (x, c) in row.bytes().take(width).enumerate() {
            grid.set_passable(Cell::new(x as u32, y as u32), b".GS".contains(&c));
        }
    }
    grid
}

/// Every `step`th scenario of a Moving AI scenario file: start, goal, published optimum.
fn scenarios(text: &str, step: usize) -> Vec<(Cell, Cell, f64)> {
    (text.lines().skip(1).step_by(step))
        .map(|line| {
            let words: Vec<&str> = line.split_whitespace().collect();
            let number = |i: usize| -> u32 { words[i].parse().unwrap() };
            let start = Cell::new(number(4), number(5));
            let goal = Cell::new(number(6), number(7));
            (start, goal, words[8].parse().unwrap())
        })
        .collect()
}

#[test]
fn a_moving_ai_map_as_an_occupancy_grid_gets_the_optima_and_the_in_process_paths() {
    let Some((map_file, scen_file)) = common::movingai_files("Berlin_1_256.map") else {
        return;
    };
    let grid = read_movingai(&std::fs::read_to_string(&map_file).unwrap());
    let queries = scenarios(&std::fs::read_to_string(&scen_file).unwrap(), 23);
    assert!(queries.len() > 30, "{} scenarios", queries.len());
    let place = Place::test(grid.height());
    let message = occupancy(&grid);
    let goal = |start: Cell, goal: Cell| ComputePathToPoseGoal {
        goal: place.pose_at(goal, 0.0),
        start: place.pose_at(start, 0.0),
        planner_id: String::new(),
        use_start: true,
    };
    // The same queries in process, by `twinstar serve` on the map file.
    let mut serve = common::Run::serve(&[
        "--map",
        map_file.to_str().unwrap(),
        "--mode",
        "inproc",
        "--engine",
        "jps+",
        "--paths",
    ]);
    let in_process: Vec<Vec<Cell>> = (queries.iter())
        .map(|(s, g, _)| {
            let answer = serve.ask(&format!("{} {} {} {}", s.x, s.y, g.x, g.y));
            let path = answer["path"].as_array().expect("a path");
            (path.iter())
                .map(|c| Cell::new(c[0].as_u64().unwrap() as u32, c[1].as_u64().unwrap() as u32))
                .collect()
        })
        .collect();
    serve.close_input();
    assert_eq!(common::code(&serve.finish()), 0);
    // In the node's process (pairs 0) the paths are serve's, cell for cell; through a pair
    // they are optimal.
    for pairs in [0, 1] {
        let port = free_port();
        let ros = Ros::new(port);
        let dir = tempfile::tempdir().unwrap();
        let params = format!(
            "planner_server:\n  ros__parameters:\n    GridBased:\n      engine: jps+\n      \
             tolerance: 0.0\n      pairs: {pairs}\n"
        );
        let node = Ros::start_node(dir.path(), port, &params, &[]);
        let map = ros.publisher::<OccupancyGrid>("/", "map", "nav_msgs", "OccupancyGrid");
        let (s, g, _) = queries[0];
        ros.until_planned(|| map.publish(message.clone()).unwrap(), goal(s, g));
        for ((start, end, optimum), cells) in queries.iter().zip(&in_process) {
            let (status, answer) = ros.plan(goal(*start, *end));
            assert_eq!(
                status,
                GoalStatusEnum::Succeeded as i8,
                "{}",
                answer.error_msg
            );
            let cost = place.path_cost(&grid, &answer.path, |_| 1.0);
            assert!(
                (cost - optimum).abs() < 1e-6,
                "{pairs} pairs, {start} to {end}: {cost} against the published {optimum}"
            );
            if pairs == 0 {
                let got: Vec<Cell> = (answer.path.poses.iter())
                    .map(|p| place.cell_of(p.pose.position))
                    .collect();
                assert_eq!(&got, cells, "{start} to {end}");
            }
        }
        node.signal(libc::SIGTERM);
        assert_eq!(common::code(&node.finish()), 130);
    }
}

#[test]
fn with_smoothing_on_the_plan_is_the_robots_smooth_path() {
    let port = free_port();
    let ros = Ros::new(port);
    let dir = tempfile::tempdir().unwrap();
    let radius = 0.105;
    let params = format!(
        "planner_server:\n  ros__parameters:\n    GridBased:\n      allow_unknown: false\n      \
         robot_radius: {radius}\n      smoothing: true\n"
    );
    let node = Ros::start_node(dir.path(), port, &params, &[]);
    let map = ros.publisher::<OccupancyGrid>("/", "map", "nav_msgs", "OccupancyGrid");
    let place = arena::place();
    let message = place.message(arena::WIDTH, |x, y| match arena::seen(x, y) {
        Seen::Unknown => -1,
        Seen::Free => 0,
        Seen::Occupied => 100,
    });
    let at = |[x, y]: [f64; 2], yaw: f64| ros_msgs::PoseStamped {
        header: Header {
            frame_id: "map".into(),
            ..Header::default()
        },
        pose: ros_msgs::Pose {
            position: Point { x, y, z: 0.0 },
            orientation: Quaternion::from_yaw(yaw),
        },
    };
    let (start, end) = ([-1.4, -0.6], [1.4, 0.9]);
    let goal = ComputePathToPoseGoal {
        goal: at(end, 0.4),
        start: at(start, 0.0),
        planner_id: String::new(),
        use_start: true,
    };
    ros.until_planned(|| map.publish(message.clone()).unwrap(), goal.clone());
    let (status, answer) = ros.plan(goal);
    assert_eq!(
        status,
        GoalStatusEnum::Succeeded as i8,
        "{}",
        answer.error_msg
    );
    let poses = &answer.path.poses;
    let cell = arena::RESOLUTION;
    let near = |p: Point, q: [f64; 2]| (p.x - q[0]).hypot(p.y - q[1]) < cell;
    assert!(near(poses[0].pose.position, start) && near(poses.last().unwrap().pose.position, end));
    // Dense, clear of every obstacle by the robot's radius, each pose facing along the curve.
    let occupied: Vec<Cell> = (0..arena::HEIGHT)
        .flat_map(|y| (0..arena::WIDTH).map(move |x| Cell::new(x, y)))
        .filter(|c| arena::seen(c.x, c.y) == Seen::Occupied)
        .collect();
    for pair in poses.windows(2) {
        let (a, b) = (pair[0].pose, pair[1].pose);
        let (dx, dy) = (b.position.x - a.position.x, b.position.y - a.position.y);
        assert!(
            dx.hypot(dy) <= cell,
            "{dx} {dy}: samples a cell apart at most"
        );
        if dx.hypot(dy) > 1e-6 {
            let turn = a.orientation.yaw() - dy.atan2(dx);
            assert!(turn.sin().abs() < 0.2 && turn.cos() > 0.0, "{turn}");
        }
    }
    for pose in poses {
        let [x, y] = place.local(pose.pose.position);
        let clearance = (occupied.iter())
            .map(|c| {
                let dx = (f64::from(c.x) - x).max(x - f64::from(c.x + 1)).max(0.0);
                let dy = (f64::from(c.y) - y).max(y - f64::from(c.y + 1)).max(0.0);
                dx.hypot(dy) * cell
            })
            .fold(f64::INFINITY, f64::min);
        assert!(clearance >= radius - 1e-9, "{clearance} m at {x}, {y}");
    }
    let last = poses.last().unwrap().pose.orientation.yaw();
    assert!((last - 0.4).abs() < 1e-9);
    node.signal(libc::SIGTERM);
    assert_eq!(common::code(&node.finish()), 130);
}
