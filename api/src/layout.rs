//! The payloads' layout as the Rust compiler lays them out, and every code's value: the one
//! definition that other languages' clients are checked against (`twinstar client layout`
//! prints it; the Python client's test compares its `ctypes` structures with it).

use crate::codes::{
    Answerer, CellState, EngineChoice, HeuristicChoice, PatchKind, SmoothChoice, Smoothing, Status,
    Units,
};
use crate::payloads::{MapPatch, PatchAck, PlanAnswer, PlanQuery, Point, REASON_LEN, ServerStatus};
use std::collections::BTreeMap;
use std::mem::{align_of, offset_of, size_of};

/// One payload type.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct TypeLayout {
    /// The iceoryx2 type name, which the other side must give its type too.
    pub type_name: &'static str,
    pub size: usize,
    pub align: usize,
    /// In declaration order: name, offset, size.
    pub fields: Vec<(&'static str, usize, usize)>,
}

/// Every payload type by its Rust name, every code kind by its name, and the constants.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Layout {
    pub types: BTreeMap<&'static str, TypeLayout>,
    pub codes: BTreeMap<&'static str, BTreeMap<&'static str, u32>>,
    pub reason_len: usize,
    /// The shared-memory file prefix without the user id (`<prefix><uid>_`).
    pub file_prefix: &'static str,
}

/// The size of a field's type, without naming the type.
fn size_of_field<T, F>(_: fn(&T) -> &F) -> usize {
    size_of::<F>()
}

/// A type's layout from its fields, which must all be named: the pattern without `..` does
/// not compile when one is left out.
macro_rules! type_layout {
    ($ty:ident { $($field:ident),+ $(,)? }) => {{
        let _every_field = |value: &$ty| {
            let $ty { $($field: _),+ } = value;
        };
        TypeLayout {
            // SAFETY: reading the name has no preconditions; the name's promise (the same
            // layout in every language) is what this table exists to check.
            type_name: unsafe { <$ty as iceoryx2::prelude::ZeroCopySend>::type_name() },
            size: size_of::<$ty>(),
            align: align_of::<$ty>(),
            fields: vec![$((
                stringify!($field),
                offset_of!($ty, $field),
                size_of_field(|value: &$ty| &value.$field),
            ),)+],
        }
    }};
}

macro_rules! codes_of {
    ($($ty:ident),+) => {
        BTreeMap::from([$((
            $ty::KIND,
            $ty::ALL.iter().map(|code| (code.name(), code.code())).collect(),
        ),)+])
    };
}

pub fn layout() -> Layout {
    Layout {
        types: BTreeMap::from([
            (
                "PlanQuery",
                type_layout!(PlanQuery {
                    client,
                    start,
                    goal,
                    max_curvature,
                    speed,
                    max_angular_speed,
                    max_angular_accel,
                    control_period,
                    max_planning_time,
                    units,
                    engine,
                    heuristic,
                    smooth,
                }),
            ),
            ("Point", type_layout!(Point { x, y })),
            (
                "PlanAnswer",
                type_layout!(PlanAnswer {
                    map_version,
                    cost,
                    cost_m,
                    length_m,
                    expansions,
                    server_us,
                    smooth_length_m,
                    min_clearance_m,
                    peak_curvature,
                    tracking_max_m,
                    time_to_goal_s,
                    status,
                    answered_by,
                    engine,
                    optimal,
                    points,
                    key_points,
                    samples,
                    smoothing,
                    reason_len,
                    reason,
                }),
            ),
            (
                "MapPatch",
                type_layout!(MapPatch {
                    version,
                    publisher,
                    x,
                    y,
                    width,
                    height,
                    kind
                }),
            ),
            (
                "PatchAck",
                type_layout!(PatchAck {
                    publisher,
                    version,
                    applied,
                    reason_len,
                    reason
                }),
            ),
            (
                "ServerStatus",
                type_layout!(ServerStatus {
                    map_version,
                    patches_applied,
                    resolution,
                    origin,
                    robot_radius,
                    cost_weight,
                    max_planning_time,
                    pid,
                    width,
                    height,
                    pairs,
                }),
            ),
        ]),
        codes: codes_of!(
            Units,
            EngineChoice,
            HeuristicChoice,
            Status,
            Answerer,
            CellState,
            PatchKind,
            SmoothChoice,
            Smoothing
        ),
        reason_len: REASON_LEN,
        file_prefix: "iox2_twinstar",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fields in the table follow each other within their type.
    #[test]
    fn fields_lie_in_order_within_their_type() {
        for (name, ty) in layout().types {
            let mut end = 0;
            for (field, offset, size) in &ty.fields {
                assert!(
                    *offset >= end,
                    "{name}.{field} overlaps the field before it"
                );
                end = offset + size;
            }
            assert!(end <= ty.size, "{name}");
        }
        assert!(crate::services::file_prefix().starts_with(layout().file_prefix));
    }
}
