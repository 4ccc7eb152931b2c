//! Map patches from clients: checked, then applied to the server's map between queries. A
//! patch is applied whole or refused whole, with its reason in the server's status.

use super::ports::ServicePorts;
use super::served_map::ServedMap;
use search::{Grid, Rect};
use transport::ipc_err;
use twinstar_api::{IpcError, MapPatch, PatchAck, ServerStatus};

/// Whether a patch is waiting.
pub fn waiting(ports: &ServicePorts) -> Result<bool, IpcError> {
    ports
        .maps
        .has_samples()
        .map_err(ipc_err("look for map patches"))
}

/// Patches applied and refused by one [`take`], and what to tell their publishers once the
/// planner has the new map.
#[derive(Debug, Clone, Default)]
pub struct Taken {
    pub applied: u64,
    pub refused: u64,
    pub acks: Vec<PatchAck>,
    /// The rectangle holding every applied patch.
    pub changed: Option<Rect>,
}

/// Applies every waiting patch to `map` in arrival order, recording each in `status` (the
/// planning map follows in [`ServedMap::rebuild`]).
pub fn take(
    ports: &mut ServicePorts,
    map: &mut ServedMap,
    status: &mut ServerStatus,
) -> Result<Taken, IpcError> {
    let mut taken = Taken::default();
    while let Some(sample) = ports
        .maps
        .receive()
        .map_err(ipc_err("receive a map patch"))?
    {
        let patch = *sample.user_header();
        let cells = sample.payload();
        let checked = check(&patch, cells, &map.obstacles, status.map_version)
            .and_then(|()| map.check(&patch, cells));
        let ack = match checked {
            Ok(()) => {
                map.apply(&patch, cells);
                let rect = Rect::new(patch.x, patch.y, patch.width, patch.height);
                taken.changed = Some(taken.changed.map_or(rect, |held| held.union(rect)));
                status.map_version = patch.version;
                status.patches_applied += 1;
                taken.applied += 1;
                PatchAck::applied(&patch)
            }
            Err(reason) => {
                tracing::warn!(version = patch.version, reason, "refused a map patch");
                taken.refused += 1;
                PatchAck::refused(&patch, &reason)
            }
        };
        taken.acks.push(ack);
    }
    Ok(taken)
}

/// Why `patch` cannot apply to a map of `grid`'s size at version `current` (what its bytes
/// may be, [`ServedMap::check`] says).
fn check(patch: &MapPatch, cells: &[u8], grid: &Grid, current: u64) -> Result<(), String> {
    // The map's versions count its patches: one that skipped ahead (to u64::MAX, say) would
    // leave no version for the next, and a patch made on an older map would undo one made
    // since. A patch names the version it makes, the map's next.
    let next = current.checked_add(1);
    if Some(patch.version) != next {
        return Err(match next {
            Some(next) => format!(
                "patch version {} is not the map's next version, {next} (the map is at \
                 {current}: read the status and patch again)",
                patch.version
            ),
            None => format!("the map is at version {current}, which has no next"),
        });
    }
    let (x_end, y_end) = (
        u64::from(patch.x) + u64::from(patch.width),
        u64::from(patch.y) + u64::from(patch.height),
    );
    if patch.width == 0 || patch.height == 0 {
        return Err(format!(
            "patch version {}: an empty rectangle ({}x{})",
            patch.version, patch.width, patch.height
        ));
    }
    if x_end > u64::from(grid.width()) || y_end > u64::from(grid.height()) {
        return Err(format!(
            "patch version {}: cells ({}, {}) to ({}, {}) leave the {}x{} map",
            patch.version,
            patch.x,
            patch.y,
            x_end - 1,
            y_end - 1,
            grid.width(),
            grid.height()
        ));
    }
    let expected = u64::from(patch.width) * u64::from(patch.height);
    if cells.len() as u64 != expected {
        return Err(format!(
            "patch version {}: {} cell bytes for a {}x{} rectangle ({expected})",
            patch.version,
            cells.len(),
            patch.width,
            patch.height
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn patch(version: u64, x: u32, y: u32, width: u32, height: u32) -> MapPatch {
        MapPatch {
            version,
            publisher: 1,
            x,
            y,
            width,
            height,
            ..MapPatch::default()
        }
    }

    #[test]
    fn bad_patches_are_refused_with_the_value() {
        let grid = Grid::new(4, 3).unwrap();
        let refused = |p: MapPatch, cells: &[u8]| check(&p, cells, &grid, 5).unwrap_err();
        assert!(refused(patch(5, 0, 0, 1, 1), &[0]).contains("not the map's next version, 6"));
        // Skipping ahead would leave the map no next version; so would u64::MAX.
        assert!(refused(patch(7, 0, 0, 1, 1), &[0]).contains("the map is at 5"));
        assert!(refused(patch(u64::MAX, 0, 0, 1, 1), &[0]).contains("next version, 6"));
        assert!(check(&patch(1, 0, 0, 1, 1), &[0], &grid, u64::MAX).is_err());
        assert!(
            refused(patch(6, 3, 0, 2, 1), &[0, 0]).contains("(3, 0) to (4, 0) leave the 4x3 map")
        );
        assert!(refused(patch(6, 0, 0, 2, 2), &[0; 3]).contains("3 cell bytes for a 2x2"));
        assert!(refused(patch(6, 0, 0, 0, 2), &[]).contains("empty rectangle"));
        assert!(refused(patch(6, u32::MAX, 0, 2, 1), &[0, 0]).contains("leave the 4x3 map"));
    }
}
