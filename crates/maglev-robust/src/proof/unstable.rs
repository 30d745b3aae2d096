//! A proof, before any solve, that no certificate on an enclosure can pass
//! the check's unsaturated vertex: the solve it would take can then change
//! nothing, and [`prove`](super::prove) skips it.
//!
//! The check ([`super::check`]) proves `Ψ_0 ≺ 0` for every data point of
//! the enclosure, and by the S-procedure (`2δ dᵀy fᵀQy ≤ μ (dᵀy)² +
//! μ⁻¹ (fᵀQy)²` for `|δ| ≤ 1`, `μ > 0`) that gives
//! `M Q + Q Mᵀ ≺ 0` with `Q ≻ 0` for `M = A + B K + Σ δ_k d_k f_kᵀ + λI`,
//! for every data point and every `δ ∈ [−1, 1]^nd`: each such `M` is
//! Hurwitz. So one data point and one `δ` whose `M` is *not* Hurwitz prove
//! that the check fails there, whatever `(Q, Z, μ)` a solver returns.
//!
//! The witness is Lyapunov's: a symmetric `P` with `MᵀP + PM ≻ 0` and
//! `vᵀPv > 0` for some `v`. (Were `M` Hurwitz, `MᵀP + PM = C ≻ 0` would
//! give `P = −∫ e^{Mᵀt} C e^{Mt} dt ≺ 0`.) `P` comes from the f64 Lyapunov
//! solve `MᵀP + PM = I`; both conditions are then proven in outward-rounded
//! interval arithmetic on the enclosure's midpoints (f64 points inside its
//! intervals), `MᵀP + PM ≻ 0` by [`is_spd`]. The `δ` tried are 0, all `+1`,
//! all `−1` and each `±e_k`: on the proof table's enclosures those find
//! every unstable vertex a sample of random sign vectors finds.

use super::enclosure::{Factor, IMat, UncertainSystem};
use super::interval::Interval;
use super::spd::is_spd;
use crate::lyapunov::lyapunov;
use nalgebra::DMatrix;

/// A point of the interval: its midpoint, kept inside it.
fn inside(x: Interval) -> Interval {
    Interval::point(x.mid_rad().0.clamp(x.lo, x.hi))
}

/// The midpoint data of the unsaturated vertex: `A + B K` and the rank-one
/// terms `d_k f_kᵀ` (at that vertex `Δv_j = K_j e`), as point intervals.
struct Vertex {
    a_cl: IMat,
    terms: Vec<(Vec<Interval>, Vec<Interval>)>,
}

impl Vertex {
    fn of(sys: &UncertainSystem) -> Self {
        let n = sys.layout.n();
        let k: IMat = sys
            .k
            .iter()
            .map(|r| r.iter().map(|&x| inside(x)).collect())
            .collect();
        let a_cl = (0..n)
            .map(|i| {
                (0..n)
                    .map(|c| {
                        (0..k.len()).fold(inside(sys.a[i][c]), |acc, j| {
                            acc + inside(sys.b[i][j]) * k[j][c]
                        })
                    })
                    .collect()
            })
            .collect();
        let terms = sys
            .deltas
            .iter()
            .map(|d| {
                let f = match &d.f {
                    Factor::State(f) => f.iter().map(|&x| inside(x)).collect(),
                    Factor::Input(j, p) => k[*j].iter().map(|&x| x * *p).collect(),
                };
                (d.d.iter().map(|&x| inside(x)).collect(), f)
            })
            .collect();
        Self { a_cl, terms }
    }

    /// `M = A + B K + Σ δ_k d_k f_kᵀ + λI` (interval: it holds the exact
    /// value at the midpoint data).
    fn shifted(&self, lambda: f64, delta: &[f64]) -> IMat {
        let mut m = self.a_cl.clone();
        for ((d, f), &s) in self.terms.iter().zip(delta) {
            if s == 0.0 {
                continue;
            }
            for (row, &di) in m.iter_mut().zip(d) {
                for (x, &fc) in row.iter_mut().zip(f) {
                    *x = *x + di * fc * s;
                }
            }
        }
        for (i, row) in m.iter_mut().enumerate() {
            row[i] = row[i] + Interval::point(lambda);
        }
        m
    }
}

/// The `δ` tried, in order: 0, all `+1`, all `−1`, each `±e_k`.
fn candidates(nd: usize) -> impl Iterator<Item = Vec<f64>> {
    let fill = move |v: f64| vec![v; nd];
    let unit = move |k: usize, s: f64| {
        let mut e = vec![0.0; nd];
        e[k] = s;
        e
    };
    [fill(0.0), fill(1.0), fill(-1.0)]
        .into_iter()
        .chain((0..nd).flat_map(move |k| [unit(k, 1.0), unit(k, -1.0)]))
}

/// Proves that the interval matrix `m` holds no Hurwitz matrix: Lyapunov's
/// witness `P` (module documentation). `false` when none is found.
fn not_hurwitz(m: &IMat) -> bool {
    let n = m.len();
    let mid = DMatrix::from_fn(n, n, |i, j| m[i][j].mid_rad().0);
    let Ok(p) = lyapunov(&mid, &-DMatrix::<f64>::identity(n, n)) else {
        return false;
    };
    // Exactly symmetric, as the witness must be.
    let p = DMatrix::from_fn(n, n, |i, j| p[(i.min(j), i.max(j))]);
    let pt = |i: usize, j: usize| Interval::point(p[(i, j)]);
    let lyap: IMat = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    (0..n).fold(Interval::point(0.0), |acc, l| {
                        acc + m[l][i] * pt(l, j) + pt(i, l) * m[l][j]
                    })
                })
                .collect()
        })
        .collect();
    is_spd(&lyap).proven && has_positive_direction(&p)
}

/// Some `v` with `vᵀPv > 0`, proven: a positive diagonal entry, or the
/// eigenvector of `P`'s largest eigenvalue evaluated in interval arithmetic.
fn has_positive_direction(p: &DMatrix<f64>) -> bool {
    if p.diagonal().iter().any(|&x| x > 0.0) {
        return true;
    }
    let eig = p.clone().symmetric_eigen();
    let top = eig.eigenvalues.imax();
    let v = eig.eigenvectors.column(top);
    let n = p.nrows();
    let quad = (0..n).fold(Interval::point(0.0), |acc, i| {
        (0..n).fold(acc, |acc, j| {
            acc + Interval::point(v[i]) * Interval::point(p[(i, j)]) * Interval::point(v[j])
        })
    });
    quad.lo > 0.0
}

/// True when no certificate of decay rate `lambda` on `sys` can pass the
/// check: some `δ` makes the unsaturated vertex's loop, shifted by `λ`, not
/// Hurwitz at the enclosure's midpoints (module documentation).
pub fn unsaturated_vertex_fails(sys: &UncertainSystem, lambda: f64) -> bool {
    let vertex = Vertex::of(sys);
    candidates(sys.deltas.len()).any(|delta| not_hurwitz(&vertex.shifted(lambda, &delta)))
}
