//! The scans of one expansion: from a jump point, the straight jumps its arrival allows, the
//! turns towards forced neighbours, and the diagonal rays with both straight scans at every
//! step; what they find is offered to the open list as the jump point's successors.

use super::{COST_EPS, Heading, Jps, Jumps, Query};
use crate::grid::{Cell, NodeId};
use crate::heuristic::Estimate;
use std::f64::consts::SQRT_2;

/// Steps along `D` from `from` to `to`, if `to` lies ahead (`u32::MAX` if not).
#[inline(always)]
fn steps_to<const D: i32>(from: u32, to: u32) -> u32 {
    match D {
        1 if to > from => to - from,
        -1 if to < from => from - to,
        _ => u32::MAX,
    }
}

/// The cell `steps` diagonal moves from `from` along `(DX, DY)`.
#[inline(always)]
fn from_steps<const DX: i32, const DY: i32>(from: Cell, steps: u32) -> Cell {
    let step = |v: u32, d: i32| if d > 0 { v + steps } else { v - steps };
    Cell::new(step(from.x, DX), step(from.y, DY))
}

/// The scans of one expansion.
pub(super) struct Scan<'a, 's, J, H> {
    pub(super) map: &'a J,
    pub(super) search: &'s mut Jps,
    pub(super) query: Query,
    /// The jump point being expanded: the parent of everything found.
    pub(super) parent: NodeId,
    /// Its `f`: no path costs less than this (`f` never decreases as A* pops).
    pub(super) f: f64,
    /// The target has been offered at `f`: its cost is optimal and it is the next to be
    /// popped, so the rest of the scans would only find what can never be used.
    pub(super) target_settled: bool,
    pub(super) _heuristic: std::marker::PhantomData<H>,
}

impl<J: Jumps, H: Estimate> Scan<'_, '_, J, H> {
    /// Scans from the expanded node, reached from `from`, whose cost is `g`.
    pub(super) fn successors(&mut self, from: NodeId, g: f64) {
        let here = self.search.cell(self.parent);
        let came = (from != self.parent).then(|| self.search.cell(from));
        let map = self.map;
        headings(map, here, came, |heading| self.turn(here, heading, g));
    }

    /// The straight scan or diagonal ray of `heading`, compiled once for each.
    fn turn(&mut self, from: Cell, heading: Heading, g: f64) {
        match (heading.dx, heading.dy) {
            (1, 0) => self.straight::<1, 0>(from, g),
            (-1, 0) => self.straight::<-1, 0>(from, g),
            (0, 1) => self.straight::<0, 1>(from, g),
            (0, -1) => self.straight::<0, -1>(from, g),
            (1, 1) => self.diagonal::<1, 1>(from, g),
            (1, -1) => self.diagonal::<1, -1>(from, g),
            (-1, 1) => self.diagonal::<-1, 1>(from, g),
            _ => self.diagonal::<-1, -1>(from, g),
        }
    }

    /// A straight scan from `from` (cost `g` there) along `(DX, DY)`: offers the target if
    /// the scan passes it, else the jump point it stops at.
    #[inline(always)]
    fn straight<const DX: i32, const DY: i32>(&mut self, from: Cell, g: f64) {
        if self.target_settled {
            return;
        }
        let Cell { x, y } = from;
        let target = self.query.target_cell;
        let stop = self.map.straight::<DX, DY>(x, y);
        let (along, across, target_along, target_across) = if DY == 0 {
            (x, y, target.x, target.y)
        } else {
            (y, x, target.y, target.x)
        };
        // The target test: one compare of distances along the scan.
        let reach = stop.at.abs_diff(along);
        let to_target = if DX + DY > 0 {
            target_along.wrapping_sub(along)
        } else {
            along.wrapping_sub(target_along)
        };
        if target_across == across && to_target != 0 && to_target <= reach {
            self.offer(target, g + f64::from(to_target));
        } else if stop.jump_point {
            let cell = if DY == 0 {
                Cell::new(stop.at, y)
            } else {
                Cell::new(x, stop.at)
            };
            self.offer(cell, g + f64::from(reach));
        }
    }

