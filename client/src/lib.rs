//! A client of a twinstar server (`twinstar serve --name NAME`): blocking calls with a
//! timeout, typed errors, and a connection that is made again at the next call after the
//! server went away.
//!
//! ```no_run
//! use twinstar_client::{Client, Query};
//!
//! let mut client = Client::new("robot")?;
//! let answer = client.plan(Query::cells([1, 1], [40, 30]))?;
//! println!("{} cells, cost {} m, map version {}", answer.path.len(), answer.cost_m, answer.map_version);
//! # Ok::<(), twinstar_client::ClientError>(())
//! ```

mod connection;
mod error;

use connection::{Connection, Deadline};
pub use error::ClientError;
pub use search::frame::MapFrame;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;
pub use twinstar_api::{
    Answerer, CellState, EngineChoice, HeuristicChoice, MapPatch, PatchKind, ServerStatus,
    SmoothChoice, Smoothing, Status, Units, nav2_rows,
};
use twinstar_api::{PlanQuery, services};

/// How long a call waits for the server when no other timeout is set.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(5);

/// A query: start and goal in cells or in metres, and the search to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Query {
    pub start: [f64; 2],
    pub goal: [f64; 2],
    pub units: Units,
    pub engine: EngineChoice,
    pub heuristic: HeuristicChoice,
    /// The smooth path too, and the simulated run (a server started with `--smooth`).
    pub smooth: SmoothChoice,
    /// The robot's limits for smoothing; zeros take the server's.
    pub limits: RobotLimits,
    /// How long the server may plan it; `None` takes the server's `--max-planning-time`,
    /// which no query may exceed ([`ClientError::OutOfTime`] when it runs out).
    pub max_planning_time: Option<Duration>,
}

/// A robot's limits for one query's smoothing and tracking; 0 takes the server's value.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RobotLimits {
    /// Largest curvature, 1/m.
    pub max_curvature: f64,
    /// Forward speed, m/s.
    pub speed: f64,
    /// Largest turning rate, rad/s, and its largest change, rad/s^2.
    pub max_angular_speed: f64,
    pub max_angular_accel: f64,
    /// Controller period, s.
    pub control_period: f64,
}

impl Query {
    /// From cell `start` to cell `goal` (column, row; 0, 0 is the top left), with the
    /// server's engine and heuristic.
    pub fn cells(start: [u32; 2], goal: [u32; 2]) -> Self {
        let point = |[x, y]: [u32; 2]| [f64::from(x), f64::from(y)];
        Self::new(Units::Cells, point(start), point(goal))
    }

    /// From `start` to `goal` in metres in the map frame.
    pub fn metres(start: [f64; 2], goal: [f64; 2]) -> Self {
        Self::new(Units::Metres, start, goal)
    }

    fn new(units: Units, start: [f64; 2], goal: [f64; 2]) -> Self {
        Self {
            start,
            goal,
            units,
            engine: EngineChoice::Server,
            heuristic: HeuristicChoice::Server,
            smooth: SmoothChoice::None,
            limits: RobotLimits::default(),
            max_planning_time: None,
        }
    }

    /// Asks for the smooth path, and with `track` for the robot's simulated run along it.
    pub fn smooth(self, track: bool) -> Self {
        let smooth = if track {
            SmoothChoice::Track
        } else {
            SmoothChoice::Smooth
        };
        Self { smooth, ..self }
    }

    pub fn limits(self, limits: RobotLimits) -> Self {
        Self { limits, ..self }
    }

    pub fn engine(self, engine: EngineChoice) -> Self {
        Self { engine, ..self }
    }

    pub fn heuristic(self, heuristic: HeuristicChoice) -> Self {
        Self { heuristic, ..self }
    }

    pub fn max_planning_time(self, limit: Duration) -> Self {
        let max_planning_time = Some(limit);
        Self {
            max_planning_time,
            ..self
        }
    }

    fn wire(&self, client: u64) -> PlanQuery {
        let l = self.limits;
        PlanQuery {
            engine: self.engine.code(),
            heuristic: self.heuristic.code(),
            smooth: self.smooth.code(),
            max_curvature: l.max_curvature,
            speed: l.speed,
            max_angular_speed: l.max_angular_speed,
            max_angular_accel: l.max_angular_accel,
            control_period: l.control_period,
            // 0 on the wire takes the server's: no time at all is the least time there is.
            max_planning_time: self
                .max_planning_time
                .map_or(0.0, |limit| limit.as_secs_f64().max(f64::MIN_POSITIVE)),
            ..PlanQuery::new(client, self.units, self.start, self.goal)
        }
    }
}

