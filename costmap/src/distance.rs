//! Exact Euclidean distances from every cell centre to the nearest obstacle cell centre, in
//! linear time (Felzenszwalb and Huttenlocher's lower envelope of parabolas, by columns then by
//! rows).

use search::{Cell, Grid};

/// The distance in cells from each cell's centre to the nearest impassable cell's centre,
/// row by row; infinite on a map without obstacles. The map's border is not an obstacle (as
/// in nav2, where only lethal cells inflate).
pub fn obstacle_distances(grid: &Grid) -> Vec<f64> {
    let (width, height) = (grid.width() as usize, grid.height() as usize);
    let far = ((width * width + height * height) as f64) * 4.0 + 1.0;
    let mut squared: Vec<f64> = (0..height)
        .flat_map(|y| (0..width).map(move |x| (x, y)))
        .map(|(x, y)| {
            if grid.is_passable(Cell::new(x as u32, y as u32)) {
                far
            } else {
                0.0
            }
        })
        .collect();
    let mut line = Vec::new();
    let mut out = Vec::new();
    for x in 0..width {
        line.clear();
        line.extend((0..height).map(|y| squared[y * width + x]));
        lower_envelope(&line, &mut out);
        for y in 0..height {
            squared[y * width + x] = out[y];
        }
    }
    for y in 0..height {
        let row = &mut squared[y * width..(y + 1) * width];
        line.clear();
        line.extend_from_slice(row);
        lower_envelope(&line, &mut out);
        row.copy_from_slice(&out);
    }
    squared
        .into_iter()
        .map(|d| if d >= far { f64::INFINITY } else { d.sqrt() })
        .collect()
}

/// `out[q] = min over p of (q - p)^2 + f[p]`: the 1-D squared distance transform.
fn lower_envelope(f: &[f64], out: &mut Vec<f64>) {
    let n = f.len();
    out.clear();
    out.resize(n, 0.0);
    // Parabola roots and the boundaries between them.
    let mut v = vec![0usize; n];
    let mut z = vec![0.0f64; n + 1];
    let mut k = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    let intersect = |p: usize, q: usize| {
        ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q as f64 - p as f64))
    };
    for q in 1..n {
        let mut s = intersect(v[k], q);
        while s <= z[k] {
            k -= 1;
            s = intersect(v[k], q);
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    k = 0;
    for (q, slot) in out.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let d = q as f64 - v[k] as f64;
        *slot = d * d + f[v[k]];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use search::random::random_grid;

    #[test]
    fn distances_equal_the_nearest_obstacle_by_brute_force() {
        for seed in 0..6 {
            let grid = random_grid(23, 17, 0.05 + 0.05 * seed as f64, seed).unwrap();
            let distances = obstacle_distances(&grid);
            let obstacles: Vec<(i64, i64)> = (0..17)
                .flat_map(|y| (0..23).map(move |x| (x, y)))
                .filter(|&(x, y)| !grid.is_passable(Cell::new(x as u32, y as u32)))
                .collect();
            for y in 0..17i64 {
                for x in 0..23i64 {
                    let brute = obstacles
                        .iter()
                        .map(|&(ox, oy)| (((ox - x).pow(2) + (oy - y).pow(2)) as f64).sqrt())
                        .fold(f64::INFINITY, f64::min);
                    let found = distances[(y * 23 + x) as usize];
                    assert!(
                        (found - brute).abs() < 1e-9
                            || (found.is_infinite() && brute.is_infinite()),
                        "seed {seed} ({x}, {y}): {found} against {brute}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_map_without_obstacles_is_infinitely_far_from_one() {
        let grid = Grid::new(5, 4).unwrap();
        assert!(obstacle_distances(&grid).iter().all(|d| d.is_infinite()));
    }
}
