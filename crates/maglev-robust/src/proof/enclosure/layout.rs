//! The reduced post-fault state, the box around the equilibrium, and the
//! equilibrium itself.

use crate::scaling::StateScaling;
use maglev_model::units::{Current, Gap};

/// The car body's box, in units of the beam's: the car moves more slowly
/// and further than the beam relative to the rail.
pub const CAR_BOX: f64 = 4.0;

/// The reduced post-fault state layout.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Working magnets (0-based), in state order.
    pub working: Vec<usize>,
}

impl Layout {
    pub fn nw(&self) -> usize {
        self.working.len()
    }
    pub fn n(&self) -> usize {
        8 + self.nw()
    }
    pub fn cur(&self, k: usize) -> usize {
        4 + k
    }
    pub fn y(&self, l: usize) -> usize {
        4 + self.nw() + l
    }
    pub fn yd(&self, l: usize) -> usize {
        6 + self.nw() + l
    }
    /// The box of `shape` (SI half-widths per state), each state widened
    /// to at least `fit ×` its entry of `reach` (e.g. the distance of the
    /// fault-instant state from the equilibrium) when given.
    pub fn boxed(&self, shape: BoxShape, reach: Option<(&[f64], f64)>) -> ProofBox {
        let (gap, current) = (shape.gap.m(), shape.current.a());
        let mut half = vec![gap; self.n()];
        for l in 0..2 {
            half[2 + l] = shape.rate;
            half[self.y(l)] = CAR_BOX * gap;
            half[self.yd(l)] = CAR_BOX * shape.rate;
        }
        for k in 0..self.nw() {
            half[self.cur(k)] = current;
        }
        if let Some((r, fit)) = reach {
            for (h, r) in half.iter_mut().zip(r) {
                *h = h.max(fit * r.abs());
            }
        }
        ProofBox { half }
    }

    /// The scaling `x_s = T x` of a box: each state in units of the box's
    /// half-width, so that the box is the unit cube and the LMI data are
    /// well scaled. The interval code applies the same diagonal `T` in
    /// outward-rounded arithmetic.
    pub fn scaling(&self, b: &ProofBox) -> StateScaling {
        StateScaling::new(&b.half.iter().map(|h| 1.0 / h).collect::<Vec<_>>())
    }

    /// Human names of the states.
    pub fn name(&self, s: usize) -> String {
        match s {
            0 | 1 => format!("c{}", s + 1),
            2 | 3 => format!("ċ{}", s - 1),
            _ if s < 4 + self.nw() => format!("i{}", self.working[s - 4] + 1),
            _ if s < 6 + self.nw() => format!("y{}", s - 3 - self.nw()),
            _ => format!("ẏ{}", s - 5 - self.nw()),
        }
    }
}

/// The box around `x*` (SI half-widths of gaps, rates, working currents).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BoxShape {
    /// End gaps (and the car's springs, [`CAR_BOX`] times wider).
    pub gap: Gap,
    /// End gap rates (m/s).
    pub rate: f64,
    /// Working currents.
    pub current: Current,
}

impl BoxShape {
    pub fn scaled(self, s: f64) -> Self {
        Self {
            gap: self.gap * s,
            rate: self.rate * s,
            current: self.current * s,
        }
    }
}

/// The box `B = x* ± half` (SI half-widths per reduced state): part of the
/// certificate.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProofBox {
    pub half: Vec<f64>,
}

/// Why a box cannot be enclosed.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxOutside(pub String);

/// The post-fault equilibrium the box is centred on (SI, reduced layout:
/// car `y* = c*`) and the law's voltages there.
#[derive(Debug, Clone, PartialEq)]
pub struct Centre {
    pub x: Vec<f64>,
    pub u: Vec<f64>,
    /// Where the certificate is centred on each parameter's own
    /// equilibrium `x*(θ)` rather than on `x` (a fault that moves nothing,
    /// over a parameter spread): the enclosure of `x*(θ)` over the spread
    /// (Krawczyk's box, reduced layout). The error `e = x − x*(θ)` then has
    /// no residual drift, since `f(x*(θ); θ) = 0` for every `θ`; the box
    /// must hold that enclosure plus the ellipsoid.
    pub per_parameter: Option<Vec<crate::proof::interval::Interval>>,
}
