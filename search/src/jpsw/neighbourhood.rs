//! Which neighbours of a cell its arrival leads on to: a Dijkstra on the cell's 3 x 3
//! neighbourhood from the cell it was entered from, over the real move costs, keeping the
//! neighbours whose cheapest way there runs through the cell. Ties go to a last move that is
//! straight, then to the cell: the canonical order of JPSW (Carlson et al., AAAI 2023), which
//! on a uniform neighbourhood leaves jump point search's natural neighbours (the arrival's
//! direction, and for a diagonal its two straight parts). The answer depends only on the nine
//! labels and the arrival, so it is cached by them (a map has few distinct neighbourhoods),
//! and per cell and arrival for the cells a search meets (one load instead of nine and a
//! hash).

use super::CostCells;
use crate::grid::NodeId;
use crate::moves::DELTAS;
use std::f64::consts::SQRT_2;

/// Costs within this are equal (sums of a few factors of at most a few hundred).
const TIE: f64 = 1e-9;

/// The cell of a neighbourhood at offset `(dx, dy)` from its centre, row by row.
const fn local(dx: i32, dy: i32) -> usize {
    ((dy + 1) * 3 + (dx + 1)) as usize
}

const CENTRE: usize = local(0, 0);

/// The successor sets of neighbourhoods, by their labels and the arrival, and by cell.
#[derive(Debug, Default)]
pub(crate) struct Neighbourhoods {
    /// The factor table the cached sets were computed with.
    table: Option<u64>,
    /// Keyed by the nine labels and the arrival packed in one integer: FxHash, as std's
    /// default hashing is several times slower for it.
    cache: rustc_hash::FxHashMap<u128, u8>,
    /// The cells [`Self::by_cell`] holds sets of, and their revision.
    cells: Option<(u64, u64)>,
    /// Per node and arrival, the complement of its set (a set never holds all eight: not the
    /// cell entered from), 0 where not computed yet.
    by_cell: Vec<[u8; 8]>,
}

impl Neighbourhoods {
    /// Forgets what was computed on other cells than `cells`.
    pub fn use_cells(&mut self, cells: &CostCells) {
        if self.table != Some(cells.table()) {
            self.cache.clear();
            self.table = Some(cells.table());
        }
        let now = (cells.id(), cells.revision());
        match self.cells {
            Some(known) if known == now => {}
            // The same cells, changed since: forget the sets around each change.
            Some((id, revision))
                if id == now.0
                    && let Some(changes) = cells.changes_since(revision) =>
            {
                let stride = cells.stride() as usize;
                for rect in changes {
                    let around = rect.grown(1, cells.width(), cells.height());
                    for y in around.y..around.y_end() {
                        let row = (y as usize + 1) * stride + around.x as usize + 1;
                        self.by_cell[row..row + around.width as usize].fill([0; 8]);
                    }
                }
            }
            _ => self.by_cell = bytemuck::zeroed_vec(cells.node_count()),
        }
        self.cells = Some(now);
    }

    /// The directions in which `node` of `cells` leads on when entered by a move in direction
    /// `arrival` ([`Self::successors`] of its labels).
    #[inline]
    pub fn at(&mut self, cells: &CostCells, node: NodeId, arrival: usize) -> u8 {
        let known = self.by_cell[node as usize][arrival];
        if known != 0 {
            return !known;
        }
        let set = self.successors(cells.labels_around(node), arrival, cells.factors());
        self.by_cell[node as usize][arrival] = !set;
        set
    }

    /// The directions (bits by [`DELTAS`] index) in which the centre of `labels` leads on when
    /// it was entered by a move in direction `arrival`; `factors` prices each label.
    #[inline]
    pub fn successors(&mut self, labels: [u8; 9], arrival: usize, factors: &[f64]) -> u8 {
        let key = labels
            .iter()
            .fold(arrival as u128, |key, &label| key << 8 | u128::from(label));
        *self
            .cache
            .entry(key)
            .or_insert_with(|| canonical_successors(&labels, arrival, factors))
    }
}

/// Every move the rules allow from the centre of `labels` (a search's root leads on in all).
pub(crate) fn all_moves(labels: &[u8; 9]) -> u8 {
    (0..8).fold(0, |set, d| {
        let (dx, dy) = DELTAS[d];
        let allowed = local_move(labels, CENTRE, dx, dy).is_some();
        set | u8::from(allowed) << d
    })
}

