//! `twinstar ros` as a ROS 2 node would meet it: a client on ros2-client over zenoh (a peer
//! on 127.0.0.1, multicast scouting off, as two hosts joined only by TCP would be) publishes
//! a map as map_server or a costmap as nav2 does and sends nav2's goals. Every path is checked
//! move by move against a Dijkstra on the map version it was planned on, in the map frame;
//! every refusal has nav2's error code.

mod common;

use common::ros::*;
use oracle::{dijkstra, move_cost, weighted_dijkstra};
use ros_msgs::jazzy::{ComputePathThroughPosesGoal, ComputePathToPoseGoal, error_code};
use ros_msgs::{OccupancyGrid, OccupancyGridUpdate};
use ros2_client::action_msgs::GoalStatusEnum;
use search::{Cell, Grid, MoveRules};

#[test]
fn a_ros_client_gets_nav2s_answers_checked_against_dijkstra() {
    let port = free_port();
    let ros = Ros::new(port);
    let dir = tempfile::tempdir().unwrap();
    let params = "planner_server:\n  ros__parameters:\n    planner_plugins: [\"GridBased\"]\n    \
                  GridBased:\n      plugin: nav2_navfn_planner::NavfnPlanner\n      tolerance: 0.0\n      \
                  pairs: 1\n";
    let node = Ros::start_node(dir.path(), port, params, &[]);
    let map = ros.publisher::<OccupancyGrid>("/", "map", "nav_msgs", "OccupancyGrid");
    let grid = test_map();
    let place = Place::test(grid.height());
    let goal = |start: Cell, goal: Cell| ComputePathToPoseGoal {
        goal: place.pose_at(goal, 0.7),
        start: place.pose_at(start, 0.0),
        planner_id: String::new(),
        use_start: true,
    };
    // The node takes the map when it hears it.
    let publish = || map.publish(occupancy(&grid)).unwrap();
    ros.until_planned(publish, goal(Cell::new(1, 1), Cell::new(2, 2)));
    let rules = MoveRules::default();
    let pairs = [
        (Cell::new(2, 2), Cell::new(57, 38)),
        (Cell::new(10, 35), Cell::new(30, 5)),
        (Cell::new(59, 0), Cell::new(0, 39)),
        (Cell::new(25, 25), Cell::new(26, 26)),
    ];
    for (start, end) in pairs {
        let (status, answer) = ros.plan(goal(start, end));
        assert_eq!(status, GoalStatusEnum::Succeeded as i8, "{answer:?}");
        assert_eq!(answer.error_code, error_code::NONE, "{}", answer.error_msg);
        let distances = dijkstra(&grid, rules, start);
        let optimum = distances[oracle::index(&grid, end)];
        let cost = place.path_cost(&grid, &answer.path, |_| 1.0);
        assert!(
            (cost - optimum).abs() < 1e-9,
            "{start} to {end}: {cost} against {optimum}"
        );
        let path = &answer.path;
        assert_eq!(path.header.frame_id, "map");
        assert_eq!(place.cell_of(path.poses[0].pose.position), start);
        let last = path.poses.last().unwrap();
        assert_eq!(place.cell_of(last.pose.position), end);
        assert!(
            (last.pose.orientation.yaw() - 0.7).abs() < 1e-9,
            "the goal's orientation"
        );
    }
    // Refusals, each with nav2's code.
    let outside = Cell::new(70, 10);
    let blocked = Cell::new(20, 10);
    let closed_room = Cell::new(54, 3);
    let cases = [
        (
            goal(outside, Cell::new(1, 1)),
            error_code::START_OUTSIDE_MAP,
        ),
        (goal(Cell::new(1, 1), outside), error_code::GOAL_OUTSIDE_MAP),
        (goal(blocked, Cell::new(1, 1)), error_code::START_OCCUPIED),
        (goal(Cell::new(1, 1), blocked), error_code::GOAL_OCCUPIED),
        (
            goal(Cell::new(1, 1), closed_room),
            error_code::NO_VALID_PATH,
        ),
        (
            ComputePathToPoseGoal {
                planner_id: "SmacPlanner".into(),
                ..goal(Cell::new(1, 1), Cell::new(2, 2))
            },
            error_code::INVALID_PLANNER,
        ),
    ];
    for (request, code) in cases {
        let (status, answer) = ros.plan(request);
        assert_eq!(status, GoalStatusEnum::Aborted as i8);
        assert_eq!(answer.error_code, code, "{}", answer.error_msg);
        assert!(answer.path.poses.is_empty());
    }
    // Through poses: legs joined, each optimal.
    let stops = [Cell::new(30, 2), Cell::new(45, 35)];
    let (id, accepted) = (ros.through_poses)
        .send_goal(ComputePathThroughPosesGoal {
            goals: stops.iter().map(|&c| place.pose_at(c, 0.0)).collect(),
            start: place.pose_at(Cell::new(2, 2), 0.0),
            planner_id: String::new(),
            use_start: true,
        })
        .unwrap();
    assert!(accepted);
    let (_, answer) = ros.through_poses.get_result(id).unwrap();
    assert_eq!(answer.error_code, error_code::NONE, "{}", answer.error_msg);
    let legs = dijkstra(&grid, rules, Cell::new(2, 2))[oracle::index(&grid, stops[0])]
        + dijkstra(&grid, rules, stops[0])[oracle::index(&grid, stops[1])];
    assert!((place.path_cost(&grid, &answer.path, |_| 1.0) - legs).abs() < 1e-9);
    let (id, _) = (ros.through_poses)
        .send_goal(ComputePathThroughPosesGoal::default())
        .unwrap();
    let (_, empty) = ros.through_poses.get_result(id).unwrap();
    assert_eq!(empty.error_code, error_code::NO_VIAPOINTS_GIVEN);
    node.signal(libc::SIGTERM);
    let output = node.finish();
    assert_eq!(common::code(&output), 130, "{}", common::stderr(&output));
}

