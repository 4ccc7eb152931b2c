//! The robot being planned for, in metres and seconds, and the map's scale.

use iceoryx2::prelude::ZeroCopySend;

/// A differential-drive robot. Defaults: the paper's speed (30 mm/s) and control period
/// (100 ms); a robot of one cell's radius at the default resolution.
///
/// Plain data, so that it also travels in the tracker's requests as it is.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, ZeroCopySend)]
#[type_name("twinstar::Robot")]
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

    /// Checks that every value is positive and finite; names the first that is not.
    pub fn validate(&self) -> Result<(), String> {
        for (name, value) in [
            ("radius", self.radius),
            ("max curvature", self.max_curvature),
            ("speed", self.speed),
            ("max angular speed", self.max_angular_speed),
            ("max angular acceleration", self.max_angular_accel),
            ("control period", self.control_period),
            ("resolution", self.resolution),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!(
                    "robot {name} must be a positive number, got {value}"
                ));
            }
        }
        Ok(())
    }
}
