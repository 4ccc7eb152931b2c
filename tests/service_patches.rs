//! Map patches while clients plan: every answer on the map version it names, on a map
//! without costs and on one whose inflation costs each patch moves.

mod common;

use common::leftovers;
use common::server::{Server, wall};
use oracle::{move_cost, weighted_dijkstra};
use search::costs::factors;
use search::{Cell, Grid, MoveRules};
use std::collections::HashMap;
use twinstar_client::{CellState, Client, MapPatch, Query, Status};

/// A thousand map patches, opening and closing a passage, while two clients plan: every
/// answer is checked on the map version it names, and the server's and workers' memory stays
/// flat.
#[test]
fn map_patches_while_queries_run_are_planned_on_the_version_they_name() {
    patches_while_planning("patches", &["--inline", "0"], None);
}

/// The same on costs: the server rebuilds the grown obstacles and the inflation around each
/// patch, and every answer is the weighted optimum of its version's costs.
#[test]
fn patches_of_a_costmap_are_planned_on_the_costs_of_their_version() {
    patches_while_planning(
        "patch-costs",
        &["--inline", "0", "--cost-weight", "2"],
        Some(2.0),
    );
}

/// What a server of cost weight `weight` plans on for `obstacles`: the map grown by the
/// default robot's radius and nav2's inflation for it (the obstacles as they are without).
fn planning_map(obstacles: &Grid, weight: Option<f64>) -> (Grid, Option<Vec<f64>>) {
    let Some(weight) = weight else {
        return (obstacles.clone(), None);
    };
    let robot = smoothing::robot::Robot::default();
    let inflation = costmap::Inflation::nav2_defaults(robot.radius);
    let layer = costmap::inflation_layer(obstacles, 0.05, &inflation).unwrap();
    let table = factors(weight);
    let factor = layer
        .cells()
        .iter()
        .map(|&c| table[usize::from(c)])
        .collect();
    (
        smoothing::clearance::inflate_for(obstacles, &robot),
        Some(factor),
    )
}

