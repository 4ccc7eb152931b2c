//! What the node plans on and how a goal becomes a result, without ROS I/O: map topics
//! make map versions (a whole map builds the planner's map, an update patches it in place,
//! as the iceoryx2 server's patches do), and a goal's poses become cells, a path and nav2's
//! error codes.

use crate::params::NodeParams;
use costmap::Inflation;
use maps::rosmap::MapFrame;
use nav2_bridge::{BridgeError, MapTopic, Planar, TopicMap, along_cells, path_message};
use planner::planning_map::{CostSources, Costs, MapSpec};
use planner::{Cancel, PlanError, Planner, Settings};
use ros_msgs::jazzy::{ComputePathToPoseResult, error_code};
use ros_msgs::{Duration, Header, OccupancyGrid, OccupancyGridUpdate, Path, Pose};
use search::{Cell, Grid, QueryError, Rect};
use server::ServedMap;
use smoothing::Robot;
use smoothing::costs::{CostAware, DEFAULT_TOLERANCE};
use std::time::Instant;
use twinstar_api::{CellState, MapPatch};

/// The map frame of nav2's defaults (`global_frame: map`).
const DEFAULT_FRAME: &str = "map";

/// nav2's values of lethal and unknown cells.
const LETHAL: u8 = 254;
const UNKNOWN: u8 = 255;

/// Makes the planner of a new map (in process or a group, as the binary's options say).
pub type MakePlanner = Box<dyn FnMut(&ServedMap) -> Result<Box<dyn Planner>, PlanError> + Send>;

#[derive(Debug, thiserror::Error)]
pub enum MapError {
    #[error(transparent)]
    Message(#[from] BridgeError),
    #[error("an update arrived before any map")]
    NoMap,
    #[error("the update does not apply: {0}")]
    Patch(String),
    #[error("the map cannot be planned on: {0}")]
    Build(String),
    #[error(transparent)]
    Planner(#[from] PlanError),
}

/// The map now planned on.
struct Current {
    version: u64,
    frame: MapFrame,
    frame_id: String,
    topic: MapTopic,
    /// How an occupancy map is grown and weighed for the robot at its resolution (a
    /// costmap is planned on as it is).
    spec: MapSpec,
    map: ServedMap,
    planner: Box<dyn Planner>,
}

/// The node's maps and planner.
pub struct Planning {
    params: NodeParams,
    settings: Settings,
    make: MakePlanner,
    /// Every planner made gives up its query when it is raised.
    cancel: Cancel,
    current: Option<Current>,
}

/// A goal's path, and the map version it was planned on.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    pub path: Path,
    pub version: u64,
}

/// A leg's failure: nav2's code (as `compute_path_to_pose` numbers it) and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Refusal {
    pub code: u16,
    pub message: String,
}

impl Refusal {
    pub fn new(code: u16, message: impl Into<String>) -> Self {
        Self {
            code,
            message: message.into(),
        }
    }
}

impl Planning {
    pub fn new(params: NodeParams, settings: Settings, make: MakePlanner, cancel: Cancel) -> Self {
        Self {
            params,
            settings,
            make,
            cancel,
            current: None,
        }
    }

    pub fn params(&self) -> &NodeParams {
        &self.params
    }

    /// The frame the map now planned on lies in (its message's `header.frame_id`; `map`
    /// before any map, or for a map that names none): goals and the robot are placed in it.
    pub fn frame_id(&self) -> &str {
        match &self.current {
            Some(current) if !current.frame_id.is_empty() => &current.frame_id,
            _ => DEFAULT_FRAME,
        }
    }

    /// The version planned on now (each map or update makes the next), if any.
    pub fn version(&self) -> Option<u64> {
        self.current.as_ref().map(|current| current.version)
    }

