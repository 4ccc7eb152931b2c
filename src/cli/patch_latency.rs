//! What a map patch costs a client of the service: the time from sending it to its
//! acknowledgement, when the server has rebuilt what the patch reaches and its planner plans
//! on the new map, on the patches of a [`PatchSequence`].

use super::client_bench::Latency;
use bench::patch_times::PatchSequence;
use search::{Cell, Grid};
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
    // The server's map as the patches leave it.
    let mut map = grid.clone();
    let mut rows = Vec::new();
    for side in SIDES {
        let mut patches = PatchSequence::new(side, 0x2545_f491_4f6c_dd1d);
        let mut times = Vec::new();
        for _ in 0..count {
            let rect = patches.next_on(&mut map);
            let state = |cell: Cell| match map.is_passable(cell) {
                true => CellState::Free.code() as u8,
                false => CellState::Blocked.code() as u8,
            };
            let cells: Vec<u8> = rect.cells().map(state).collect();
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