fn patches_while_planning(tag: &str, args: &[&str], weight: Option<f64>) {
    let base = maps::default_map::default_map();
    let server = Server::start(tag, args);
    // Patches stay within columns 20 to 43; the queries go between the sides of the map.
    let patches = patch_sequence(1000);
    let starts = [Cell::new(2, 2), Cell::new(2, 44)];
    let goals = [Cell::new(60, 38), Cell::new(60, 4)];
    let (grown, _) = planning_map(&base, weight);
    for &cell in starts.iter().chain(&goals) {
        assert!(grown.is_passable(cell));
    }
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let planners: Vec<_> = (0..2)
        .map(|k| {
            let name = server.name.clone();
            let stop = stop.clone();
            std::thread::spawn(move || {
                let mut client = Client::new(&name).unwrap();
                let mut answers = Vec::new();
                let mut i: usize = k;
                while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                    let (start, goal) = (starts[i % 2], goals[(i / 2) % 2]);
                    let answer = client
                        .plan(Query::cells([start.x, start.y], [goal.x, goal.y]))
                        .unwrap();
                    answers.push((start, goal, answer));
                    i += 1;
                }
                answers
            })
        })
        .collect();
    let mut patcher = server.client();
    let mut memory = Vec::new();
    for (k, (patch, cells)) in patches.iter().enumerate() {
        let status = patcher.patch_map(*patch, cells).unwrap();
        assert!(status.map_version >= patch.version);
        if k + 1 == 100 || k + 1 == patches.len() {
            memory.push(group_memory_kib(server.run.pid()));
        }
    }
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let answers: Vec<_> = planners
        .into_iter()
        .flat_map(|p| p.join().unwrap())
        .collect();
    // The map of every version, and the checks.
    let mut maps = vec![base.clone()];
    for (patch, cells) in &patches {
        let mut next = maps.last().unwrap().clone();
        apply(&mut next, patch, cells);
        maps.push(next);
    }
    let mut planned: HashMap<u64, (Grid, Option<Vec<f64>>)> = HashMap::new();
    let mut distances: HashMap<(u64, Cell), Vec<f64>> = HashMap::new();
    let mut versions = std::collections::HashSet::new();
    let mut found = 0;
    for (start, goal, answer) in &answers {
        let v = answer.map_version;
        versions.insert(v);
        let (grid, factor) =
            (planned.entry(v)).or_insert_with(|| planning_map(&maps[v as usize], weight));
        let width = grid.width();
        let dist = distances.entry((v, *start)).or_insert_with(|| {
            let factor = |c: Cell| {
                factor
                    .as_ref()
                    .map_or(1.0, |f| f[(c.y * width + c.x) as usize])
            };
            weighted_dijkstra(grid, MoveRules::default(), *start, move_cost(grid, factor))
        });
        let best = dist[(goal.y * width + goal.x) as usize];
        match answer.status {
            Status::Found => {
                found += 1;
                assert!(
                    (answer.cost - best).abs() < 1e-9 * best.max(1.0),
                    "version {v}: {} against {best}",
                    answer.cost
                );
                let cells: Vec<Cell> = answer.path.iter().map(|&[x, y]| Cell::new(x, y)).collect();
                assert_eq!((cells[0], *cells.last().unwrap()), (*start, *goal));
                search::moves::check_path(grid, MoveRules::default(), &cells)
                    .unwrap_or_else(|e| panic!("version {v}: {e}"));
            }
            Status::NoPath => assert!(best.is_infinite(), "version {v}: no path, but {best}"),
            other => panic!("{other:?}"),
        }
    }
    let no_path = answers.len() - found;
    eprintln!(
        "{} answers on {} map versions ({found} paths, {no_path} without); group memory {memory:?} KiB",
        answers.len(),
        versions.len()
    );
    assert!(
        versions.len() > 20 && found > 0 && no_path > 0,
        "{} versions",
        versions.len()
    );
    let (after_100, after_all) = (memory[0], memory[1]);
    assert!(
        after_all <= after_100 + 4096,
        "memory grew from {after_100} to {after_all} KiB over 900 patches"
    );
    server.stop();
}

/// `count` patches: odd versions close a wall across the map's middle, even ones open it,
/// each with a 3x3 block of random cells beside it.
fn patch_sequence(count: u64) -> Vec<(MapPatch, Vec<u8>)> {
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut random = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    (1..=count)
        .map(|version| {
            if version % 2 == 1 || random() % 3 > 0 {
                let state = if version % 2 == 1 {
                    CellState::Blocked
                } else {
                    CellState::Free
                };
                (wall(version), vec![state.code() as u8; 96])
            } else {
                let (x, y) = (20 + (random() % 22) as u32, (random() % 45) as u32);
                let cells = (0..9).map(|_| (random() % 2) as u8).collect();
                (
                    MapPatch {
                        version,
                        publisher: 0,
                        x,
                        y,
                        width: 3,
                        height: 3,
                        ..MapPatch::default()
                    },
                    cells,
                )
            }
        })
        .collect()
}

fn apply(grid: &mut Grid, patch: &MapPatch, cells: &[u8]) {
    for (i, &code) in cells.iter().enumerate() {
        let cell = Cell::new(
            patch.x + i as u32 % patch.width,
            patch.y + i as u32 / patch.width,
        );
        grid.set_passable(cell, code == CellState::Free.code() as u8);
    }
}

/// Resident memory of the coordinator `pid` and its workers, KiB.
fn group_memory_kib(pid: u32) -> u64 {
    let rss = |pid: u32| {
        let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
        status
            .lines()
            .find_map(|l| l.strip_prefix("VmRSS:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            .unwrap_or(0)
    };
    rss(pid) + leftovers(pid).workers.into_iter().map(rss).sum::<u64>()
}