    /// Takes a whole map from `topic`: the planner plans on it from now on.
    pub fn take_map(&mut self, message: &OccupancyGrid, topic: MapTopic) -> Result<u64, MapError> {
        let TopicMap { frame, values } = nav2_bridge::read_map(message, topic)?;
        let spec = spec_for(&self.params, frame.resolution);
        let map = self.served(&frame, values, topic, &spec)?;
        let version = self.version().map_or(1, |version| version + 1);
        let planner = match self.current.take() {
            Some(mut current)
                if (current.frame.width, current.frame.height) == (frame.width, frame.height) =>
            {
                let whole = Rect::new(0, 0, frame.width, frame.height);
                let planning = &map.planning;
                current
                    .planner
                    .update_map(&planning.grid, planning.costs.as_ref(), whole)?;
                current.planner
            }
            _ => {
                let mut planner = (self.make)(&map)?;
                planner.cancel_with(self.cancel.clone());
                planner
            }
        };
        self.current = Some(Current {
            version,
            frame,
            frame_id: message.header.frame_id.clone(),
            topic,
            spec,
            map,
            planner,
        });
        Ok(version)
    }

    fn served(
        &self,
        frame: &MapFrame,
        values: Vec<u8>,
        topic: MapTopic,
        spec: &MapSpec,
    ) -> Result<ServedMap, MapError> {
        let (width, height) = (frame.width, frame.height);
        let unknown_free = self.params.allow_unknown;
        if topic == MapTopic::Costmap {
            let split = costmap::split_costmap(width, height, &values, unknown_free)
                .map_err(|e| MapError::Build(e.to_string()))?;
            return Ok(ServedMap::costmap(
                values,
                unknown_free,
                split,
                self.params.cost_weight,
            ));
        }
        let mut obstacles = Grid::new(width, height).map_err(|e| MapError::Build(e.to_string()))?;
        for (i, &value) in values.iter().enumerate() {
            let cell = Cell::new(i as u32 % width, i as u32 / width);
            obstacles.set_passable(cell, value == 0 || (value == UNKNOWN && unknown_free));
        }
        let unknown = values.iter().map(|&value| value == UNKNOWN).collect();
        let planning = spec
            .build(&obstacles)
            .map_err(|e| MapError::Build(e.to_string()))?;
        Ok(ServedMap::occupancy(obstacles, Some(unknown), planning))
    }

    /// Takes an update of the map now planned on, in place.
    pub fn take_update(&mut self, update: &OccupancyGridUpdate) -> Result<u64, MapError> {
        let current = self.current.as_mut().ok_or(MapError::NoMap)?;
        let (rect, values) = nav2_bridge::read_update(update, &current.frame, current.topic)?;
        let version = current.version + 1;
        let (patch, bytes) = match current.topic {
            MapTopic::Costmap => (
                MapPatch::costs(version, rect.x, rect.y, rect.width, rect.height),
                values,
            ),
            MapTopic::Occupancy => {
                let blocked =
                    |value: u8| value == LETHAL || (value == UNKNOWN && !self.params.allow_unknown);
                let cells = (values.iter())
                    .map(|&value| match blocked(value) {
                        true => CellState::Blocked as u8,
                        false => CellState::Free as u8,
                    })
                    .collect();
                (
                    MapPatch::cells(version, rect.x, rect.y, rect.width, rect.height),
                    cells,
                )
            }
        };
        current.map.check(&patch, &bytes).map_err(MapError::Patch)?;
        current.map.apply(&patch, &bytes);
        let changed = (current.map.rebuild(&current.spec, rect))
            .map_err(|e| MapError::Build(e.to_string()))?;
        let planning = &current.map.planning;
        current
            .planner
            .update_map(&planning.grid, planning.costs.as_ref(), changed)?;
        current.version = version;
        Ok(version)
    }

