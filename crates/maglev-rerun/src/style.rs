//! The colours of a recording, in one place: the magnets' health (3D view,
//! eigenvalue planes), the event levels, the plot palette of a module's
//! magnets and the colours of the static bodies.

use maglev_sim::recorder::{EventLevel, MagnetHealth};

/// Colour of a healthy magnet in the 3D view.
pub const HEALTHY_COLOR: [u8; 3] = [40, 190, 70];
/// Colour of a failed magnet (fault on the magnet, its chopper or sensor).
pub const FAILED_COLOR: [u8; 3] = [225, 35, 35];
/// Colour of a saturated magnet (chopper at its voltage limit).
pub const SATURATED_COLOR: [u8; 3] = [255, 150, 0];

/// Plot colours of magnets 1..4 of a module (repeating for more).
pub(crate) const MAGNET_COLORS: [[u8; 3]; 4] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [148, 103, 189],
];

/// Colour of a beam, the car body and the track.
pub(crate) const BEAM_COLOR: [u8; 3] = [110, 110, 120];
pub(crate) const CAR_BODY_COLOR: [u8; 3] = [90, 120, 200];
pub(crate) const TRACK_COLOR: [u8; 3] = [150, 150, 160];

/// The colour of a magnet in the 3D view.
pub(crate) fn health_color(h: MagnetHealth) -> [u8; 3] {
    match h {
        MagnetHealth::Healthy => HEALTHY_COLOR,
        MagnetHealth::Failed => FAILED_COLOR,
        MagnetHealth::Saturated => SATURATED_COLOR,
    }
}

/// The colour of an event's text and of its marker on the gap plot.
pub(crate) fn level_color(level: EventLevel) -> [u8; 3] {
    match level {
        EventLevel::Info => [70, 150, 255],
        EventLevel::Warn => SATURATED_COLOR,
        EventLevel::Error => FAILED_COLOR,
    }
}

/// Half way to white: a magnet's command beside its voltage.
pub(crate) fn lighter(c: [u8; 3]) -> [u8; 3] {
    c.map(|v| (v as u16 + (255 - v as u16) / 2) as u8)
}

/// Opaque RGBA as Rerun's `Color` stores it.
pub(crate) fn rgba(c: [u8; 3]) -> u32 {
    u32::from_be_bytes([c[0], c[1], c[2], 255])
}
