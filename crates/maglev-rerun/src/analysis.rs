//! The linear and conic analyses of the fault modes as recording data, so
//! that `maglev certify` and `maglev sweep` can show them beside the traces.
//!
//! Per mode, under the mode's prefix (e.g. `mode09`):
//!
//! | path | what |
//! | --- | --- |
//! | `analysis/eigenvalues` | Points2D: closed-loop eigenvalues at the nominal point, green if stable, red if not |
//! | `analysis/eigenvalues_delta_a` | Points2D: the same with seed 001's `ΔA` (grey) |
//! | `analysis/imaginary_axis` | LineStrips2D: the stability boundary `Re λ = 0` |
//! | `analysis/certificate` | TextDocument (markdown): the verdicts and certificate figures |
//!
//! The eigenvalues of a module span four decades (−8000 to −2 1/s), so the
//! plane is drawn on symmetric-log axes, `x ↦ sign(x)·log10(1 + |x|)`; the
//! labels (shown on hover) give the true values. Across modes, [`ModeChart`]s are bar charts
//! at `analysis/{name}` over the mode numbers.

use rerun::{BarChart, LineStrips2D, MediaType, Points2D, RecordingStream, TextDocument};

use crate::error::RerunError;
use crate::paths::entity;
use crate::style::{FAILED_COLOR, HEALTHY_COLOR};

/// The analyses of one fault mode.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeAnalysis {
    /// The subtree of the mode, e.g. `mode09` (as the sweep's case slug).
    pub prefix: String,
    /// What a user reads, e.g. `mode 9 {1,4}`.
    pub title: String,
    /// Closed-loop eigenvalues at the nominal point, `(re, im)` in 1/s.
    pub eigenvalues: Vec<(f64, f64)>,
    /// The same with seed 001's `ΔA`.
    pub eigenvalues_delta_a: Vec<(f64, f64)>,
    /// The verdicts and certificate figures as markdown.
    pub document: String,
}

/// One figure per mode, drawn as a bar chart over the mode numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeChart {
    /// Entity name under `analysis/`, e.g. `decay_rate`.
    pub name: String,
    /// The view's title, with the unit, e.g. `proven decay rate [1/s]`.
    pub title: String,
    /// The mode numbers (the bars' abscissa).
    pub modes: Vec<f64>,
    /// The value of each mode, in the order of `modes`.
    pub values: Vec<f64>,
}

impl ModeAnalysis {
    /// `{prefix}/analysis/{rel}` (`{prefix}/analysis` for an empty `rel`).
    pub(crate) fn path(&self, rel: &str) -> String {
        let base = if self.prefix.is_empty() {
            "analysis".to_owned()
        } else {
            format!("{}/analysis", self.prefix)
        };
        if rel.is_empty() {
            base
        } else {
            format!("{base}/{rel}")
        }
    }
}

impl ModeChart {
    pub(crate) fn path(&self) -> String {
        format!("analysis/{}", self.name)
    }
}

/// `sign(x)·log10(1 + |x|)`: keeps the sign and the decade of `x`.
pub fn symlog(x: f64) -> f64 {
    x.signum() * x.abs().ln_1p() / std::f64::consts::LN_10
}

fn plane_points(eigenvalues: &[(f64, f64)]) -> Vec<(f32, f32)> {
    eigenvalues
        .iter()
        .map(|&(re, im)| (symlog(re) as f32, symlog(im) as f32))
        .collect()
}

fn label(&(re, im): &(f64, f64)) -> String {
    if im == 0.0 {
        format!("{re:.4}")
    } else {
        format!(
            "{re:.4} {} {:.4}j",
            if im < 0.0 { "-" } else { "+" },
            im.abs()
        )
    }
}

/// Logs the analyses of `modes` and the charts across them as static data.
pub(crate) fn log(
    rec: &RecordingStream,
    modes: &[ModeAnalysis],
    charts: &[ModeChart],
) -> Result<(), RerunError> {
    for m in modes {
        let colors = m.eigenvalues.iter().map(|&(re, _)| {
            if re < 0.0 {
                HEALTHY_COLOR
            } else {
                FAILED_COLOR
            }
        });
        let points = |eigs: &[(f64, f64)], radius: f32| {
            Points2D::new(plane_points(eigs))
                .with_radii([radius])
                .with_labels(eigs.iter().map(label))
                .with_show_labels(false)
        };
        rec.log_static(
            entity(&m.path("eigenvalues")),
            &points(&m.eigenvalues, 0.14).with_colors(colors),
        )?;
        rec.log_static(
            entity(&m.path("eigenvalues_delta_a")),
            &points(&m.eigenvalues_delta_a, 0.08).with_colors([[150u8, 150, 150]]),
        )?;
        rec.log_static(
            entity(&m.path("imaginary_axis")),
            &LineStrips2D::new([[(0.0f32, -3.5f32), (0.0, 3.5)]]).with_colors([[90u8, 90, 90]]),
        )?;
        rec.log_static(
            entity(&m.path("certificate")),
            &TextDocument::new(m.document.as_str()).with_media_type(MediaType::markdown()),
        )?;
    }
    for c in charts {
        rec.log_static(
            entity(&c.path()),
            &BarChart::new(c.values.as_slice()).with_abscissa(c.modes.as_slice()),
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symlog_keeps_sign_and_decade() {
        assert_eq!(symlog(0.0), 0.0);
        assert!((symlog(9.0) - 1.0).abs() < 1e-12);
        assert!((symlog(-999.0) + 3.0).abs() < 1e-12);
    }

    #[test]
    fn labels_show_conjugate_pairs() {
        assert_eq!(label(&(-1.94, 0.0)), "-1.9400");
        assert_eq!(label(&(-2.0, -12.5)), "-2.0000 - 12.5000j");
    }
}
