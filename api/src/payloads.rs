//! The service's payload types: plain `#[repr(C)]` data, written once into shared memory and
//! read in place. Fields that carry codes are `u32`s read through [`crate::codes`].

use crate::codes::{
    Answerer, CellState, EngineChoice, HeuristicChoice, PatchKind, SmoothChoice, Smoothing, Status,
    Units,
};
use iceoryx2::prelude::ZeroCopySend;
use transport::UnknownCode;

/// Longest reason text an answer or the status carries, in bytes (UTF-8, cut at a character
/// boundary).
pub const REASON_LEN: usize = 256;

/// A request to the `plan` service.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("twinstar::api::PlanQuery")]
pub struct PlanQuery {
    /// The client's id: the server wakes the client through [`crate::names::client_wake`]
    /// with it once the answer is sent.
    pub client: u64,
    /// Start and goal, `[x, y]` in [`PlanQuery::units`].
    pub start: [f64; 2],
    pub goal: [f64; 2],
    /// The robot's limits for smoothing and tracking, each 0 for the server's own: largest
    /// curvature (1/m), speed (m/s), largest turning rate (rad/s) and its change (rad/s^2),
    /// controller period (s). Its radius is the server's: its map is grown by it.
    pub max_curvature: f64,
    pub speed: f64,
    pub max_angular_speed: f64,
    pub max_angular_accel: f64,
    pub control_period: f64,
    /// How long the server may plan this query, seconds (its search, and its smoothing when
    /// asked); 0 takes the server's `--max-planning-time`, which no query may exceed.
    pub max_planning_time: f64,
    /// [`Units`].
    pub units: u32,
    /// [`EngineChoice`].
    pub engine: u32,
    /// [`HeuristicChoice`].
    pub heuristic: u32,
    /// [`SmoothChoice`].
    pub smooth: u32,
}

impl PlanQuery {
    pub fn new(client: u64, units: Units, start: [f64; 2], goal: [f64; 2]) -> Self {
        Self {
            client,
            start,
            goal,
            max_curvature: 0.0,
            speed: 0.0,
            max_angular_speed: 0.0,
            max_angular_accel: 0.0,
            control_period: 0.0,
            max_planning_time: 0.0,
            units: units.code(),
            engine: EngineChoice::Server.code(),
            heuristic: HeuristicChoice::Server.code(),
            smooth: SmoothChoice::None.code(),
        }
    }

    pub fn smooth(&self) -> Result<SmoothChoice, UnknownCode> {
        SmoothChoice::from_code(self.smooth)
    }

    pub fn units(&self) -> Result<Units, UnknownCode> {
        Units::from_code(self.units)
    }

    pub fn engine(&self) -> Result<EngineChoice, UnknownCode> {
        EngineChoice::from_code(self.engine)
    }

    pub fn heuristic(&self) -> Result<HeuristicChoice, UnknownCode> {
        HeuristicChoice::from_code(self.heuristic)
    }
}

/// One point of an answer's payload: a cell's column and row (whole numbers), a key point
/// in metres, or one half of a sample (see [`PlanAnswer`]).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[type_name("twinstar::api::Point")]
pub struct Point {
    pub x: f64,
    pub y: f64,
}

/// The header of the `plan` service's answer. Its payload is [`Point`]s in three sections:
/// the path's `points` cells, start first (none without a path); with smoothing, its
/// `key_points` key points in metres in the map frame; then its `samples` samples of the
/// smooth path, two points each: `(x, y)` in metres in the map frame, then `(heading,
/// curvature)` in radians in the map frame and 1/m.
#[repr(C)]
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("twinstar::api::PlanAnswer")]
pub struct PlanAnswer {
    /// The map version the query was planned on ([`MapPatch::version`]; 0 is the map the
    /// server started with).
    pub map_version: u64,
    /// Path cost in cells and in metres (its length, unless the server weighs traversal
    /// costs: [`ServerStatus::cost_weight`]); NaN without a path.
    pub cost: f64,
    pub cost_m: f64,
    /// The path's length in metres, weighted or not; NaN without a path.
    pub length_m: f64,
    /// Nodes expanded over all searches of the query.
    pub expansions: u64,
    /// Time the server spent on the query, from taking the request to sending the answer.
    pub server_us: f64,
    /// With smoothing: the smooth path's length and its smallest distance to an obstacle
    /// (searched up to 5 cells out), metres, and its largest curvature, 1/m.
    pub smooth_length_m: f64,
    pub min_clearance_m: f64,
    pub peak_curvature: f64,
    /// With tracking: the robot's largest distance from the smooth path (m), and its time to
    /// the goal (s; NaN when it did not get there in the time allowed).
    pub tracking_max_m: f64,
    pub time_to_goal_s: f64,
    /// [`Status`].
    pub status: u32,
    /// [`Answerer`].
    pub answered_by: u32,
    /// [`EngineChoice`] of the engine that ran ([`EngineChoice::Server`] when none did).
    pub engine: u32,
    /// 1 when the cost is provably the optimum on that map version.
    pub optimal: u32,
    /// Points of each section of the payload: a reader checks the slice against them.
    pub points: u32,
    pub key_points: u32,
    pub samples: u32,
    /// [`Smoothing`].
    pub smoothing: u32,
    /// Bytes of `reason` in use.
    pub reason_len: u32,
    /// Why the query was refused or failed (UTF-8).
    pub reason: [u8; REASON_LEN],
}

