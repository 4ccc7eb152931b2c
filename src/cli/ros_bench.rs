//! `twinstar ros-bench`: the ROS 2 node's latency on loopback, measured by a ROS client in
//! this process against `twinstar ros` in another, joined only by zenoh over TCP on
//! 127.0.0.1: `compute_path_to_pose` round trips of a short query (and what they add to the
//! planning time the results report), and the time from publishing a costmap update to the
//! first answer planned on it.

use crate::exit::Exit;
use anyhow::{Context, bail};
use clap::Args;
use ros_msgs::jazzy::{ComputePathToPoseGoal, error_code};
use ros_msgs::{Header, MapMetaData, OccupancyGrid, OccupancyGridUpdate, Point, Pose, PoseStamped};
use ros_node::planning::version_named;
use ros_node::{Endpoints, PlannerClient};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The costmap timed on: open, with a wall to go round.
const SIDE: u32 = 200;
const RESOLUTION: f32 = 0.05;
/// How long the node may take to start and take the costmap.
const STARTUP: Duration = Duration::from_secs(60);
/// How long one update may take to be planned on.
const UPDATE_PATIENCE: Duration = Duration::from_secs(5);

#[derive(Debug, Args)]
pub struct RosBenchArgs {
    /// Goals to time (a short query each).
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    goals: u64,
    /// Costmap updates to time.
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    updates: u64,
    /// Print the figures as one JSON object.
    #[arg(long)]
    json: bool,
}

/// The node under test, ended when dropped.
struct NodeProcess(Child);

impl Drop for NodeProcess {
    fn drop(&mut self) {
        // SAFETY: kill has no memory preconditions; the pid is our own child, not yet reaped.
        unsafe {
            libc::kill(self.0.id() as i32, libc::SIGTERM);
        }
        let _ = self.0.wait();
    }
}

