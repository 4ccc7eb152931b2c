//! A planner whose map changes in place answers as a planner built from scratch on each
//! version: random sequences of changed rectangles of obstacles, for a point and for a robot,
//! with and without nav2's inflation costs, every engine, the planner prepared for one.

use costmap::Inflation;
use planner::planning_map::{CostSources, Costs, MapSpec};
use planner::{InProcessPlanner, Planner, Settings};
use proptest::prelude::*;
use search::random::random_grid;
use search::{Cell, Engine, Heuristic, MoveRules, Rect};
use smoothing::Robot;

fn spec(with_robot: bool, weight: Option<f64>) -> MapSpec {
    let resolution = 0.05;
    let robot = Robot {
        radius: 0.1,
        resolution,
        ..Robot::default()
    };
    let costs = weight.map(|weight| Costs {
        sources: CostSources {
            inflation: Inflation::nav2_defaults(robot.radius),
            map_costs: None,
        },
        weight,
    });
    MapSpec {
        robot: with_robot.then_some(robot),
        costs,
        resolution,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

    #[test]
    fn a_patched_planner_answers_as_a_new_one(
        width in 8u32..70,
        height in 8u32..70,
        density in 0.0f64..0.25,
        seed in any::<u64>(),
        robot in any::<bool>(),
        weight in prop_oneof![Just(None), Just(Some(0.0)), (0.5f64..10.0).prop_map(Some)],
        prepared in prop::sample::select(Engine::ALL.to_vec()),
        changes in prop::collection::vec((any::<u32>(), any::<u32>(), 1u32..10, 1u32..10, 0.0f64..1.0, any::<u64>()), 1..6),
    ) {
        let spec = spec(robot, weight);
        let mut obstacles = random_grid(width, height, density, seed).unwrap();
        let mut map = spec.build(&obstacles).unwrap();
        let build = |map: &planner::planning_map::PlanningMap| {
            let costs = map.costs.as_ref().zip(map.weight);
            let mut planner = InProcessPlanner::new(map.grid.clone(), MoveRules::default()).weighted_by(costs);
            planner.prepare(prepared);
            planner
        };
        let mut patched = build(&map);
        // Cells spread over the map, the free ones among them queried after each change.
        let picks: Vec<Cell> = (1..=12u64)
            .map(|k| seed.wrapping_add(k).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 16)
            .map(|r| Cell::new((r % u64::from(width)) as u32, (r / 65_536 % u64::from(height)) as u32))
            .collect();
        for (x, y, w, h, density, seed) in changes {
            let (x, y) = (x % width, y % height);
            let rect = Rect::new(x, y, w.min(width - x), h.min(height - y));
            let noise = random_grid(rect.width, rect.height, density, seed).unwrap();
            obstacles.copy_rect(&noise, Rect::whole(rect.width, rect.height), Cell::new(x, y));
            let changed = spec.patch(&obstacles, &mut map, rect).unwrap();
            patched.update_map(&map.grid, map.costs.as_ref(), changed).unwrap();
            let mut fresh = build(&map);
            prop_assert_eq!(patched.grid(), fresh.grid());
            let free: Vec<Cell> = picks.iter().copied().filter(|&c| map.grid.is_passable(c)).collect();
            for pair in free.windows(2) {
                for engine in Engine::ALL {
                    let settings = Settings { heuristic: Heuristic::Octile, engine, time_limit: None };
                    let request = settings.request(pair[0], pair[1]);
                    let theirs = fresh.plan(request).unwrap();
                    let ours = patched.plan(request).unwrap();
                    prop_assert_eq!(ours.engine, theirs.engine);
                    prop_assert_eq!(&ours.path, &theirs.path, "{} {} to {}", engine, pair[0], pair[1]);
                }
            }
        }
    }
}