/// The costmap of the second test (twinstar's rows): a wall of lethal cells with a gap, an
/// inscribed band beside it, unknown cells (free at no cost: `allow_unknown`), and costs of
/// every size elsewhere.
fn costmap_values(width: u32, height: u32) -> Vec<u8> {
    let mut values = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            values.push(match (x, y) {
                (15, 0..=21) => 254,
                (16, 0..=21) => 253,
                (30..=32, 10..=12) => 255,
                _ => ((x * 37 + y * 91) % 253) as u8,
            });
        }
    }
    values
}

/// The weighted optimum from `start` to `goal` on nav2 costmap `values` as the node reads
/// them back (253 and 254 closed, 255 free at no cost, a cost weighing `1 + w c / 252`).
fn costmap_optimum(values: &[u8], width: u32, height: u32, start: Cell, goal: Cell) -> (f64, Grid) {
    let mut grid = Grid::new(width, height).unwrap();
    for (i, &value) in values.iter().enumerate() {
        let closed = matches!(value, 253 | 254);
        grid.set_passable(Cell::new(i as u32 % width, i as u32 / width), !closed);
    }
    let factor = cost_factor(values, width);
    let distances = weighted_dijkstra(
        &grid,
        MoveRules::default(),
        start,
        move_cost(&grid, &factor),
    );
    (distances[oracle::index(&grid, goal)], grid)
}

fn cost_factor(values: &[u8], width: u32) -> impl Fn(Cell) -> f64 + '_ {
    move |c: Cell| {
        let cost = match values[(c.y * width + c.x) as usize] {
            255 => 0,
            value => read_back(value),
        };
        1.0 + 2.0 * f64::from(cost) / 252.0
    }
}

/// The map version an answer names.
fn version_of(message: &str) -> u64 {
    ros_node::planning::version_named(message).unwrap_or_else(|| panic!("{message:?}"))
}

