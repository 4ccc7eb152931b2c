use super::*;

#[test]
fn a_repeated_header_or_another_map_is_refused_by_line() {
    let map = parse_map(
        "type octile\nheight 3\nheight 2\nwidth 2\nmap\n..\n..\n",
        Path::new("m.map"),
    );
    let message = map.unwrap_err().to_string();
    assert!(
        message.contains("m.map:3") && message.contains("first at line 2"),
        "{message}"
    );
    let scen = parse_scenarios(
        "version 1\n0\ta.map\t2\t1\t0\t0\t1\t0\t1\n0\tb.map\t2\t1\t0\t0\t1\t0\t1\n",
        Path::new("a.map.scen"),
    );
    let message = scen.unwrap_err().to_string();
    assert!(
        message.contains("a.map.scen:3") && message.contains("`b.map`"),
        "{message}"
    );
}

#[test]
fn a_byte_order_mark_is_not_part_of_the_file() {
    let map = parse_map(
        "\u{feff}type octile\nheight 1\nwidth 2\nmap\n..\n",
        Path::new("m.map"),
    );
    assert_eq!(map.unwrap().width(), 2);
    let scen = parse_scenarios(
        "\u{feff}version 1\n0\tm.map\t2\t1\t0\t0\t1\t0\t1\n",
        Path::new("m.map.scen"),
    );
    assert_eq!(scen.unwrap().scenarios.len(), 1);
}

fn map(text: &str) -> Result<Grid, LoadError> {
    parse_map(text, Path::new("test.map"))
}

