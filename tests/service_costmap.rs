//! A server on a saved nav2 costmap (`serve --costmap`): patches of costmap values and of
//! free and blocked cells, every answer against a weighted Dijkstra on the values of its
//! version, with nav2's meaning of each value written out here; a server on an occupancy map
//! refuses costmap values.

mod common;

use common::server::Server;
use common::write;
use oracle::{move_cost, weighted_dijkstra};
use search::{Cell, Grid, MoveRules};
use twinstar_client::{CellState, MapPatch, Query, Status, nav2_rows};

const WIDTH: u32 = 40;
const HEIGHT: u32 = 20;
const WEIGHT: f64 = 2.0;

/// The weighted optimum from `start` to `goal` on nav2 costmap `values` (row by row from the
/// top): a value of 253 or more (inscribed, lethal, unknown) closes the cell to the robot's
/// centre, any other weighs its moves by `1 + w value / 252`.
fn optimum(values: &[u8], start: Cell, goal: Cell) -> f64 {
    let mut grid = Grid::new(WIDTH, HEIGHT).unwrap();
    for (i, &value) in values.iter().enumerate() {
        grid.set_passable(Cell::new(i as u32 % WIDTH, i as u32 / WIDTH), value < 253);
    }
    let factor =
        |c: Cell| 1.0 + WEIGHT * f64::from(values[(c.y * WIDTH + c.x) as usize].min(252)) / 252.0;
    let distances = weighted_dijkstra(&grid, MoveRules::default(), start, move_cost(&grid, factor));
    distances[(goal.y * WIDTH + goal.x) as usize]
}

#[test]
fn a_server_on_a_costmap_takes_costmap_values_and_cells() {
    let dir = tempfile::tempdir().unwrap();
    // A costmap free of cost, as map_saver saves it (`mode: scale`, occupancy 0 is white).
    image::GrayImage::from_pixel(WIDTH, HEIGHT, image::Luma([255]))
        .save(dir.path().join("costmap.png"))
        .unwrap();
    let yaml = "image: costmap.png\nmode: scale\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\n\
                negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n";
    let costmap = write(dir.path(), "costmap.yaml", yaml);
    let server = Server::start("costmap", &["--costmap", costmap.to_str().unwrap()]);
    let mut client = server.client();
    assert_eq!(client.status().unwrap().cost_weight, WEIGHT);
    let mut values = vec![0u8; (WIDTH * HEIGHT) as usize];
    let (start, goal) = (Cell::new(2, 10), Cell::new(37, 10));
    let query = Query::cells([start.x, start.y], [goal.x, goal.y]);
    let check = |client: &mut twinstar_client::Client, values: &[u8], version: u64| {
        let answer = client.plan(query).unwrap();
        assert_eq!(answer.map_version, version);
        let best = optimum(values, start, goal);
        assert_eq!(answer.status, Status::Found, "version {version}");
        assert!(
            (answer.cost - best).abs() < 1e-9 * best,
            "version {version}: {} against {best}",
            answer.cost
        );
        answer
    };
    let flat = check(&mut client, &values, 0);
    // nav2's update of a band across the map (columns 18 to 21): dear in the middle, lethal at
    // the top and inscribed at the bottom, given as nav2 gives it (rows from the bottom up).
    let band: Vec<u8> = (0..HEIGHT)
        .rev()
        .flat_map(|y| {
            let value = match y {
                0..=3 => 254,
                16.. => 253,
                _ => 200,
            };
            [value; 4]
        })
        .collect();
    let (top, rows) = nav2_rows(HEIGHT, 0, HEIGHT, &band, 4).unwrap();
    assert_eq!(top, 0);
    for (i, &value) in rows.iter().enumerate() {
        values[(i as u32 / 4 * WIDTH + 18 + i as u32 % 4) as usize] = value;
    }
    client
        .patch_map(MapPatch::costs(1, 18, 0, 4, HEIGHT), &rows)
        .unwrap();
    let dear = check(&mut client, &values, 1);
    assert!(
        dear.cost > flat.cost + 1.0,
        "{} against {}",
        dear.cost,
        flat.cost
    );
    for &[x, y] in &dear.path {
        assert!(
            values[(y * WIDTH + x) as usize] < 253,
            "({x}, {y}) is closed"
        );
    }
    // Free and blocked cells on a costmap: cost 0 and lethal. A free gap through the band.
    let gap = MapPatch {
        version: 2,
        x: 18,
        y: 8,
        width: 4,
        height: 2,
        ..MapPatch::default()
    };
    client
        .patch_map(gap, &[CellState::Free.code() as u8; 8])
        .unwrap();
    for y in 8..10 {
        for x in 18..22 {
            values[(y * WIDTH + x) as usize] = 0;
        }
    }
    let through = check(&mut client, &values, 2);
    assert!(through.cost < dear.cost - 1.0);
    // Values the map's size cannot hold are refused with the rectangle, and the map stays.
    let outside = client
        .patch_map(MapPatch::costs(3, 38, 0, 4, 1), &[0; 4])
        .unwrap_err();
    assert!(
        outside.to_string().contains("leave the 40x20 map"),
        "{outside}"
    );
    check(&mut client, &values, 2);
    server.stop();
}

#[test]
fn a_server_on_an_occupancy_map_refuses_costmap_values() {
    let server = Server::start("no-costmap", &["--cost-weight", "2"]);
    let mut client = server.client();
    let refused = client
        .patch_map(MapPatch::costs(1, 0, 0, 1, 1), &[100])
        .unwrap_err();
    assert!(
        refused.to_string().contains("`serve --costmap`"),
        "{refused}"
    );
    assert_eq!(client.status().unwrap().map_version, 0);
    server.stop();
}
