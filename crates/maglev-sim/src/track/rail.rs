//! The rail under a magnet over one mechanical step, interpolated.

use super::Track;

/// The rail under a magnet over one mechanical step `[t0, t0 + H]`: height
/// (m) and its rate (m/s) at both ends, interpolated by a cubic Hermite in
/// between. The track passes by `speed · H` (2 cm at 20 m/s) in a step,
/// less than two cells of a random profile's table: the interpolation error
/// is below a nanometre, at one evaluation of the profile per magnet and
/// step instead of one per electrical step.
#[derive(Debug, Clone, Copy, Default)]
pub struct RailSpan {
    z0: f64,
    r0: f64,
    z1: f64,
    r1: f64,
    span: f64,
    flat: bool,
}

impl RailSpan {
    /// The rail under the point `x` over `[t0, t0 + span]`.
    pub fn new(track: &Track, x: f64, t0: f64, span: f64) -> Self {
        let (z0, r0) = track_under(track, x, t0);
        let (z1, r1) = track_under(track, x, t0 + span);
        let flat = (z0, r0, z1, r1) == (0.0, 0.0, 0.0, 0.0);
        Self {
            z0,
            r0,
            z1,
            r1,
            span,
            flat,
        }
    }

    /// Whether the rail is level at height 0 over the whole step, where
    /// [`RailSpan::at`] is `(0, 0)`.
    pub fn is_flat(&self) -> bool {
        self.flat
    }

    /// Height (m) at the start of the step.
    pub fn start_height(&self) -> f64 {
        self.z0
    }

    /// Height (m) at the end of the step.
    pub fn end_height(&self) -> f64 {
        self.z1
    }

    /// Height and rate `tau` into the step.
    pub fn at(&self, tau: f64) -> (f64, f64) {
        if self.flat {
            return (0.0, 0.0);
        }
        let u = tau / self.span;
        let (u2, u3) = (u * u, u * u * u);
        let (m0, m1) = (self.r0 * self.span, self.r1 * self.span);
        let z = (2.0 * u3 - 3.0 * u2 + 1.0) * self.z0
            + (u3 - 2.0 * u2 + u) * m0
            + (-2.0 * u3 + 3.0 * u2) * self.z1
            + (u3 - u2) * m1;
        let dz = (6.0 * u2 - 6.0 * u) * self.z0
            + (3.0 * u2 - 4.0 * u + 1.0) * m0
            + (-6.0 * u2 + 6.0 * u) * self.z1
            + (3.0 * u2 - 2.0 * u) * m1;
        (z, dz / self.span)
    }
}

fn track_under(track: &Track, x: f64, t: f64) -> (f64, f64) {
    if track.is_flat() {
        (0.0, 0.0)
    } else {
        track.under(x, t)
    }
}
