//! nav2's inflation layer: lethal on an obstacle, inscribed within the robot's inscribed
//! radius of one, `252 exp(-cost_scaling_factor (d - inscribed_radius))` beyond it up to the
//! inflation radius, free past it.

use crate::distance::obstacle_distances;
use crate::values::{INSCRIBED, LETHAL, MAX_TRAVERSAL};
use search::costs::CostLayer;
use search::{Cell, Grid};

/// The inflation layer's parameters, in metres (nav2's names and defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inflation {
    /// The robot's inscribed radius: within it of an obstacle the robot collides.
    pub inscribed_radius: f64,
    /// How far from obstacles costs reach (nav2's default 0.55 m).
    pub inflation_radius: f64,
    /// How fast costs fall off beyond the inscribed radius, per metre (nav2's default 10).
    pub cost_scaling_factor: f64,
}

/// Parameters that make no sense together.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum InflationError {
    #[error(
        "--inflation-radius {inflation} m is smaller than the robot's radius {inscribed} m: \
         costs would end inside the robot"
    )]
    RadiusBelowRobot { inflation: f64, inscribed: f64 },
    #[error("--cost-scaling-factor {0} is not a positive number of 1/m")]
    Scaling(f64),
    #[error("--inflation-radius {0} m is not a positive number of metres")]
    Radius(f64),
    #[error("the robot's radius {0} m is not a positive number of metres")]
    Inscribed(f64),
}

impl Inflation {
    /// nav2's defaults for a robot of `inscribed_radius` metres.
    pub fn nav2_defaults(inscribed_radius: f64) -> Self {
        Self {
            inscribed_radius,
            inflation_radius: 0.55,
            cost_scaling_factor: 10.0,
        }
    }

    pub fn check(&self) -> Result<(), InflationError> {
        if !(self.inscribed_radius.is_finite() && self.inscribed_radius > 0.0) {
            return Err(InflationError::Inscribed(self.inscribed_radius));
        }
        if !(self.inflation_radius.is_finite() && self.inflation_radius > 0.0) {
            return Err(InflationError::Radius(self.inflation_radius));
        }
        if !(self.cost_scaling_factor.is_finite() && self.cost_scaling_factor > 0.0) {
            return Err(InflationError::Scaling(self.cost_scaling_factor));
        }
        if self.inflation_radius < self.inscribed_radius {
            return Err(InflationError::RadiusBelowRobot {
                inflation: self.inflation_radius,
                inscribed: self.inscribed_radius,
            });
        }
        Ok(())
    }

    /// nav2's cost of a cell `distance` metres from the nearest obstacle (its
    /// `computeCost`, the cast to a byte included).
    pub fn cost_at(&self, distance: f64) -> u8 {
        if distance == 0.0 {
            LETHAL
        } else if distance <= self.inscribed_radius {
            INSCRIBED
        } else if distance > self.inflation_radius {
            0
        } else {
            let factor = (-self.cost_scaling_factor * (distance - self.inscribed_radius)).exp();
            (f64::from(INSCRIBED - 1) * factor) as u8
        }
    }
}

/// The cost of every cell of `grid` (at `resolution` metres a cell) under `inflation`, as a
/// traversal cost: a cell nav2 would call inscribed or lethal gets the largest cost, 252
/// (the planner's map grown by the robot's radius blocks such cells anyway).
pub fn inflation_layer(
    grid: &Grid,
    resolution: f64,
    inflation: &Inflation,
) -> Result<CostLayer, InflationError> {
    let distances = obstacle_distances(grid);
    inflation_of_distances(
        &distances,
        grid.width(),
        grid.height(),
        resolution,
        inflation,
    )
}

/// [`inflation_layer`] from the distances to obstacles already computed
/// ([`obstacle_distances`], cells row by row), for callers that need them too.
pub fn inflation_of_distances(
    distances: &[f64],
    width: u32,
    height: u32,
    resolution: f64,
    inflation: &Inflation,
) -> Result<CostLayer, InflationError> {
    inflation.check()?;
    let mut layer = CostLayer::new(width, height);
    for y in 0..height {
        for x in 0..width {
            let d = distances[(y * width + x) as usize] * resolution;
            let cost = inflation.cost_at(d).min(MAX_TRAVERSAL);
            layer
                .set(Cell::new(x, y), cost)
                .expect("clamped to the traversal costs");
        }
    }
    Ok(layer)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn costs_follow_nav2s_formula() {
        let inflation = Inflation::nav2_defaults(0.2);
        assert_eq!(inflation.cost_at(0.0), LETHAL);
        assert_eq!(inflation.cost_at(0.2), INSCRIBED);
        assert_eq!(inflation.cost_at(0.2 + 1e-9), 251);
        assert_eq!(inflation.cost_at(0.3), (252.0 * (-1.0f64).exp()) as u8);
        assert_eq!(inflation.cost_at(0.55), (252.0 * (-3.5f64).exp()) as u8);
        assert_eq!(inflation.cost_at(0.56), 0);
    }

    #[test]
    fn senseless_parameters_are_refused_with_the_value() {
        let small = Inflation {
            inflation_radius: 0.1,
            ..Inflation::nav2_defaults(0.2)
        };
        let error = small.check().unwrap_err().to_string();
        assert!(
            error.contains("0.1 m is smaller than the robot's radius 0.2 m"),
            "{error}"
        );
        let flat = Inflation {
            cost_scaling_factor: -1.0,
            ..Inflation::nav2_defaults(0.2)
        };
        assert!(flat.check().unwrap_err().to_string().contains("-1"));
    }
}