    /// A diagonal ray from `from` along `(DX, DY)`: the two straight scans along its
    /// components at every cell where they can find something (a leg's end, or the target's
    /// row or column); stops where the next diagonal move is not allowed, or at the target.
    fn diagonal<const DX: i32, const DY: i32>(&mut self, from: Cell, g: f64) {
        let target = self.query.target_cell;
        // The steps after which the ray is in the target's row and column.
        let (row, column) = (
            steps_to::<DY>(from.y, target.y),
            steps_to::<DX>(from.x, target.x),
        );
        // In order, once each (the same step when the target is on the diagonal).
        let looks = [
            row.min(column),
            if row == column {
                u32::MAX
            } else {
                row.max(column)
            },
        ];
        let mut done = 0;
        while !self.target_settled {
            let at = from_steps::<DX, DY>(from, done);
            let leg = self.map.diagonal::<DX, DY>(at.x, at.y);
            let end = done + leg.steps;
            if !J::EVERY_CELL {
                for step in looks {
                    let inside = step < end || (step == end && !leg.look);
                    if step > done && inside && self.look::<DX, DY>(from, step, g) {
                        return;
                    }
                }
            }
            if !leg.look || self.look::<DX, DY>(from, end, g) {
                return;
            }
            done = end;
        }
    }

    /// The cell `step` diagonal moves from `from` on a ray: offers the target if it is there
    /// (the ray ends: true), else runs the two straight scans.
    #[inline(always)]
    fn look<const DX: i32, const DY: i32>(&mut self, from: Cell, step: u32, g: f64) -> bool {
        let here = from_steps::<DX, DY>(from, step);
        let g = g + f64::from(step) * SQRT_2;
        if here == self.query.target_cell {
            self.offer(here, g);
            return true;
        }
        self.straight::<0, DY>(here, g);
        self.straight::<DX, 0>(here, g);
        false
    }

    #[inline]
    fn offer(&mut self, cell: Cell, g: f64) {
        self.search.relax::<H>(&self.query, cell, g, self.parent);
        if cell == self.query.target_cell && g <= self.f + COST_EPS {
            self.target_settled = true;
        }
    }
}

/// The headings a jump point at `here` is scanned along: all eight from the root
/// (`came` is `None`), else the one it arrived along and, for each side with a forced
/// neighbour, the turn towards it and the diagonal between them.
pub(super) fn headings<J: Jumps>(
    map: &J,
    here: Cell,
    came: Option<Cell>,
    mut each: impl FnMut(Heading),
) {
    let Some(came) = came else {
        for (dx, dy) in [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (1, -1),
            (-1, 1),
            (-1, -1),
        ] {
            each(Heading { dx, dy });
        }
        return;
    };
    let heading = arrival(came, here);
    debug_assert!(
        heading.dx == 0 || heading.dy == 0,
        "only the target ends a diagonal"
    );
    each(heading);
    // Each side: a free cell beside this one whose neighbour behind is blocked could not be
    // reached on a canonical path that avoids this cell.
    let free = |dx: i32, dy: i32| {
        map.is_free(
            here.x.wrapping_add_signed(dx),
            here.y.wrapping_add_signed(dy),
        )
    };
    for side in [-1, 1] {
        let (sx, sy) = if heading.dx != 0 {
            (0, side)
        } else {
            (side, 0)
        };
        if free(sx, sy) && !free(sx - heading.dx, sy - heading.dy) {
            each(Heading { dx: sx, dy: sy });
            each(Heading {
                dx: heading.dx + sx,
                dy: heading.dy + sy,
            });
        }
    }
}

/// The direction of the last move from jump point `from` to `to`: straight along the longer
/// axis (a successor off a diagonal ray is reached by a straight scan), diagonal when the
/// two are on one diagonal (only the target is).
pub(super) fn arrival(from: Cell, to: Cell) -> Heading {
    let dx = i64::from(to.x) - i64::from(from.x);
    let dy = i64::from(to.y) - i64::from(from.y);
    match dx.abs().cmp(&dy.abs()) {
        std::cmp::Ordering::Greater => Heading {
            dx: dx.signum() as i32,
            dy: 0,
        },
        std::cmp::Ordering::Less => Heading {
            dx: 0,
            dy: dy.signum() as i32,
        },
        std::cmp::Ordering::Equal => Heading {
            dx: dx.signum() as i32,
            dy: dy.signum() as i32,
        },
    }
}