#[test]
fn costmap_updates_while_goals_run_are_planned_on_version_by_version() {
    let (width, height) = (40, 30);
    let place = Place::test(height);
    let port = free_port();
    let ros = Ros::new(port);
    let dir = tempfile::tempdir().unwrap();
    let params = "planner_server:\n  ros__parameters:\n    GridBased:\n      pairs: 1\n      \
                  cost_weight: 2.0\n";
    let node = Ros::start_node(
        dir.path(),
        port,
        params,
        &["--costmap-topic", "/global_costmap/costmap"],
    );
    let costmap =
        ros.publisher::<OccupancyGrid>("/global_costmap", "costmap", "nav_msgs", "OccupancyGrid");
    let updates = ros.publisher::<OccupancyGridUpdate>(
        "/global_costmap",
        "costmap_updates",
        "map_msgs",
        "OccupancyGridUpdate",
    );
    let mut values = costmap_values(width, height);
    let message =
        |values: &[u8]| place.message(width, |x, y| published(values[(y * width + x) as usize]));
    let goal = |start: Cell, goal: Cell| ComputePathToPoseGoal {
        goal: place.pose_at(goal, 0.0),
        start: place.pose_at(start, 0.0),
        planner_id: String::new(),
        use_start: true,
    };
    let (start, end) = (Cell::new(2, 5), Cell::new(36, 8));
    ros.until_planned(
        || costmap.publish(message(&values)).unwrap(),
        goal(start, end),
    );
    // Let the last copies of the whole map arrive: then each update is the next version.
    std::thread::sleep(std::time::Duration::from_millis(500));
    let (_, first) = ros.plan(goal(start, end));
    let base = version_of(&first.error_msg);
    let mut versions = vec![(base, values.clone())];
    for k in 1..=6u32 {
        // An update of a rectangle, as nav2 sends it: rows from its bottom up.
        let (x, y, w, h) = (4 * k, 3 + 2 * k, 6 + k, 5);
        let cost = |i: u32, j: u32| -> u8 {
            match (i + j + k) % 5 {
                0 => 254,
                _ => ((i * 53 + j * 17 + k * 29) % 253) as u8,
            }
        };
        for j in 0..h {
            for i in 0..w {
                values[((y + j) * width + x + i) as usize] = cost(x + i, y + j);
            }
        }
        let data = (0..h)
            .rev()
            .flat_map(|j| (0..w).map(move |i| (i, j)))
            .map(|(i, j)| published(cost(x + i, y + j)))
            .collect();
        let update = OccupancyGridUpdate {
            x: x as i32,
            y: (height - y - h) as i32,
            width: w,
            height: h,
            data,
            ..OccupancyGridUpdate::default()
        };
        updates.publish(update).unwrap();
        versions.push((base + u64::from(k), values.clone()));
        // Goals while the update travels, until one is planned on it: each names the version
        // it used and is optimal on it.
        let latest = base + u64::from(k);
        let deadline = std::time::Instant::now() + PATIENCE;
        let mut on_update = 0;
        while on_update < 3 {
            assert!(
                std::time::Instant::now() < deadline,
                "update {k} was never planned on"
            );
            let (status, answer) = ros.plan(goal(start, end));
            let version = version_of(&answer.error_msg);
            let (_, seen) = (versions.iter())
                .find(|(v, _)| *v == version)
                .unwrap_or_else(|| panic!("version {version} after update {k}"));
            let (optimum, grid) = costmap_optimum(seen, width, height, start, end);
            assert_eq!(
                status,
                GoalStatusEnum::Succeeded as i8,
                "{}",
                answer.error_msg
            );
            let cost = place.path_cost(&grid, &answer.path, cost_factor(seen, width));
            assert!(
                (cost - optimum).abs() < 1e-9 * optimum,
                "version {version}: {cost} against {optimum}"
            );
            on_update += usize::from(version == latest);
        }
    }
    node.signal(libc::SIGTERM);
    let output = node.finish();
    assert_eq!(common::code(&output), 130, "{}", common::stderr(&output));
}

#[test]
fn a_goal_past_its_time_limit_fails_with_timeout() {
    let port = free_port();
    let ros = Ros::new(port);
    let dir = tempfile::tempdir().unwrap();
    let params = "planner_server:\n  ros__parameters:\n    GridBased:\n      engine: astar\n      \
                  max_planning_time: 0.000001\n";
    let node = Ros::start_node(dir.path(), port, params, &[]);
    let map = ros.publisher::<OccupancyGrid>("/", "map", "nav_msgs", "OccupancyGrid");
    // A long wall: A* fills the pocket before it goes round, thousands of expansions.
    let (width, height) = (200, 200);
    let place = Place::test(height);
    let message = place.message(width, |x, y| if x == 100 && y > 4 { 100 } else { 0 });
    let far = ComputePathToPoseGoal {
        goal: place.pose_at(Cell::new(190, 190), 0.0),
        start: place.pose_at(Cell::new(10, 190), 0.0),
        planner_id: String::new(),
        use_start: true,
    };
    let deadline = std::time::Instant::now() + PATIENCE;
    let answer = loop {
        map.publish(message.clone()).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(100));
        let (_, answer) = ros.plan(far.clone());
        if answer.error_code != error_code::UNKNOWN {
            break answer;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "the node never took the map"
        );
    };
    assert_eq!(
        answer.error_code,
        error_code::TIMEOUT,
        "{}",
        answer.error_msg
    );
    node.signal(libc::SIGTERM);
    assert_eq!(common::code(&node.finish()), 130);
}