    /// Plans from `start` through `goals` in turn (poses in the map frame), each leg's path
    /// joined to the last; the path ends turned as the last goal.
    pub fn plan(
        &mut self,
        start: &Pose,
        goals: &[Pose],
        stamp: ros_msgs::Time,
    ) -> Result<Planned, Refusal> {
        let header = Header {
            stamp,
            frame_id: self.frame_id().into(),
        };
        let current = self.current.as_mut().ok_or_else(|| {
            Refusal::new(
                error_code::UNKNOWN,
                "no map yet: the node waits for its map topic",
            )
        })?;

        let Some(last) = goals.last() else {
            return Err(Refusal::new(
                error_code::NO_VIAPOINTS_GIVEN,
                "no goal given",
            ));
        };
        let cell = |pose: &Pose, outside: u16, which: &str| {
            nav2_bridge::cell_of(&current.frame, pose).ok_or_else(|| {
                let p = pose.position;
                Refusal::new(
                    outside,
                    format!("the {which} ({:.3}, {:.3}) m is outside the map", p.x, p.y),
                )
            })
        };
        let mut from = cell(start, error_code::START_OUTSIDE_MAP, "start")?;
        let mut cells: Vec<Cell> = Vec::new();
        let deadline =
            Instant::now() + std::time::Duration::from_secs_f64(self.params.max_planning_time);
        for goal in goals {
            let mut to = cell(goal, error_code::GOAL_OUTSIDE_MAP, "goal")?;
            let grid = current.planner.grid();
            if !grid.is_passable(to) {
                to = within_tolerance(grid, to, self.params.tolerance / current.frame.resolution).ok_or_else(|| {
                    Refusal::new(error_code::GOAL_OCCUPIED, format!("the goal's cell {to} is occupied, and no free cell lies within the tolerance"))
                })?;
            }
            let mut request = self.settings.request(from, to);
            request.time_limit = Some(deadline.saturating_duration_since(Instant::now()));
            let outcome = current.planner.plan(request).map_err(refusal)?;
            let path = outcome.path.ok_or_else(|| {
                Refusal::new(
                    error_code::NO_VALID_PATH,
                    format!("no path from cell {from} to cell {to}"),
                )
            })?;
            let skip = usize::from(!cells.is_empty());
            cells.extend_from_slice(&path.cells[skip..]);
            from = to;
        }
        let from_robot = [start.position.x, start.position.y];
        let poses: Vec<Planar> = match smoothed(&self.params, current, &cells, deadline)? {
            Some(samples) => samples,
            None => along_cells(&current.frame, from_robot, &cells),
        };
        Ok(Planned {
            path: path_message(&header, &poses, last.orientation),
            version: current.version,
        })
    }
}

/// nav2's inflation radius and cost scaling factor (its inflation layer's defaults).
const INFLATION_RADIUS: f64 = 0.55;
const COST_SCALING_FACTOR: f64 = 10.0;

/// How an occupancy map at `resolution` is made ready for the robot the params describe:
/// grown by its radius, and weighed by nav2's default inflation when costs weigh.
fn spec_for(params: &NodeParams, resolution: f64) -> MapSpec {
    let Some(radius) = params.robot_radius else {
        return MapSpec::point(resolution);
    };
    let robot = Robot {
        radius,
        resolution,
        ..Robot::default()
    };
    let costs = (params.cost_weight > 0.0).then(|| Costs {
        sources: CostSources {
            inflation: Inflation {
                inscribed_radius: radius,
                inflation_radius: INFLATION_RADIUS.max(radius),
                cost_scaling_factor: COST_SCALING_FACTOR,
            },
            map_costs: None,
        },
        weight: params.cost_weight,
    });
    MapSpec::for_robot(robot, costs, resolution)
}