impl Default for PlanAnswer {
    fn default() -> Self {
        Self {
            map_version: 0,
            cost: f64::NAN,
            cost_m: f64::NAN,
            length_m: f64::NAN,
            expansions: 0,
            server_us: 0.0,
            smooth_length_m: f64::NAN,
            min_clearance_m: f64::NAN,
            peak_curvature: f64::NAN,
            tracking_max_m: f64::NAN,
            time_to_goal_s: f64::NAN,
            status: Status::Failed.code(),
            answered_by: Answerer::Nobody.code(),
            engine: EngineChoice::Server.code(),
            optimal: 0,
            points: 0,
            key_points: 0,
            samples: 0,
            smoothing: Smoothing::NotAsked.code(),
            reason_len: 0,
            reason: [0; REASON_LEN],
        }
    }
}

impl PlanAnswer {
    /// A refusal or failure with its reason.
    pub fn refusal(status: Status, map_version: u64, reason: &str) -> Self {
        let mut answer = Self {
            status: status.code(),
            map_version,
            ..Self::default()
        };
        answer.reason_len = write_reason(&mut answer.reason, reason);
        answer
    }

    pub fn status(&self) -> Result<Status, UnknownCode> {
        Status::from_code(self.status)
    }

    pub fn answered_by(&self) -> Result<Answerer, UnknownCode> {
        Answerer::from_code(self.answered_by)
    }

    pub fn engine(&self) -> Result<EngineChoice, UnknownCode> {
        EngineChoice::from_code(self.engine)
    }

    pub fn smoothing(&self) -> Result<Smoothing, UnknownCode> {
        Smoothing::from_code(self.smoothing)
    }

    /// Points the payload holds by this header: its three sections.
    pub fn payload_len(&self) -> usize {
        self.points as usize + self.key_points as usize + 2 * self.samples as usize
    }

    /// The reason text (empty when there is none, or when the bytes are not UTF-8).
    pub fn reason(&self) -> &str {
        read_reason(&self.reason, self.reason_len)
    }
}

/// The header of a `map` sample: a rectangle of new cells. The payload holds a byte a cell,
/// `width * height` of them row by row from the rectangle's top left (the map's rows run
/// downwards: [`nav2_rows`] turns nav2's bottom-up rows around), each a [`CellState`] code
/// or, for [`PatchKind::Costs`], a nav2 costmap value; the whole map is the rectangle at
/// (0, 0) of the map's size.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[type_name("twinstar::api::MapPatch")]
pub struct MapPatch {
    /// The map version this patch makes: greater than the server's current one
    /// ([`ServerStatus::map_version`]), or the patch is refused.
    pub version: u64,
    /// The publisher's id: the server's [`PatchAck`] for this patch carries it.
    pub publisher: u64,
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
    /// [`PatchKind`]: what the payload's bytes are.
    pub kind: u32,
}

impl MapPatch {
    /// The cell state of `code`, a payload byte.
    pub fn cell_state(code: u8) -> Result<CellState, UnknownCode> {
        CellState::from_code(u32::from(code))
    }

    pub fn kind(&self) -> Result<PatchKind, UnknownCode> {
        PatchKind::from_code(self.kind)
    }

    /// The patch of [`CellState`] codes of the rectangle `(x, y, width, height)` of cells
    /// that makes map version `version`.
    pub fn cells(version: u64, x: u32, y: u32, width: u32, height: u32) -> Self {
        Self {
            version,
            x,
            y,
            width,
            height,
            kind: PatchKind::Cells.code(),
            ..Self::default()
        }
    }

    /// The patch of nav2 costmap values (rows as twinstar's, from the top: [`nav2_rows`])
    /// of the rectangle `(x, y, width, height)` of cells that makes map version `version`.
    pub fn costs(version: u64, x: u32, y: u32, width: u32, height: u32) -> Self {
        Self {
            version,
            x,
            y,
            width,
            height,
            kind: PatchKind::Costs.code(),
            ..Self::default()
        }
    }
}