fn parse_error(result: Result<Grid, LoadError>) -> (usize, ParseErrorKind) {
    match result {
        Err(LoadError::Parse { line, kind, .. }) => (line, kind),
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn reads_terrain_and_crlf() {
    let grid = map("type octile\r\nheight 2\r\nwidth 4\r\nmap\r\n.GS@\r\nOTW.\r\n").unwrap();
    let row = |y| {
        (0..4)
            .map(|x| grid.terrain(Cell::new(x, y)))
            .collect::<Vec<_>>()
    };
    use Terrain::*;
    assert_eq!(row(0), [Ground, Ground, Ground, Blocked]);
    assert_eq!(row(1), [Blocked, Trees, Water, Ground]);
}

#[test]
fn round_trips_through_the_writer() {
    let text = "type octile\nheight 3\nwidth 3\nmap\n.@.\n.WW\n@T.\n";
    let grid = map(text).unwrap();
    assert_eq!(format_map(&grid), text);
}

#[test]
fn malformed_maps_name_the_line() {
    assert_eq!(parse_error(map("")), (1, ParseErrorKind::Empty));
    assert_eq!(
        parse_error(map("type hex\nheight 1\nwidth 1\nmap\n.\n")),
        (1, ParseErrorKind::MapType("hex".into()))
    );
    assert_eq!(
        parse_error(map("type octile\nheight x\nwidth 1\nmap\n.\n")).0,
        2
    );
    assert_eq!(
        parse_error(map("type octile\nheight 2\nwidth 3\nmap\n...\n..\n")),
        (
            6,
            ParseErrorKind::RowLength {
                found: 2,
                expected: 3
            }
        )
    );
    assert_eq!(
        parse_error(map("type octile\nheight 1\nwidth 3\nmap\n.x.\n")),
        (
            5,
            ParseErrorKind::Terrain {
                found: 'x',
                column: 2
            }
        )
    );
    assert_eq!(
        parse_error(map("type octile\nheight 3\nwidth 1\nmap\n.\n.\n")),
        (
            6,
            ParseErrorKind::MissingRows {
                found: 2,
                expected: 3
            }
        )
    );
    assert_eq!(
        parse_error(map("type octile\nheight 1\nwidth 1\nmap\n.\nextra\n")),
        (6, ParseErrorKind::TrailingText)
    );
    assert_eq!(
        parse_error(map("type octile\nwidth 1\nmap\n.\n")),
        (3, ParseErrorKind::MissingHeader("height"))
    );
    assert_eq!(
        parse_error(map("type octile\nheight 1\nwidth 1\n")),
        (3, ParseErrorKind::MissingHeader("map"))
    );
}

#[test]
fn absurd_sizes_are_refused_before_allocating() {
    let (line, kind) = parse_error(map("type octile\nheight 1000000000\nwidth 5\nmap\n"));
    assert_eq!(line, 2);
    assert!(matches!(kind, ParseErrorKind::Size(_)));
}

fn scen(text: &str) -> Result<ScenarioFile, LoadError> {
    parse_scenarios(text, Path::new("/data/x.map.scen"))
}

#[test]
fn reads_tab_and_space_separated_rows() {
    let file = scen("version 1\n0\tmaps/dao/x.map\t4\t3\t0\t1\t2\t2\t2.41421356\n").unwrap();
    assert_eq!(file.precision, Precision::Decimals(8));
    let s = &file.scenarios[0];
    assert_eq!((s.line, s.width, s.height), (2, 4, 3));
    assert_eq!((s.start, s.goal), (Cell::new(0, 1), Cell::new(2, 2)));
    assert_eq!(file.map_path().unwrap(), Path::new("/data/x.map"));

    let file = scen("version 1.0\n17 maps/wc3maps/x.map 5 5 1 1 2 2 1.41\n\n").unwrap();
    assert_eq!(file.precision, Precision::Decimals(2));
    assert_eq!(file.scenarios.len(), 1);
}

#[test]
fn precision_follows_the_printed_digits() {
    let fixed = scen("version 1\n0 a.map 9 9 0 0 3 3 4.24264069\n0 a.map 9 9 0 0 1 0 1.00000000\n")
        .unwrap();
    assert!(fixed.matches(&fixed.scenarios[0], 0, 3));
    assert!(!fixed.matches(&fixed.scenarios[0], 2, 1));
    assert!(fixed.matches(&fixed.scenarios[1], 1, 0));
    assert!(!fixed.matches(&fixed.scenarios[1], 0, 1));

    let g = scen(
        "version 1\n0 a.map 9 9 0 0 1 0 1\n0 a.map 9 9 0 0 5 3 6.24264\n0 a.map 9 9 0 0 0 0 0\n",
    )
    .unwrap();
    assert_eq!(g.precision, Precision::Significant(6));
    assert!(g.matches(&g.scenarios[0], 1, 0));
    assert!(!g.matches(&g.scenarios[0], 2, 0));
    assert!(g.matches(&g.scenarios[1], 2, 3));
    assert!(!g.matches(&g.scenarios[1], 3, 2));
    assert!(g.matches(&g.scenarios[2], 0, 0));
    assert!(!g.matches(&g.scenarios[2], 1, 0));
}

#[test]
fn published_sqrt2_approximations_match_and_nothing_else_does() {
    // Real rows: 8room_000 line 965 (242 straight + 102 diagonal moves, computed with
    // sqrt(2) ~ 1.414213562) and lak303d line 589 (100 + 96, single precision).
    let fixed =
        scen("version 1\n0 a.map 9 9 0 0 3 3 386.24978332\n0 a.map 9 9 0 0 3 3 1.00000000\n")
            .unwrap();
    assert!(fixed.matches(&fixed.scenarios[0], 242, 102));
    assert!(!fixed.matches(&fixed.scenarios[0], 243, 101));
    let g = scen("version 1\n0 a.map 9 9 0 0 1 0 235.764\n0 a.map 9 9 0 0 5 3 6.24264\n").unwrap();
    assert!(g.matches(&g.scenarios[0], 100, 96));
    assert!(!g.matches(&g.scenarios[0], 101, 95));
}

#[test]
fn malformed_scenarios_name_the_line() {
    let line_of = |r: Result<ScenarioFile, LoadError>| match r {
        Err(LoadError::Parse { line, .. }) => line,
        other => panic!("expected a parse error, got {other:?}"),
    };
    assert_eq!(line_of(scen("")), 1);
    assert_eq!(line_of(scen("version 2\n")), 1);
    assert_eq!(line_of(scen("version 1\n0 a.map 9 9 0 0 3 3\n")), 2);
    assert_eq!(
        line_of(scen(
            "version 1\n0 a.map 9 9 0 0 3 3 1.0\n0 a.map 9 9 -1 0 3 3 1.0\n"
        )),
        3
    );
    assert_eq!(line_of(scen("version 1\n0 a.map 9 9 0 0 3 3 abc\n")), 2);
}