/// Seconds of a ROS duration.
fn seconds(duration: &ros_msgs::Duration) -> f64 {
    f64::from(duration.sec) + f64::from(duration.nanosec) * 1e-9
}

#[test]
fn a_goal_canceled_while_it_is_planned_ends_canceled_and_its_search_stops() {
    // A long wall with a gap at the top: A* fills the pocket before it goes round.
    let (width, height) = (600, 600);
    let place = Place::test(height);
    let message = place.message(width, |x, y| if x == 300 && y > 4 { 100 } else { 0 });
    let goal = |start: Cell, goal: Cell| ComputePathToPoseGoal {
        goal: place.pose_at(goal, 0.0),
        start: place.pose_at(start, 0.0),
        planner_id: String::new(),
        use_start: true,
    };
    let far = goal(Cell::new(10, 590), Cell::new(590, 590));
    let near = goal(Cell::new(10, 590), Cell::new(12, 590));
    // In the node's process, and in a group: the coordinator's own search (or a pair's try),
    // and a pair's search (`inline: 0` sends every goal to the pair).
    for (pairs, inline) in [(0, ""), (1, ""), (1, "\n      inline: 0")] {
        let port = free_port();
        let ros = Ros::new(port);
        let dir = tempfile::tempdir().unwrap();
        let params = format!(
            "planner_server:\n  ros__parameters:\n    GridBased:\n      engine: astar\n      \
             pairs: {pairs}{inline}\n      max_planning_time: 600.0\n"
        );
        let node = Ros::start_node(dir.path(), port, &params, &[]);
        let map = ros.publisher::<OccupancyGrid>("/", "map", "nav_msgs", "OccupancyGrid");
        ros.until_planned(|| map.publish(message.clone()).unwrap(), near.clone());
        let (status, whole) = ros.plan(far.clone());
        assert_eq!(
            status,
            GoalStatusEnum::Succeeded as i8,
            "{}",
            whole.error_msg
        );
        let (id, accepted) = ros.to_pose.send_goal(far.clone()).unwrap();
        assert!(accepted);
        let response = ros.to_pose.cancel_goal(id).unwrap();
        assert_eq!(
            response.return_code,
            ros2_client::action_msgs::CancelGoalResponseEnum::None
        );
        assert_eq!(response.goals_canceling.len(), 1);
        assert_eq!(response.goals_canceling[0].goal_id, id);
        let (status, canceled) = ros.to_pose.get_result(id).unwrap();
        ros.drain();
        assert_eq!(
            status,
            GoalStatusEnum::Canceled as i8,
            "{pairs} pairs{inline}"
        );
        assert!(canceled.path.poses.is_empty());
        // It stopped well before the whole search would have ended.
        let (stopped, searched) = (
            seconds(&canceled.planning_time),
            seconds(&whole.planning_time),
        );
        assert!(
            stopped < searched / 2.0,
            "{pairs} pairs{inline}: canceled after {stopped} s, the whole search takes {searched} s"
        );
        // The next goal runs to its end, and a goal that has ended cannot be canceled.
        let (status, answer) = ros.plan(near.clone());
        assert_eq!(
            status,
            GoalStatusEnum::Succeeded as i8,
            "{}",
            answer.error_msg
        );
        let again = ros.to_pose.cancel_goal(id).unwrap();
        assert_eq!(
            again.return_code,
            ros2_client::action_msgs::CancelGoalResponseEnum::GoalTerminated
        );
        node.signal(libc::SIGTERM);
        assert_eq!(common::code(&node.finish()), 130);
    }
}