/// A planned query ([`Status::Found`] or [`Status::NoPath`]: refusals are errors).
#[derive(Debug, Clone, PartialEq)]
pub struct Answer {
    pub status: Status,
    /// The map version it was planned on.
    pub map_version: u64,
    /// Path cost in cells and in metres (its length, unless the server weighs traversal
    /// costs); NaN without a path.
    pub cost: f64,
    pub cost_m: f64,
    /// The path's length in metres, weighted or not; NaN without a path.
    pub length_m: f64,
    /// The cost is provably the optimum on that map version.
    pub optimal: bool,
    /// The path's cells, start first; empty without a path ([`Answer::path_m`] in metres).
    pub path: Vec<[u32; 2]>,
    /// Where the server's map lies in the world, which places the cells in metres.
    pub frame: MapFrame,
    pub engine: EngineChoice,
    pub answered_by: Answerer,
    pub expansions: u64,
    /// Time the server spent, from taking the request to sending the answer.
    pub server_time: Duration,
    /// The smooth path, when the query asked for it and there is a path.
    pub smooth: Option<Smooth>,
}

impl Answer {
    /// The centres of the path's cells in the map frame, metres (made when asked: a program
    /// that follows the cells does not pay for it).
    pub fn path_m(&self) -> Vec<[f64; 2]> {
        let centre = |&[x, y]: &[u32; 2]| self.frame.cell_centre(search::Cell::new(x, y));
        self.path.iter().map(centre).collect()
    }
}

/// A smooth path, in the map frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Smooth {
    /// Curvature-continuous, within the robot's curvature limit, collision free.
    pub valid: bool,
    /// The key points the corners join, metres.
    pub key_points: Vec<[f64; 2]>,
    pub samples: Vec<Sample>,
    pub length_m: f64,
    /// Smallest distance from the path to an obstacle (searched up to 5 cells out), metres.
    pub min_clearance_m: f64,
    /// Largest curvature, 1/m.
    pub peak_curvature: f64,
    /// With tracking: the robot's largest distance from the path (m), and its time to the
    /// goal (s; `None` when it did not get there in the time allowed).
    pub tracking: Option<(f64, Option<f64>)>,
}

/// A point of a smooth path: position (m), heading (rad) and curvature (1/m), in the map
/// frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub x: f64,
    pub y: f64,
    pub heading: f64,
    pub curvature: f64,
}

/// A client of the server `name`. Not connected until the first call; a call that finds
/// the server gone fails, and the next one connects again (to a restarted server).
pub struct Client {
    name: String,
    id: u64,
    timeout: Duration,
    connection: Option<Connection>,
}

impl Client {
    pub fn new(name: &str) -> Result<Self, ClientError> {
        services::names::check(name)?;
        static CLIENTS: AtomicU32 = AtomicU32::new(0);
        let id = (u64::from(std::process::id()) << 32)
            | u64::from(CLIENTS.fetch_add(1, Ordering::Relaxed));
        Ok(Self {
            name: name.to_string(),
            id,
            timeout: DEFAULT_TIMEOUT,
            connection: None,
        })
    }

    /// How long each call waits at most (for the server to be up, and for its answer).
    pub fn with_timeout(self, timeout: Duration) -> Self {
        Self { timeout, ..self }
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// The server's status: it is up, on which map version.
    pub fn status(&mut self) -> Result<ServerStatus, ClientError> {
        let deadline = Deadline::after(self.timeout);
        let result = self.connected(deadline).and_then(|c| c.status());
        self.keep_if_ok(result)
    }

    /// Plans `query` and waits for the answer.
    pub fn plan(&mut self, query: Query) -> Result<Answer, ClientError> {
        let deadline = Deadline::after(self.timeout);
        let wire = query.wire(self.id);
        let result = self
            .connected(deadline)
            .and_then(|c| c.plan(wire, deadline));
        self.keep_if_ok(result)
    }

    /// Publishes a map patch: `cells` holds `patch.width * patch.height` [`CellState`]
    /// codes, row by row. Returns once the server has taken it in (then queries are planned
    /// on `patch.version` or later), or with the reason it was refused.
    pub fn patch_map(
        &mut self,
        patch: MapPatch,
        cells: &[u8],
    ) -> Result<ServerStatus, ClientError> {
        let deadline = Deadline::after(self.timeout);
        let result = self
            .connected(deadline)
            .and_then(|c| c.patch_map(patch, cells, deadline));
        self.keep_if_ok(result)
    }

    fn connected(&mut self, deadline: Deadline) -> Result<&mut Connection, ClientError> {
        if self.connection.is_none() {
            self.connection = Some(Connection::open(&self.name, self.id, deadline)?);
        }
        Ok(self.connection.as_mut().expect("connected just now"))
    }

    /// Drops the connection after an error that may mean the server is gone, so that the
    /// next call connects again.
    fn keep_if_ok<T>(&mut self, result: Result<T, ClientError>) -> Result<T, ClientError> {
        if result.as_ref().is_err_and(ClientError::drops_connection) {
            self.connection = None;
        }
        result
    }
}