/// A rectangle of a nav2 costmap or occupancy grid (`map_msgs/OccupancyGridUpdate`: `x`,
/// `y`, `width`, `height` in cells from the map's bottom left, `data` row by row from its
/// bottom row up) as twinstar's: the rectangle's top left cell counted from the map's top
/// left, and the rows from the top down. `map_height` is the whole map's, in cells.
///
/// ```
/// use twinstar_api::nav2_rows;
///
/// // The two bottom rows of a 3-row map: [0, 1] is its bottom row.
/// let (y, rows) = nav2_rows(3, 0, 2, &[0, 1, 2, 3], 2).unwrap();
/// assert_eq!((y, rows), (1, vec![2, 3, 0, 1]));
/// ```
pub fn nav2_rows(
    map_height: u32,
    y: u32,
    height: u32,
    data: &[u8],
    width: u32,
) -> Option<(u32, Vec<u8>)> {
    let top = map_height.checked_sub(y.checked_add(height)?)?;
    if width == 0 || data.len() as u64 != u64::from(width) * u64::from(height) {
        return None;
    }
    let rows = data
        .chunks(width as usize)
        .rev()
        .flatten()
        .copied()
        .collect();
    Some((top, rows))
}

/// The `status` service's one sample: the server is up, and on which map.
#[repr(C)]
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("twinstar::api::ServerStatus")]
pub struct ServerStatus {
    /// The map version queries are planned on now.
    pub map_version: u64,
    /// Map patches applied since the server started.
    pub patches_applied: u64,
    /// Metres per cell, and the map's origin `[x, y, yaw]` (metres, radians) as map_server
    /// YAML gives it: where the bottom left corner of the map lies in the map frame.
    pub resolution: f64,
    pub origin: [f64; 3],
    /// The radius of the robot the server plans for (its map grown by it, smoothing
    /// offered), metres; 0 when it plans on the map as it is.
    pub robot_radius: f64,
    /// The weight of the traversal costs its moves are weighted by (0: distance alone); an
    /// answer's `cost` is then the weighted cost.
    pub cost_weight: f64,
    /// The most time the server spends on one query, seconds (`--max-planning-time`; 0:
    /// no limit).
    pub max_planning_time: f64,
    /// The server's process id: a client that waits for an answer checks that it lives.
    pub pid: u32,
    pub width: u32,
    pub height: u32,
    /// Forward/backward pairs of the server's process group (0: it plans in one process).
    pub pairs: u32,
}

/// The server's word on one map patch, on the `map_acks` service: applied (queries are
/// planned on its version from now on) or refused, and why.
#[repr(C)]
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("twinstar::api::PatchAck")]
pub struct PatchAck {
    /// The patch's [`MapPatch::publisher`] and [`MapPatch::version`].
    pub publisher: u64,
    pub version: u64,
    /// 1 applied, 0 refused.
    pub applied: u32,
    pub reason_len: u32,
    pub reason: [u8; REASON_LEN],
}

impl PatchAck {
    pub fn applied(patch: &MapPatch) -> Self {
        Self {
            publisher: patch.publisher,
            version: patch.version,
            applied: 1,
            reason_len: 0,
            reason: [0; REASON_LEN],
        }
    }

    pub fn refused(patch: &MapPatch, reason: &str) -> Self {
        let mut ack = Self {
            applied: 0,
            ..Self::applied(patch)
        };
        ack.reason_len = write_reason(&mut ack.reason, reason);
        ack
    }

    pub fn reason(&self) -> &str {
        read_reason(&self.reason, self.reason_len)
    }
}

/// Writes as much of `text` as fits at a character boundary; returns the bytes written.
fn write_reason(buffer: &mut [u8; REASON_LEN], text: &str) -> u32 {
    let mut end = text.len().min(REASON_LEN);
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    buffer[..end].copy_from_slice(&text.as_bytes()[..end]);
    end as u32
}

fn read_reason(buffer: &[u8; REASON_LEN], len: u32) -> &str {
    let len = (len as usize).min(REASON_LEN);
    std::str::from_utf8(&buffer[..len]).unwrap_or("")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_reason_is_cut_at_a_character_boundary() {
        let text = "é".repeat(200); // 400 bytes
        let answer = PlanAnswer::refusal(Status::Refused, 3, &text);
        assert_eq!(answer.reason_len, 256);
        assert_eq!(answer.reason(), "é".repeat(128));
        assert_eq!(answer.status(), Ok(Status::Refused));
        assert_eq!(answer.map_version, 3);
    }

    #[test]
    fn unknown_codes_are_refused() {
        let mut query = PlanQuery::new(1, Units::Cells, [0.0; 2], [1.0; 2]);
        query.engine = 9;
        assert_eq!(
            query.engine().unwrap_err().to_string(),
            "unknown engine code 9"
        );
        assert_eq!(MapPatch::cell_state(1), Ok(CellState::Blocked));
        assert!(MapPatch::cell_state(2).is_err());
    }
}
