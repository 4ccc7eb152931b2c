//! Corner curves in polar form (Nelson 1989, the paper's eqs. 9, 11 and 12).
//!
//! A corner turns by the deflection `Φ` from one straight leg to the next. The polar origin is
//! the centre of the radius-`R` circle tangent to both legs; the curve starts and ends at that
//! circle's tangent points, `R tan(Φ/2)` from the corner, and is `r(φ)` for `φ` in `[0, Φ]`.
//! Both forms meet the legs with `r = R`, `r' = 0` and zero curvature, so the joined path is
//! curvature-continuous (G2).

use nalgebra::Vector2;

/// A polar profile `r(φ)` on `[0, Φ]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Profile {
    /// Eq. (9): `r = R [1 + φ²/2 - φ³/Φ + φ⁴/(2Φ²)]`, symmetric about `Φ/2`.
    Symmetric { radius: f64, sweep: f64 },
    /// Eqs. (11)-(12), for `Φ > 90°`: the polynomial
    /// `r = R [1 + φ²/2 - φ³/(2β) + φ⁵/(10β³)]` on `[0, β]`, a circular arc of radius
    /// `R_b = R (1 + β²/10)` on `[β, Φ - β]`, and the mirror image on `[Φ - β, Φ]`.
    Piecewise { radius: f64, sweep: f64, beta: f64 },
}

/// `r`, `dr/dφ` and `d²r/dφ²` at one angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polar {
    pub r: f64,
    pub dr: f64,
    pub ddr: f64,
}

impl Polar {
    /// Curvature of a polar curve: `(r² + 2r'² - r r'') / (r² + r'²)^(3/2)`.
    pub fn curvature(&self) -> f64 {
        let Polar { r, dr, ddr } = *self;
        let speed2 = r * r + dr * dr;
        (r * r + 2.0 * dr * dr - r * ddr) / (speed2 * speed2.sqrt())
    }
}

impl Profile {
    /// The radius of the arc in the middle of a piecewise curve (eq. 12).
    pub fn arc_radius(radius: f64, beta: f64) -> f64 {
        radius * (1.0 + beta * beta / 10.0)
    }

    pub fn radius(&self) -> f64 {
        match *self {
            Profile::Symmetric { radius, .. } | Profile::Piecewise { radius, .. } => radius,
        }
    }

    pub fn sweep(&self) -> f64 {
        match *self {
            Profile::Symmetric { sweep, .. } | Profile::Piecewise { sweep, .. } => sweep,
        }
    }

    /// The same shape at another scale.
    pub fn with_radius(self, radius: f64) -> Self {
        match self {
            Profile::Symmetric { sweep, .. } => Profile::Symmetric { radius, sweep },
            Profile::Piecewise { sweep, beta, .. } => Profile::Piecewise {
                radius,
                sweep,
                beta,
            },
        }
    }

    /// `r`, `r'`, `r''` at `phi` in `[0, Φ]`.
    pub fn at(&self, phi: f64) -> Polar {
        match *self {
            Profile::Symmetric { radius: k, sweep } => {
                let (p, s) = (phi, sweep);
                Polar {
                    r: k * (1.0 + p * p / 2.0 - p.powi(3) / s + p.powi(4) / (2.0 * s * s)),
                    dr: k * (p - 3.0 * p * p / s + 2.0 * p.powi(3) / (s * s)),
                    ddr: k * (1.0 - 6.0 * p / s + 6.0 * p * p / (s * s)),
                }
            }
            Profile::Piecewise {
                radius: k,
                sweep,
                beta: b,
            } => {
                let end = |p: f64| Polar {
                    r: k * (1.0 + p * p / 2.0 - p.powi(3) / (2.0 * b)
                        + p.powi(5) / (10.0 * b.powi(3))),
                    dr: k * (p - 3.0 * p * p / (2.0 * b) + p.powi(4) / (2.0 * b.powi(3))),
                    ddr: k * (1.0 - 3.0 * p / b + 2.0 * p.powi(3) / b.powi(3)),
                };
                if phi <= b {
                    end(phi)
                } else if phi >= sweep - b {
                    let mirror = end(sweep - phi);
                    Polar {
                        dr: -mirror.dr,
                        ..mirror
                    }
                } else {
                    Polar {
                        r: Self::arc_radius(k, b),
                        dr: 0.0,
                        ddr: 0.0,
                    }
                }
            }
        }
    }

