//! The state bounds of a suspension point's box ellipsoid
//! ([`crate::ellipsoid::report`]): how far its state may physically go.

use maglev_model::point::PointModel;

/// `[|Δz| ≤ gap_bound, Δż free, Δi ≥ −i_e]` of the point `model`: the gap
/// deviation up to the rail or the skids (`gap_bound`, m; the nominal gap
/// for either), and a current that cannot reverse (the two-quadrant
/// chopper's diodes), so that it falls at most by the nominal current.
pub fn physical(model: &PointModel, gap_bound: f64) -> [Option<f64>; 3] {
    [Some(gap_bound), None, Some(model.nominal_current.a())]
}
