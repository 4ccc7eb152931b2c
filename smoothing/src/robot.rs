//! The robot being planned for, in metres and seconds, and the map's scale.

pub use search::range::RESOLUTION;
use search::range::{OutOfRange, Range};

/// A differential-drive robot. Defaults: the paper's speed (30 mm/s) and control period
/// (100 ms); a robot of one cell's radius at the default resolution.
///
/// Plain data (`#[repr(C)]`, numbers only), so that it also travels in the tracker's
/// requests as it is (`shared::RobotOnWire`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Robot {
    /// Radius of the disc the robot occupies, metres.
    pub radius: f64,
    /// Largest path curvature it can follow, 1/metres (the inverse of its minimum turning
    /// radius).
    pub max_curvature: f64,
    /// Forward speed, metres per second.
    pub speed: f64,
    /// Largest turning rate, radians per second.
    pub max_angular_speed: f64,
    /// Largest change of turning rate, radians per second squared.
    pub max_angular_accel: f64,
    /// Controller period, seconds.
    pub control_period: f64,
    /// Map scale, metres per cell.
    pub resolution: f64,
}

impl Default for Robot {
    fn default() -> Self {
        Self {
            radius: 0.05,
            max_curvature: 20.0,
            speed: 0.03,
            max_angular_speed: 1.0,
            max_angular_accel: 2.0,
            control_period: 0.1,
            resolution: 0.05,
        }
    }
}

impl Robot {
    /// Radius in cells.
    pub fn radius_cells(&self) -> f64 {
        self.radius / self.resolution
    }

    /// Curvature limit per cell.
    pub fn max_curvature_cells(&self) -> f64 {
        self.max_curvature * self.resolution
    }

    /// Checks every value against its range, and the radius in cells against
    /// [`MAX_RADIUS_CELLS`]; names the first that is off.
    pub fn validate(&self) -> Result<(), RobotError> {
        for (range, value) in [
            (RADIUS, self.radius),
            (MAX_CURVATURE, self.max_curvature),
            (SPEED, self.speed),
            (MAX_ANGULAR_SPEED, self.max_angular_speed),
            (MAX_ANGULAR_ACCEL, self.max_angular_accel),
            (CONTROL_PERIOD, self.control_period),
            (RESOLUTION, self.resolution),
        ] {
            range.check(value)?;
        }
        let cells = self.radius_cells();
        if cells > MAX_RADIUS_CELLS {
            return Err(RobotError::TooWide {
                radius: self.radius,
                cells,
            });
        }
        Ok(())
    }
}

/// A robot that cannot be planned for.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RobotError {
    #[error(transparent)]
    Range(#[from] OutOfRange),
    #[error(
        "robot radius {radius} m is {cells:.0} cells of this map, more than {MAX_RADIUS_CELLS}: \
         growing the map by it would cost too much (use a coarser --resolution)"
    )]
    TooWide { radius: f64, cells: f64 },
}

/// Largest robot radius in cells: growing the map costs its cells times the disc's area.
pub const MAX_RADIUS_CELLS: f64 = 64.0;

/// From a toy robot of a millimetre to a vehicle of ten metres.
pub const RADIUS: Range = Range::new("robot radius", 1e-3, 10.0, "m");
/// Turning radii from a kilometre down to a millimetre.
pub const MAX_CURVATURE: Range = Range::new("max curvature", 1e-3, 1000.0, "1/m");
/// A millimetre a second to 36 km/h; the simulation's steps are bounded besides
/// ([`crate::follow::MAX_STEPS`]).
pub const SPEED: Range = Range::new("speed", 1e-3, 10.0, "m/s");
pub const MAX_ANGULAR_SPEED: Range = Range::new("max angular speed", 1e-3, 100.0, "rad/s");
pub const MAX_ANGULAR_ACCEL: Range =
    Range::new("max angular acceleration", 1e-3, 1000.0, "rad/s^2");
/// A tenth of a millisecond (a 10 kHz controller) to ten seconds.
pub const CONTROL_PERIOD: Range = Range::new("control period", 1e-4, 10.0, "s");