/// The smooth path along `cells` for the robot the map was grown for, when the params ask
/// for it: its samples in the map frame (from the start cell's centre), each facing along the
/// curve. `None` when they do not, or when the smooth path is not valid (it would cut an
/// obstacle or break the curvature limit: the grid path goes out then, and a warning says
/// so); TIMEOUT when `deadline` passes first.
fn smoothed(
    params: &NodeParams,
    current: &Current,
    cells: &[Cell],
    deadline: Instant,
) -> Result<Option<Vec<Planar>>, Refusal> {
    let (true, Some(robot)) = (params.smoothing, current.spec.robot.as_ref()) else {
        return Ok(None);
    };
    let costs = (current.map.planning.costs.as_ref()).map(|layer| CostAware {
        layer,
        tolerance: DEFAULT_TOLERANCE,
    });
    let obstacles = &current.map.obstacles;
    let outcome =
        smoothing::pipeline::run_by(obstacles, cells, robot, false, costs, Some(deadline))
            .ok_or_else(|| {
                Refusal::new(
                    error_code::TIMEOUT,
                    "planning took longer than max_planning_time (while smoothing)",
                )
            })?;
    if !outcome.smooth.valid {
        tracing::warn!("the smooth path is not valid for the robot: the grid path goes out");
        return Ok(None);
    }
    let frame = &current.frame;
    let samples = (outcome.smooth.samples.iter()).map(|&[x, y, heading, _]| {
        let [x, y] = frame.to_world(x, y);
        // Cell rows grow downwards: the map frame mirrors headings.
        let yaw = frame.origin[2] - heading;
        Planar { x, y, yaw }
    });
    Ok(Some(samples.collect()))
}

/// The free cell nearest `goal` within `radius` cells of it, if any.
fn within_tolerance(grid: &Grid, goal: Cell, radius: f64) -> Option<Cell> {
    let reach = radius.floor() as i64;
    let mut best: Option<(i64, Cell)> = None;
    for dy in -reach..=reach {
        for dx in -reach..=reach {
            let distance = dx * dx + dy * dy;
            let (x, y) = (i64::from(goal.x) + dx, i64::from(goal.y) + dy);
            let inside = (0..i64::from(grid.width())).contains(&x)
                && (0..i64::from(grid.height())).contains(&y);
            if !inside || (distance as f64) > radius * radius {
                continue;
            }
            let cell = Cell::new(x as u32, y as u32);
            if grid.is_passable(cell) && best.is_none_or(|(d, _)| distance < d) {
                best = Some((distance, cell));
            }
        }
    }
    best.map(|(_, cell)| cell)
}

/// nav2's code for a planner's error.
fn refusal(error: PlanError) -> Refusal {
    let code = match &error {
        PlanError::Query(
            QueryError::Outside { which, .. } | QueryError::OutsideFrame { which, .. },
        ) => match *which {
            "start" => error_code::START_OUTSIDE_MAP,
            _ => error_code::GOAL_OUTSIDE_MAP,
        },
        PlanError::Query(QueryError::Blocked { which, .. }) => match *which {
            "start" => error_code::START_OCCUPIED,
            _ => error_code::GOAL_OCCUPIED,
        },
        PlanError::OutOfTime { .. } => error_code::TIMEOUT,
        _ => error_code::UNKNOWN,
    };
    Refusal::new(code, error.to_string())
}

/// How a path's result names its map version.
const PLANNED_ON: &str = "planned on map version ";

/// The map version a path's result names ([`result`]).
pub fn version_named(error_msg: &str) -> Option<u64> {
    error_msg.strip_prefix(PLANNED_ON)?.parse().ok()
}

/// The result of a planned goal, or of one refused. A path's result names the map version
/// it was planned on in `error_msg` (which nav2 leaves empty on success and its clients read
/// only on failure), so that a client of a changing costmap knows which one it was.
pub fn result(
    planned: Result<Planned, Refusal>,
    started: Instant,
    header: &Header,
) -> ComputePathToPoseResult {
    let planning_time = Duration::from_std(started.elapsed());
    match planned {
        Ok(Planned { path, version }) => ComputePathToPoseResult {
            path,
            planning_time,
            error_code: error_code::NONE,
            error_msg: format!("{PLANNED_ON}{version}"),
        },
        Err(Refusal { code, message }) => ComputePathToPoseResult {
            path: Path {
                header: header.clone(),
                poses: Vec::new(),
            },
            planning_time,
            error_code: code,
            error_msg: message,
        },
    }
}
