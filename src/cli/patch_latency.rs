//! What a map patch costs a client of the service: the time from sending it to its
//! acknowledgement, when the server has rebuilt what the patch reaches and its planner plans
//! on the new map. Each patch blocks a random share of a square's cells and the next one puts
//! them back, so the map stays the map.

use super::client_bench::Latency;
use search::{Cell, Grid, Rect};
use std::time::{Duration, Instant};
use twinstar_client::{CellState, Client, MapPatch};

/// The sides of the square patches timed, cells.
pub const SIDES: [u32; 2] = [8, 100];

/// The acknowledgements of patches of one size on one server.
#[derive(Debug, serde::Serialize)]
pub struct PatchLatency {
    /// The server's options besides its name and map.
    pub server: String,
    /// The side of the square patched, cells (at most the map's).
    pub side: u32,
    pub patches: usize,
    /// Microseconds from sending a patch to its acknowledgement.
    pub ack_us: Latency,
}

/// Times `count` patches of each of [`SIDES`] on the server `name`, whose map is `grid` at
/// version 0; `server` names its options in the report.
pub fn measure(
    name: &str,
    grid: &Grid,
    server: &str,
    count: usize,
) -> anyhow::Result<Vec<PatchLatency>> {
    let mut client = Client::new(name)?.with_timeout(Duration::from_secs(60));
    let mut version = client.status()?.map_version;
    let mut random = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        random ^= random << 13;
        random ^= random >> 7;
        random ^= random << 17;
        random
    };
    let mut rows = Vec::new();
    for side in SIDES {
        let (width, height) = (side.min(grid.width()), side.min(grid.height()));
        let mut times = Vec::new();
        let mut put_back: Option<(Rect, Vec<u8>)> = None;
        for _ in 0..count {
            let (rect, cells) = match put_back.take() {
                Some(earlier) => earlier,
                None => {
                    let x = (next() % u64::from(grid.width() - width + 1)) as u32;
                    let y = (next() % u64::from(grid.height() - height + 1)) as u32;
                    let rect = Rect::new(x, y, width, height);
                    let state = |cell: Cell| match grid.is_passable(cell) {
                        true => CellState::Free.code() as u8,
                        false => CellState::Blocked.code() as u8,
                    };
                    put_back = Some((rect, rect.cells().map(state).collect()));
                    let blocked = CellState::Blocked.code() as u8;
                    let cells = rect
                        .cells()
                        .map(|c| if next() % 10 < 3 { blocked } else { state(c) });
                    (rect, cells.collect())
                }
            };
            version += 1;
            let patch = MapPatch {
                version,
                publisher: 0,
                x: rect.x,
                y: rect.y,
                width: rect.width,
                height: rect.height,
                ..MapPatch::default()
            };
            let sent = Instant::now();
            let status = client.patch_map(patch, &cells)?;
            times.push(sent.elapsed().as_secs_f64() * 1e6);
            anyhow::ensure!(
                status.map_version == version,
                "patch {version} was not applied: the map is at {}",
                status.map_version
            );
        }
        rows.push(PatchLatency {
            server: server.to_string(),
            side,
            patches: count,
            ack_us: Latency::of(times),
        });
    }
    Ok(rows)
}
