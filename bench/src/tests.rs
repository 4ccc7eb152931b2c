use super::*;
use maps::movingai::parse_scenarios;
use planner::InProcessPlanner;
use search::{Grid, MoveRules};
use std::path::Path;

#[test]
fn percentiles_use_nearest_rank() {
    let v: Vec<f64> = (1..=100).map(f64::from).collect();
    assert_eq!(percentile(&v, 0.5), 50.0);
    assert_eq!(percentile(&v, 0.99), 99.0);
    assert_eq!(percentile(&[3.0], 0.99), 3.0);
    assert_eq!(percentile(&[], 0.5), 0.0);
}

#[test]
fn select_spreads_over_the_file() {
    let text: String = std::iter::once("version 1\n".to_string())
        .chain((0..10).map(|i| format!("0 a.map 9 9 0 0 {i} 0 {i}.00000000\n")))
        .collect();
    let file = parse_scenarios(&text, Path::new("a.map.scen")).unwrap();
    let lines: Vec<usize> = select(&file, Some(3)).iter().map(|s| s.line).collect();
    assert_eq!(lines, vec![2, 5, 8]);
    assert_eq!(select(&file, Some(50)).len(), 10);
    assert_eq!(select(&file, None).len(), 10);
}

#[test]
fn answers_are_judged_against_the_published_length() {
    // 3x1 corridor: (0,0) -> (2,0) costs 2. The second row claims 1 (impossible: a
    // mismatch), the third claims 3 (our valid path of 2 proves it wrong).
    let text = "version 1\n0 a.map 3 1 0 0 2 0 2.00000000\n0 a.map 3 1 0 0 2 0 1.00000000\n\
                0 a.map 3 1 0 0 2 0 3.00000000\n";
    let file = parse_scenarios(text, Path::new("a.map.scen")).unwrap();
    let mut planner = InProcessPlanner::new(Grid::new(3, 1).unwrap(), MoveRules::default());
    let all = select(&file, None);
    let mut run_with = |engine| {
        let settings = Settings {
            heuristic: Heuristic::Octile,
            engine,
            time_limit: None,
        };
        run(
            &mut planner,
            &file,
            &all,
            settings,
            Optima::Lengths,
            &mut || {},
        )
        .unwrap()
    };
    for engine in Engine::ALL {
        let report = run_with(engine);
        assert_eq!(report.engine, engine);
        assert_eq!(
            (
                report.matched,
                report.mismatched,
                report.shorter_than_published
            ),
            (1, 1, 1)
        );
    }
    let report = run_with(Engine::Jps);
    assert_eq!(report.mismatches[0].line, 3);
    assert_eq!(report.mismatches[0].found, Some(2.0));
    assert_eq!(report.shorter[0].line, 4);
}
