//! The published smooth path checked from its samples alone, without the formulas that made
//! it: the curvature of the circle through each three consecutive samples, the chord
//! directions, and the robot's disc against every blocked cell of the map file.

mod common;

use common::*;

/// Two rooms over a corridor: walls with doors wide enough for a robot of radius one cell.
fn rooms_map() -> String {
    let (width, height) = (40, 30);
    let mut rows: Vec<Vec<u8>> = vec![vec![b'.'; width]; height];
    for (x, cell) in rows[15].iter_mut().enumerate() {
        if !(8..12).contains(&x) && !(30..34).contains(&x) {
            *cell = b'@';
        }
    }
    for (y, row) in rows.iter_mut().enumerate().take(15) {
        if !(5..9).contains(&y) {
            row[20] = b'@';
        }
    }
    rows[24][4..7].fill(b'T');
    let body: String = rows
        .iter()
        .map(|r| String::from_utf8(r.clone()).unwrap() + "\n")
        .collect();
    format!("type octile\nheight {height}\nwidth {width}\nmap\n{body}")
}

fn blocked(map: &[&[u8]], x: i64, y: i64) -> bool {
    y < 0
        || x < 0
        || y as usize >= map.len()
        || x as usize >= map[0].len()
        || map[y as usize][x as usize] != b'.'
}

/// Distance from `(px, py)` to the unit square of cell `(x, y)`.
fn to_square(px: f64, py: f64, x: i64, y: i64) -> f64 {
    let dx = (x as f64 - px).max(0.0).max(px - (x as f64 + 1.0));
    let dy = (y as f64 - py).max(0.0).max(py - (y as f64 + 1.0));
    (dx * dx + dy * dy).sqrt()
}

/// Curvature of the circle through three points (signed, positive turning left in x-y).
fn menger(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    let (ab, bc, ca) = (
        (b[0] - a[0]).hypot(b[1] - a[1]),
        (c[0] - b[0]).hypot(c[1] - b[1]),
        (a[0] - c[0]).hypot(a[1] - c[1]),
    );
    2.0 * cross / (ab * bc * ca)
}

fn angle_between(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

#[test]
fn smooth_samples_agree_with_an_independent_check() {
    let dir = tempfile::tempdir().unwrap();
    let text = rooms_map();
    let path = write(dir.path(), "rooms.map", &text);
    let map: Vec<&[u8]> = text.lines().skip(4).map(str::as_bytes).collect();
    let queries = [
        ("3,3", "36,26"),
        ("36,3", "3,27"),
        ("10,26", "34,4"),
        ("25,3", "15,10"),
    ];
    let mut corners = 0;
    for (start, goal) in queries {
        let out = twinstar(&[
            "plan",
            "--mode",
            "inproc",
            "--map",
            path.to_str().unwrap(),
            "--start",
            start,
            "--goal",
            goal,
            "--smooth",
            "--json",
        ]);
        assert_eq!(code(&out), 0, "{start} -> {goal}: {}", stderr(&out));
        let v = json(&out);
        let robot = &v["robot"];
        let resolution = robot["resolution"].as_f64().unwrap();
        let limit = robot["max_curvature"].as_f64().unwrap() * resolution;
        let radius = robot["radius"].as_f64().unwrap() / resolution;
        let s = &v["smooth"]["smooth"];
        assert_eq!(s["valid"], true, "{start} -> {goal}: {}", s["corners"]);
        corners += s["corners"].as_array().unwrap().len();
        let samples: Vec<[f64; 4]> = s["samples"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                let p = p.as_array().unwrap();
                [0, 1, 2, 3].map(|i| p[i].as_f64().unwrap())
            })
            .collect();
        let centre = |cell: &str| -> [f64; 2] {
            let mut it = cell.split(',').map(|n| n.parse::<f64>().unwrap() + 0.5);
            [it.next().unwrap(), it.next().unwrap()]
        };
        let (first, last) = (samples[0], samples[samples.len() - 1]);
        assert!((first[0] - centre(start)[0]).abs() < 1e-9);
        assert!((first[1] - centre(start)[1]).abs() < 1e-9);
        assert!((last[0] - centre(goal)[0]).abs() < 1e-9);
        assert!((last[1] - centre(goal)[1]).abs() < 1e-9);

        // The disc at every sample clears every blocked square; between two samples (at
        // most 0.1 apart) the disc moves by at most 0.05 from one of them.
        for p in &samples {
            let (cx, cy) = (p[0].floor() as i64, p[1].floor() as i64);
            for y in cy - 2..=cy + 2 {
                for x in cx - 2..=cx + 2 {
                    if blocked(&map, x, y) {
                        let d = to_square(p[0], p[1], x, y);
                        assert!(d >= radius, "{start} -> {goal}: {p:?} {d} from ({x}, {y})");
                    }
                }
            }
        }
        for w in samples.windows(3) {
            let (a, b, c) = ([w[0][0], w[0][1]], [w[1][0], w[1][1]], [w[2][0], w[2][1]]);
            let gap = (b[0] - a[0]).hypot(b[1] - a[1]);
            assert!(gap <= 0.1 + 1e-9 && gap > 0.0, "gap {gap}");
            // Circle through three samples: within the limit (2 % for the sampling) and
            // equal to the published curvature at the middle one.
            let k = menger(a, b, c);
            assert!(k.abs() <= limit * 1.02, "{start} -> {goal}: {k} at {b:?}");
            assert!(
                (k - w[1][3]).abs() <= 0.02 * limit,
                "{start} -> {goal}: circle {k}, published {} at {b:?}",
                w[1][3]
            );
            // The published heading is the chord's, up to half the turn over one gap.
            let chord = (c[1] - a[1]).atan2(c[0] - a[0]);
            assert!(
                angle_between(chord, w[1][2]) <= 0.01 + limit * 0.1,
                "heading at {b:?}: {w:?}"
            );
        }
    }
    assert!(corners >= 4, "the queries should turn: {corners} corners");
}