pub fn run(args: RosBenchArgs) -> anyhow::Result<Exit> {
    let port = std::net::TcpListener::bind("127.0.0.1:0")?
        .local_addr()?
        .port();
    let endpoints = Endpoints {
        mode: "peer".into(),
        listen: vec![format!("tcp/127.0.0.1:{port}")],
        connect: Vec::new(),
    };
    let client = PlannerClient::open("twinstar_ros_bench", &endpoints)?;
    let exe = std::env::current_exe().context("the executable's path")?;
    let child = Command::new(exe)
        .args(["ros", "--costmap-topic", "/global_costmap/costmap"])
        .args(["--zenoh-connect", &format!("tcp/127.0.0.1:{port}")])
        .stdin(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .context("start `twinstar ros`")?;
    let _node = NodeProcess(child);
    let costmap = client.publisher::<OccupancyGrid>(
        "/global_costmap",
        "costmap",
        "nav_msgs",
        "OccupancyGrid",
    )?;
    let updates = client.publisher::<OccupancyGridUpdate>(
        "/global_costmap",
        "costmap_updates",
        "map_msgs",
        "OccupancyGridUpdate",
    )?;
    let short = goal((10, 10), (11, 11));
    let started = Instant::now();
    let mut version = loop {
        costmap
            .publish(costmap_message())
            .map_err(|e| anyhow::anyhow!("publish the costmap: {e}"))?;
        std::thread::sleep(Duration::from_millis(100));
        if let Some((_, answer)) = client.plan(short.clone())?
            && answer.error_code == error_code::NONE
        {
            break version_named(&answer.error_msg).context("the answer's map version")?;
        }
        if started.elapsed() > STARTUP {
            bail!("the node did not plan on the costmap within {STARTUP:?}");
        }
    };
    // Let the last copies of the costmap arrive before updates are counted.
    std::thread::sleep(Duration::from_millis(500));
    let (_, answer) = client
        .plan(short.clone())?
        .context("the node refused a goal")?;
    version = version_named(&answer.error_msg).unwrap_or(version);
    let mut round_trips = Vec::new();
    let mut added = Vec::new();
    for _ in 0..args.goals {
        let sent = Instant::now();
        let (_, answer) = client
            .plan(short.clone())?
            .context("the node refused a goal")?;
        let round_trip = sent.elapsed();
        if answer.error_code != error_code::NONE {
            bail!("a short goal failed: {}", answer.error_msg);
        }
        let planning = Duration::new(
            answer.planning_time.sec as u64,
            answer.planning_time.nanosec,
        );
        round_trips.push(round_trip);
        added.push(round_trip.saturating_sub(planning));
    }
    let mut to_answer = Vec::new();
    for k in 0..args.updates {
        // A cell far from the query, lethal then free again.
        let value = if k % 2 == 0 { 100 } else { 0 };
        let update = OccupancyGridUpdate {
            x: 150,
            y: 150,
            width: 1,
            height: 1,
            data: vec![value],
            ..OccupancyGridUpdate::default()
        };
        version += 1;
        let sent = Instant::now();
        updates
            .publish(update)
            .map_err(|e| anyhow::anyhow!("publish an update: {e}"))?;
        loop {
            let (_, answer) = client
                .plan(short.clone())?
                .context("the node refused a goal")?;
            if version_named(&answer.error_msg).is_some_and(|v| v >= version) {
                to_answer.push(sent.elapsed());
                break;
            }
            if sent.elapsed() > UPDATE_PATIENCE {
                bail!("update {k} was not planned on within {UPDATE_PATIENCE:?}");
            }
        }
    }
    report(&args, &mut round_trips, &mut added, &mut to_answer);
    Ok(Exit::Success)
}

fn report(
    args: &RosBenchArgs,
    round_trips: &mut [Duration],
    added: &mut [Duration],
    to_answer: &mut [Duration],
) {
    let us = |d: Duration| d.as_secs_f64() * 1e6;
    let quantiles = |values: &mut [Duration]| {
        values.sort_unstable();
        let at = |q: f64| us(values[((values.len() - 1) as f64 * q).round() as usize]);
        [at(0.5), at(0.99)]
    };
    let [trip_p50, trip_p99] = quantiles(round_trips);
    let [added_p50, added_p99] = quantiles(added);
    let [update_p50, update_p99] = quantiles(to_answer);
    if args.json {
        let json = serde_json::json!({
            "goals": args.goals,
            "round_trip_us": {"p50": trip_p50, "p99": trip_p99},
            "added_to_planning_us": {"p50": added_p50, "p99": added_p99},
            "updates": args.updates,
            "update_to_answer_us": {"p50": update_p50, "p99": update_p99},
        });
        println!("{json}");
        return;
    }
    println!(
        "compute_path_to_pose, {} short goals: round trip p50 {trip_p50:.0} us, p99 {trip_p99:.0} us",
        args.goals
    );
    println!("  added to the planning time: p50 {added_p50:.0} us, p99 {added_p99:.0} us");
    println!(
        "costmap update to the first answer on it, {} updates: p50 {update_p50:.0} us, p99 {update_p99:.0} us",
        args.updates
    );
}

/// A costmap of [`SIDE`] cells a side, free but for a lethal wall with a gap.
fn costmap_message() -> OccupancyGrid {
    let data = (0..SIDE * SIDE)
        .map(|i| {
            let (x, y) = (i % SIDE, i / SIDE);
            if x == SIDE / 2 && y > 10 { 100 } else { 0 }
        })
        .collect();
    OccupancyGrid {
        header: Header {
            frame_id: "map".into(),
            ..Header::default()
        },
        info: MapMetaData {
            resolution: RESOLUTION,
            width: SIDE,
            height: SIDE,
            ..MapMetaData::default()
        },
        data,
    }
}

/// A goal between two cells, counted from the costmap's origin (ROS's rows).
fn goal(start: (u32, u32), end: (u32, u32)) -> ComputePathToPoseGoal {
    let pose = |(x, y): (u32, u32)| PoseStamped {
        header: Header {
            frame_id: "map".into(),
            ..Header::default()
        },
        pose: Pose {
            position: Point {
                x: (f64::from(x) + 0.5) * f64::from(RESOLUTION),
                y: (f64::from(y) + 0.5) * f64::from(RESOLUTION),
                z: 0.0,
            },
            ..Pose::default()
        },
    };
    ComputePathToPoseGoal {
        goal: pose(end),
        start: pose(start),
        planner_id: String::new(),
        use_start: true,
    }
}