/// The cell a move by `(dx, dy)` from `from` reaches, if it stays inside the neighbourhood,
/// both ends are free and a diagonal's two sides are free (no corner cutting).
fn local_move(labels: &[u8; 9], from: usize, dx: i32, dy: i32) -> Option<usize> {
    let (x, y) = ((from % 3) as i32 + dx, (from / 3) as i32 + dy);
    if !(0..3).contains(&x) || !(0..3).contains(&y) {
        return None;
    }
    let to = (y * 3 + x) as usize;
    let free = |i: usize| labels[i] != 0;
    let sides_free = dx == 0
        || dy == 0
        || (free(from.wrapping_add_signed(dx as isize))
            && free(from.wrapping_add_signed(3 * dy as isize)));
    (free(from) && free(to) && sides_free).then_some(to)
}

/// The cost of the move by `(dx, dy)` from `from` to `to`.
fn local_cost(labels: &[u8; 9], factors: &[f64], from: usize, to: usize, dx: i32, dy: i32) -> f64 {
    let f = |i: usize| factors[usize::from(labels[i])];
    if dx == 0 || dy == 0 {
        return 0.5 * (f(from) + f(to));
    }
    let sides =
        f(from.wrapping_add_signed(dx as isize)) + f(from.wrapping_add_signed(3 * dy as isize));
    SQRT_2 * 0.25 * (f(from) + f(to) + sides)
}

/// The centre's successors: see the module's documentation.
fn canonical_successors(labels: &[u8; 9], arrival: usize, factors: &[f64]) -> u8 {
    let (ax, ay) = DELTAS[arrival];
    let source = local(-ax, -ay);
    let mut g = [f64::INFINITY; 9];
    let mut done = [false; 9];
    g[source] = 0.0;
    while let Some(at) = (0..9)
        .filter(|&i| !done[i] && g[i].is_finite())
        .min_by(|&a, &b| g[a].total_cmp(&g[b]))
    {
        done[at] = true;
        for &(dx, dy) in &DELTAS {
            if let Some(to) = local_move(labels, at, dx, dy) {
                g[to] = g[to].min(g[at] + local_cost(labels, factors, at, to, dx, dy));
            }
        }
    }
    let mut successors = 0u8;
    for (d, &(dx, dy)) in DELTAS.iter().enumerate() {
        let to = local(dx, dy);
        if to == source || !g[to].is_finite() {
            continue;
        }
        // The neighbours the cheapest ways to `to` arrive from, and whether by a straight move.
        let (mut through_centre, mut centre_straight, mut other_straight) = (false, false, false);
        for &(ex, ey) in &DELTAS {
            let Some(from) = local_move(labels, to, -ex, -ey) else {
                continue;
            };
            let cost = g[from] + local_cost(labels, factors, from, to, ex, ey);
            if cost <= g[to] + TIE {
                let straight = ex == 0 || ey == 0;
                if from == CENTRE {
                    (through_centre, centre_straight) = (true, straight);
                } else {
                    other_straight |= straight;
                }
            }
        }
        if through_centre && (centre_straight || !other_straight) {
            successors |= 1 << d;
        }
    }
    successors
}

#[cfg(test)]
mod tests {
    use super::*;

    const N: usize = 0;
    const E: usize = 1;
    const NE: usize = 4;
    const NW: usize = 7;

    fn factors() -> Vec<f64> {
        let mut factors = vec![f64::INFINITY];
        factors.extend((0..253).map(|c| 1.0 + 2.0 * f64::from(c) / 252.0));
        factors
    }

    /// On one cost and no obstacle the successors are jump point search's natural ones.
    #[test]
    fn a_uniform_neighbourhood_leads_on_as_jump_point_search() {
        let uniform = [9u8; 9];
        let mut cache = Neighbourhoods::default();
        let set = |d: usize| 1u8 << d;
        assert_eq!(cache.successors(uniform, N, &factors()), set(N));
        assert_eq!(cache.successors(uniform, E, &factors()), set(E));
        assert_eq!(
            cache.successors(uniform, NE, &factors()),
            set(NE) | set(N) | set(E)
        );
        assert_eq!(
            cache.successors(uniform, NW, &factors()),
            set(NW) | set(N) | set(3)
        );
    }

    /// A wall behind the way forces the neighbours beside it, as in jump point search; so does
    /// a dear column beside it.
    #[test]
    fn obstacles_and_costs_force_neighbours() {
        let mut labels = [1u8; 9];
        labels[local(-1, 1)] = 0; // south-west of the centre, moving north
        let mut cache = Neighbourhoods::default();
        let going_north = cache.successors(labels, N, &factors());
        assert_eq!(going_north, 1 << N | 1 << 3 | 1 << NW);
        let mut dear = [1u8; 9];
        for y in -1..=1 {
            dear[local(-1, y)] = 253; // three times the others' factor
        }
        assert_eq!(cache.successors(dear, N, &factors()), 1 << N | 1 << NW);
        // Every move but the one south-west.
        assert_eq!(all_moves(&labels), 0b1011_1111);
    }
}
