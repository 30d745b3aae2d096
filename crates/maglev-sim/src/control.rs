//! The controller of each carrier, sampled at its own rate and held.
//!
//! The laws are maglev-control's: seed 001's [`WeightedLaw`] per module, or
//! seed 000's [`DoubleLoop`] per magnet (each fed with its suspension point's
//! gap sensor and its own current).

use crate::vehicle::Carrier;
use maglev_control::double_loop::{DoubleLoop, DoubleLoopGains};
use maglev_control::law::WeightedLaw;
use maglev_control::{FaultMode, ModuleGain};
use maglev_model::module::{ModuleModel, ModuleState, OperatingPoint};
use nalgebra::DMatrix;

/// Which law every carrier runs, with its gains.
// Built once per run and read at construction: the 4×8 gain inline costs
// nothing, boxing it would only make matching on it clumsier.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum LawSpec {
    /// `U = L(R − αK'(X − X_ref))` per module (seed 001).
    Weighted { gain: ModuleGain, alpha: f64 },
    /// `u = kp(z − z_ref) + kd ż + kI∫(z − z_ref) − kc i` per magnet (seed 000).
    DoubleLoop(DoubleLoopGains),
}

impl LawSpec {
    pub fn name(&self) -> &'static str {
        match self {
            LawSpec::Weighted { .. } => "weighted state feedback",
            LawSpec::DoubleLoop(_) => "double loop",
        }
    }
}

/// A gap sensor's reading at a controller sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// Gap (m).
    pub gap: f64,
    /// Gap rate (m/s).
    pub rate: f64,
}

/// How a carrier's commands change with what its law reads. Both laws are
/// affine in the point readings and the currents, so these are constants
/// (the double loop's integrators aside).
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    /// `∂u_j/∂gap_p` (V/m): magnets × points.
    pub gap: DMatrix<f64>,
    /// `∂u_j/∂rate_p` (V·s/m): magnets × points.
    pub rate: DMatrix<f64>,
    /// `∂u_j/∂i_l` (V/A): magnets × magnets.
    pub current: DMatrix<f64>,
}

#[derive(Debug, Clone, PartialEq)]
enum Law {
    Weighted(Box<WeightedLaw>),
    DoubleLoop(Vec<DoubleLoop>),
}

/// The controller of one carrier.
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    law: Law,
    /// Suspension point of each magnet (local index).
    point_of: Vec<usize>,
}

impl Controller {
    /// The controller for `carrier`; the weighted law regulates to the
    /// operating point `op` of `model` and needs a 4-magnet module.
    pub fn new(
        spec: &LawSpec,
        carrier: &Carrier,
        model: Option<(&ModuleModel, &OperatingPoint)>,
    ) -> Result<Self, String> {
        let n = carrier.magnet_x.len();
        let point_of = (0..n)
            .map(|j| {
                carrier
                    .points
                    .iter()
                    .position(|p| p.magnets.contains(&j))
                    .unwrap_or(0)
            })
            .collect();
        let law = match (spec, model) {
            (LawSpec::Weighted { gain, alpha }, Some((model, op))) if n == 4 => {
                Law::Weighted(Box::new(WeightedLaw::new(*gain, *alpha, model, op)))
            }
            (LawSpec::Weighted { .. }, _) => {
                return Err(format!(
                    "the weighted state feedback drives a 4-magnet module, not {n} magnet(s)"
                ))
            }
            (LawSpec::DoubleLoop(g), _) => Law::DoubleLoop(vec![DoubleLoop::new(*g, None); n]),
        };
        Ok(Self { law, point_of })
    }

    /// The weighted law, if that is this controller's.
    pub fn weighted_law(&self) -> Option<&WeightedLaw> {
        match &self.law {
            Law::Weighted(law) => Some(law),
            Law::DoubleLoop(_) => None,
        }
    }

    /// The law's [`Sensitivity`]: the weighted law's `−αK'` split by what
    /// it reads; an error for the double loop, whose integrators are states
    /// of their own.
    pub fn sensitivity(&self) -> Result<Sensitivity, String> {
        let Law::Weighted(law) = &self.law else {
            return Err("the double loop's integrators are states the vehicle's \
                        linearisation does not model: use the weighted state feedback"
                .into());
        };
        // `update` reads [end1 gap, end2 gap, end1 rate, end2 rate, i1..i4].
        let k = |j: usize, col: usize| -law.alpha * law.gain[(j, col)];
        let n = self.point_of.len();
        Ok(Sensitivity {
            gap: DMatrix::from_fn(n, 2, k),
            rate: DMatrix::from_fn(n, 2, |j, p| k(j, 2 + p)),
            current: DMatrix::from_fn(n, n, |j, l| k(j, 4 + l)),
        })
    }

    /// The voltages the law asks for, one per magnet, from the sensor
    /// readings of the carrier's points, the measured currents and the gap
    /// reference; `period` is the sample period (the integrator's step).
    /// Inline: the loop over the carriers compiles it for AVX.
    #[inline(always)]
    pub fn update(
        &mut self,
        points: &[Reading],
        currents: &[f64],
        reference: f64,
        period: f64,
        out: &mut [f64],
    ) {
        match &mut self.law {
            Law::Weighted(law) => {
                // Built whole, not element by element into memory: the
                // product's vector loads would wait on the scalar stores.
                let &[i1, i2, i3, i4] = currents else {
                    unreachable!("the weighted law drives 4 magnets (`Controller::new`)")
                };
                let (p1, p2) = (points[0], points[1]);
                let x = ModuleState::from([p1.gap, p2.gap, p1.rate, p2.rate, i1, i2, i3, i4]);
                law.set_gap_reference(reference, reference);
                let u = law.voltage(&x, FaultMode::HEALTHY);
                // Element by element: a copy of unknown length is a call.
                for (o, &v) in out.iter_mut().zip(u.iter()) {
                    *o = v;
                }
            }
            Law::DoubleLoop(loops) => {
                for (j, dl) in loops.iter_mut().enumerate() {
                    let p = points[self.point_of[j]];
                    out[j] = dl.voltage(p.gap, p.rate, currents[j], reference, period);
                }
            }
        }
    }
}