    /// The joints between the pieces, as angles (empty for the symmetric form).
    pub fn joints(&self) -> Vec<f64> {
        match *self {
            Profile::Symmetric { .. } => Vec::new(),
            Profile::Piecewise { sweep, beta, .. } => vec![beta, sweep - beta],
        }
    }

    /// The largest curvature along the curve, found numerically (it is not at mid-turn for
    /// the piecewise form, whose ends overshoot the arc's `1/R_b`): a coarse scan, then a
    /// fine one around the coarse maximum. The profiles are low-order polynomials, so the
    /// coarse scan cannot step over a peak.
    pub fn peak_curvature(&self) -> f64 {
        const SAMPLES: usize = 256;
        let sweep = self.sweep();
        let curvature = |phi: f64| self.at(phi.clamp(0.0, sweep)).curvature();
        let step = sweep / SAMPLES as f64;
        let coarse = (0..=SAMPLES)
            .map(|i| (i, curvature(step * i as f64)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(0, |(i, _)| i);
        let from = step * coarse as f64 - step;
        let fine = 2.0 * step / SAMPLES as f64;
        (0..=SAMPLES)
            .map(|i| curvature(from + fine * i as f64))
            .fold(0.0, f64::max)
    }

    /// Arc length, by Simpson's rule on `sqrt(r² + r'²)`.
    pub fn length(&self) -> f64 {
        const STEPS: usize = 512;
        let h = self.sweep() / STEPS as f64;
        let speed = |phi: f64| {
            let p = self.at(phi);
            (p.r * p.r + p.dr * p.dr).sqrt()
        };
        let inner: f64 = (1..STEPS)
            .map(|i| speed(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
            .sum();
        (speed(0.0) + inner + speed(self.sweep())) * h / 3.0
    }
}

/// For a piecewise corner of deflection `sweep`, the `β` (from a grid of candidates) that
/// gives the smallest peak curvature per unit `R`: the paper leaves `β` free within
/// `2β <= Φ`; this picks the gentlest curve.
pub fn gentlest_beta(sweep: f64) -> f64 {
    const CANDIDATES: usize = 40;
    (1..=CANDIDATES)
        .map(|i| sweep / 2.0 * i as f64 / CANDIDATES as f64)
        .map(|beta| {
            let peak = Profile::Piecewise {
                radius: 1.0,
                sweep,
                beta,
            }
            .peak_curvature();
            (beta, peak)
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(sweep / 2.0, |(beta, _)| beta)
}

/// Deflections above this use the piecewise form (the paper's rule).
pub const PIECEWISE_ABOVE: f64 = std::f64::consts::FRAC_PI_2;

/// The profile the paper prescribes for a deflection, at unit radius.
pub fn unit_profile(sweep: f64) -> Profile {
    if sweep > PIECEWISE_ABOVE {
        Profile::Piecewise {
            radius: 1.0,
            sweep,
            beta: gentlest_beta(sweep),
        }
    } else {
        Profile::Symmetric { radius: 1.0, sweep }
    }
}

/// A corner placed in the plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corner {
    /// The key point the legs meet at.
    pub vertex: Vector2<f64>,
    pub profile: Profile,
    /// The polar origin (centre of the radius-`R` circle tangent to both legs).
    pub centre: Vector2<f64>,
    /// Angle of the curve's start seen from the centre.
    pub start_angle: f64,
    /// +1 when the heading turns towards positive angles, -1 otherwise.
    pub turn: f64,
    /// Arc length of the curve (computed once: it is numerical).
    pub length: f64,
}

/// A point on a curve: position, heading, signed curvature (positive turning towards
/// positive angles).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub position: Vector2<f64>,
    pub heading: f64,
    pub curvature: f64,
}

impl Corner {
    /// The corner at `vertex` between unit directions `incoming` and `outgoing`, shaped by
    /// `profile` (whose sweep must be the angle between them).
    pub fn new(
        vertex: Vector2<f64>,
        incoming: Vector2<f64>,
        outgoing: Vector2<f64>,
        profile: Profile,
    ) -> Self {
        let turn = if incoming.perp(&outgoing) >= 0.0 {
            1.0
        } else {
            -1.0
        };
        let radius = profile.radius();
        let tangent = radius * (profile.sweep() / 2.0).tan();
        let start = vertex - incoming * tangent;
        let normal = Vector2::new(-incoming.y, incoming.x) * turn;
        let centre = start + normal * radius;
        let from_centre = start - centre;
        Self {
            vertex,
            profile,
            centre,
            start_angle: from_centre.y.atan2(from_centre.x),
            turn,
            length: profile.length(),
        }
    }

    /// Distance from the vertex to where the curve leaves each leg: `R tan(Φ/2)`.
    pub fn tangent_length(&self) -> f64 {
        self.profile.radius() * (self.profile.sweep() / 2.0).tan()
    }

    /// The pose at polar angle `phi` in `[0, Φ]`.
    pub fn pose(&self, phi: f64) -> Pose {
        let p = self.profile.at(phi);
        let angle = self.start_angle + self.turn * phi;
        let radial = Vector2::new(angle.cos(), angle.sin());
        let across = Vector2::new(-angle.sin(), angle.cos()) * self.turn;
        let velocity = radial * p.dr + across * p.r;
        Pose {
            position: self.centre + radial * p.r,
            heading: velocity.y.atan2(velocity.x),
            curvature: self.turn * p.curvature(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const TOL: f64 = 1e-9;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < TOL * (1.0 + b.abs())
    }

    /// Constraints (4): r = R, r' = 0 and curvature 0 at both ends of eq. (9).
    #[test]
    fn symmetric_corner_meets_its_legs_straight() {
        for deg in [10.0, 45.0, 90.0] {
            let profile = Profile::Symmetric {
                radius: 2.5,
                sweep: deg * PI / 180.0,
            };
            for phi in [0.0, profile.sweep()] {
                let p = profile.at(phi);
                assert!(close(p.r, 2.5), "{deg}: r({phi}) = {}", p.r);
                assert!(p.dr.abs() < TOL, "{deg}: r'({phi}) = {}", p.dr);
                assert!(
                    p.curvature().abs() < TOL,
                    "{deg}: k({phi}) = {}",
                    p.curvature()
                );
            }
            // Symmetric about Φ/2.
            let a = profile.at(0.3 * profile.sweep());
            let b = profile.at(0.7 * profile.sweep());
            assert!(close(a.r, b.r) && close(a.dr, -b.dr));
        }
    }

    /// Constraints (10): each end piece of eq. (11) starts like a line and ends on the arc of
    /// radius R_b with r' = 0 and curvature 1/R_b; eq. (12) ties R_b to β.
    #[test]
    fn piecewise_corner_pieces_join_with_continuous_curvature() {
        let (radius, sweep) = (1.5, 150.0 * PI / 180.0);
        let beta = 0.6;
        let profile = Profile::Piecewise {
            radius,
            sweep,
            beta,
        };
        let rb = Profile::arc_radius(radius, beta);
        assert!(close(beta * beta, 10.0 * (rb / radius - 1.0)));
        for phi in [0.0, sweep] {
            let p = profile.at(phi);
            assert!(close(p.r, radius) && p.dr.abs() < TOL && p.curvature().abs() < TOL);
        }
        for joint in profile.joints() {
            let before = profile.at(joint - 1e-9);
            let after = profile.at(joint + 1e-9);
            for p in [before, after] {
                assert!((p.r - rb).abs() < 1e-8, "r = {} at {joint}", p.r);
                assert!(p.dr.abs() < 1e-7);
                assert!((p.curvature() - 1.0 / rb).abs() < 1e-7);
            }
        }
    }

    /// Peak curvature of eq. (9) is about 1.5/R for small deflections and 1.36/R at 90°
    /// (computed from eq. 9 for Nelson's polar polynomials, ICRA 1989), and scales as 1/R.
    #[test]
    fn symmetric_peak_curvature_is_about_one_and_a_half_over_r() {
        let small = Profile::Symmetric {
            radius: 1.0,
            sweep: 5.0 * PI / 180.0,
        };
        assert!(
            (small.peak_curvature() - 1.5).abs() < 0.02,
            "{}",
            small.peak_curvature()
        );
        let right = Profile::Symmetric {
            radius: 1.0,
            sweep: PI / 2.0,
        };
        assert!(
            (right.peak_curvature() - 1.36).abs() < 0.02,
            "{}",
            right.peak_curvature()
        );
        assert!(close(
            right.with_radius(4.0).peak_curvature(),
            right.peak_curvature() / 4.0
        ));
    }

    /// The two-level scan finds the same peak as a dense one.
    #[test]
    fn peak_curvature_matches_a_dense_scan() {
        for deg in [3.0, 30.0, 89.0, 91.0, 135.0, 179.0] {
            let profile = unit_profile(deg * PI / 180.0);
            const DENSE: usize = 100_000;
            let dense = (0..=DENSE)
                .map(|i| {
                    profile
                        .at(profile.sweep() * i as f64 / DENSE as f64)
                        .curvature()
                })
                .fold(0.0, f64::max);
            let found = profile.peak_curvature();
            assert!(
                found <= dense * (1.0 + 1e-9) + 1e-12,
                "{deg}: {found} > {dense}"
            );
            assert!(found >= dense * (1.0 - 1e-7), "{deg}: {found} < {dense}");
        }
    }

    /// The piecewise curve's ends overshoot the arc's curvature; its peak stays finite and
    /// the gentlest β beats the extremes.
    #[test]
    fn piecewise_peak_exceeds_the_arc_and_beta_is_chosen_gently() {
        let sweep = 160.0 * PI / 180.0;
        let beta = gentlest_beta(sweep);
        assert!(beta > 0.0 && 2.0 * beta <= sweep + TOL);
        let chosen = Profile::Piecewise {
            radius: 1.0,
            sweep,
            beta,
        };
        let rb = Profile::arc_radius(1.0, beta);
        assert!(chosen.peak_curvature() > 1.0 / rb);
        for other in [sweep / 40.0, sweep / 2.0] {
            let p = Profile::Piecewise {
                radius: 1.0,
                sweep,
                beta: other,
            };
            assert!(chosen.peak_curvature() <= p.peak_curvature() + TOL);
        }
    }

    /// Placed in the plane, the curve leaves the incoming leg and joins the outgoing one at
    /// distance R tan(Φ/2) from the vertex, tangent to each, for left and right turns.
    #[test]
    fn placed_corner_is_tangent_to_both_legs() {
        let vertex = Vector2::new(3.0, 4.0);
        for (incoming, outgoing) in [
            (Vector2::new(1.0, 0.0), Vector2::new(0.0, 1.0)),
            (Vector2::new(1.0, 0.0), Vector2::new(0.0, -1.0)),
            (Vector2::new(0.0, 1.0), Vector2::new(-1.0, -1.0).normalize()),
            (Vector2::new(1.0, 1.0).normalize(), Vector2::new(1.0, 0.0)),
        ] {
            let sweep = incoming.angle(&outgoing);
            let corner = Corner::new(
                vertex,
                incoming,
                outgoing,
                unit_profile(sweep).with_radius(2.0),
            );
            let t = corner.tangent_length();
            let start = corner.pose(0.0);
            let end = corner.pose(sweep);
            assert!((start.position - (vertex - incoming * t)).norm() < 1e-9);
            assert!((end.position - (vertex + outgoing * t)).norm() < 1e-9);
            let heading = |v: Vector2<f64>| v.y.atan2(v.x);
            let diff = |a: f64, b: f64| (a - b + PI).rem_euclid(2.0 * PI) - PI;
            assert!(diff(start.heading, heading(incoming)).abs() < 1e-9);
            assert!(diff(end.heading, heading(outgoing)).abs() < 1e-9);
            assert!(start.curvature.abs() < 1e-9 && end.curvature.abs() < 1e-9);
            // The sign of the curvature follows the turn.
            let mid = corner.pose(sweep / 2.0);
            assert_eq!(mid.curvature.signum(), incoming.perp(&outgoing).signum());
        }
    }

    /// Length: 0.1-4.7 % above the circular arc R Φ for eq. (9) (computed from it).
    #[test]
    fn symmetric_length_is_close_to_the_arc() {
        for deg in [20.0, 60.0, 90.0] {
            let sweep = deg * PI / 180.0;
            let profile = Profile::Symmetric { radius: 1.0, sweep };
            let excess = profile.length() / sweep - 1.0;
            assert!((0.0..0.05).contains(&excess), "{deg}: {excess}");
        }
    }
}
