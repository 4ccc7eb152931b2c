//! Weighted maps as Warthog reads them (`bench --costs FILE`): a map whose characters are
//! terrains priced by a costs file, every answer checked against optima an independent
//! weighted Dijkstra computed, and bad costs files refused with their line.

mod common;

use common::*;
use oracle::{move_cost, weighted_dijkstra};
use search::random::random_grid;
use search::{Cell, Grid, MoveRules};
use std::path::Path;

/// Terrains and what they cost: the costs file's lines, and the map's characters.
const TERRAINS: [(char, f64); 4] = [('.', 1.5), ('a', 3.0), ('b', 4.5), ('c', 9.0)];

/// A 60 x 45 random map whose free cells carry the four terrains in patches (a terrain a
/// band of a few cells, so that neighbourhoods are mixed and uniform both), and 40 queries
/// between free cells with their optimal cost from the oracle, in the costs file's units.
fn weighted_case() -> (String, String) {
    let grid: Grid = random_grid(60, 45, 0.2, 3).unwrap();
    let terrain = |c: Cell| ((c.x / 3 + c.y / 4 + (c.x * c.y) % 3) % 4) as usize;
    let mut map = format!("type octile\nheight {}\nwidth {}\nmap\n", 45, 60);
    for y in 0..45 {
        for x in 0..60 {
            let cell = Cell::new(x, y);
            map.push(match grid.is_passable(cell) {
                true => TERRAINS[terrain(cell)].0,
                false => '@',
            });
        }
        map.push('\n');
    }
    let free: Vec<Cell> = grid.passable_cells().collect();
    let cost_of = |c: Cell| TERRAINS[terrain(c)].1;
    let mut scen = String::from("version 1\n");
    for i in 0..40 {
        let (start, goal) = (free[i * 97 % free.len()], free[i * 61 % free.len()]);
        let dist = weighted_dijkstra(
            &grid,
            MoveRules::default(),
            start,
            move_cost(&grid, cost_of),
        );
        let best = dist[(goal.y * 60 + goal.x) as usize];
        if best.is_finite() {
            scen.push_str(&format!(
                "0\tw.map\t60\t45\t{}\t{}\t{}\t{}\t{best:.8}\n",
                start.x, start.y, goal.x, goal.y
            ));
        }
    }
    (map, scen)
}

fn costs_file() -> String {
    let mut text: String = TERRAINS.iter().map(|(t, c)| format!("{t} {c}\n")).collect();
    text.push_str("@ 0\n");
    text
}

/// `twinstar bench --costs` on the weighted case of [`weighted_case`] in `dir`, priced by
/// the costs file `costs`, with `extra` arguments.
fn bench(dir: &Path, costs: &str, extra: &[&str]) -> std::process::Output {
    let (map, scen) = weighted_case();
    write(dir, "w.map", &map);
    let scen = write(dir, "w.map.scen", &scen);
    let costs = write(dir, "w.costs", costs);
    let args = [
        "bench",
        "--scen",
        scen.to_str().unwrap(),
        "--costs",
        costs.to_str().unwrap(),
    ];
    twinstar(&[&args[..], extra].concat())
}

/// Every answer on the weighted map is the oracle's optimum, in the costs file's units: in
/// process, and in the group (the workers get the costs table with the map), every query to
/// one pair or two, or routed over two, with weighted jump point search on the coordinator
/// and pairs.
#[test]
fn a_weighted_map_is_planned_to_the_oracles_optima() {
    let dir = tempfile::tempdir().unwrap();
    let rows = weighted_case().1.lines().count() as u64 - 1;
    assert!(rows >= 30, "{rows} queries with a path");
    let modes: [&[&str]; 4] = [
        &["--mode", "inproc"],
        &["--pairs", "1", "--inline", "0"],
        &["--pairs", "2", "--inline", "0"],
        &["--pairs", "2"],
    ];
    for mode in modes {
        let out = bench(dir.path(), &costs_file(), &[mode, &["--json"]].concat());
        assert_eq!(code(&out), 0, "{mode:?}: {}", stderr(&out));
        let report = json(&out);
        assert_eq!(report["matched"], rows, "{mode:?}: {report}");
        assert_eq!(report["mismatched"], 0, "{mode:?}: {report}");
        // Jump point search on the weighted map is the weighted one, and pairs of it answer
        // the queries sent to pairs (the router's tries of them come from its budget, which
        // 39 queries hardly fill).
        assert_eq!(report["engine"], "jpsw", "{mode:?}: {report}");
        if let Some(group) = report["group"].as_object()
            && mode.contains(&"--inline")
        {
            let count = |key: &str| group[key].as_u64().unwrap();
            let by_pairs = rows - count("answered_by_coordinator");
            assert!(
                count("answered_by_astar_pairs") < by_pairs,
                "{mode:?}: {report}"
            );
        }
    }
}

/// A costs file's bad line is refused with the file and line (exit 3), and a terrain it
/// does not price with the map's line and column.
#[test]
fn bad_costs_are_refused_with_their_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (". 1.5\na three\n", "w.costs:2: terrain 'a' costs `three`"),
        (". 1.5\n@ 0\n", "has no cost in the costs file"),
    ];
    for (costs, says) in cases {
        let out = bench(dir.path(), costs, &["--mode", "inproc"]);
        assert_eq!(code(&out), 3, "{}", stderr(&out));
        assert!(stderr(&out).contains(says), "{}", stderr(&out));
    }
}
