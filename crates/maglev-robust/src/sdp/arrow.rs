//! The Schur complement of a problem whose variables split into shared
//! ones and ones of a single block: arrow-shaped, factored with each
//! block's own variables eliminated first ([`super::structured`]'s Newton
//! systems).

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

/// The Schur complement `M`, equilibrated (`D M D`), with the block-local
/// variables eliminated first: `M` is arrow-shaped, a dense corner over the
/// shared variables and one diagonal block per block's own variables.
pub(super) struct Arrow {
    globals: Vec<usize>,
    equil: DVector<f64>,
    groups: Vec<Group>,
    reduced: Cholesky<f64, Dyn>,
}

/// One block's local variables `L`: the Cholesky factor `F` of `M_LL`
/// (none when the block has no local variables) and `H = F⁻¹ M_LG`, so that
/// eliminating them subtracts `HᵀH` from the shared corner; equilibrated.
struct Group {
    vars: Vec<usize>,
    equil: DVector<f64>,
    factor: Option<DMatrix<f64>>,
    h: DMatrix<f64>,
}

/// Cholesky, or with a round-off-sized regularization as the dense
/// method's Schur complement.
fn factor(m: DMatrix<f64>) -> Option<Cholesky<f64, Dyn>> {
    let n = m.nrows();
    m.clone()
        .cholesky()
        .or_else(|| (m + DMatrix::identity(n, n) * 1e-13).cholesky())
}

/// `1/√M_ii` (1 where `M_ii` is not positive).
fn equilibration(m: &DMatrix<f64>) -> DVector<f64> {
    m.diagonal()
        .map(|v: f64| if v > 0.0 { 1.0 / v.sqrt() } else { 1.0 })
}

fn scaled(m: &DMatrix<f64>, rows: &DVector<f64>, cols: &DVector<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)] * rows[i] * cols[j])
}

impl Arrow {
    /// From the shared corner `M_GG` and each block's `(M_LL, M_LG)`.
    pub(super) fn new(
        globals: &[usize],
        gg: &DMatrix<f64>,
        locals: &[Vec<usize>],
        parts: Vec<(DMatrix<f64>, DMatrix<f64>)>,
    ) -> Option<Self> {
        let equil = equilibration(gg);
        let mut reduced = scaled(gg, &equil, &equil);
        let mut groups = Vec::with_capacity(parts.len());
        for (vars, (ll, lg)) in locals.iter().zip(parts) {
            let el = equilibration(&ll);
            let lg = scaled(&lg, &el, &equil);
            let (factor, h) = if vars.is_empty() {
                (None, lg)
            } else {
                let f = factor(scaled(&ll, &el, &el))?.unpack();
                let h = f.solve_lower_triangular(&lg)?;
                reduced -= h.transpose() * &h;
                (Some(f), h)
            };
            groups.push(Group {
                vars: vars.clone(),
                equil: el,
                factor,
                h,
            });
        }
        Some(Self {
            globals: globals.to_vec(),
            equil,
            groups,
            reduced: factor(reduced)?,
        })
    }

    /// `M⁻¹ r`.
    pub(super) fn solve(&self, r: &DVector<f64>) -> DVector<f64> {
        let pick = |vars: &[usize], e: &DVector<f64>| {
            DVector::from_iterator(
                vars.len(),
                vars.iter().zip(e.iter()).map(|(&i, d)| r[i] * d),
            )
        };
        let mut rg = pick(&self.globals, &self.equil);
        // w = F⁻¹ r_L per block; the corner's right-hand side loses Hᵀw.
        let ws: Vec<Option<DVector<f64>>> = self
            .groups
            .iter()
            .map(|g| {
                let w = g
                    .factor
                    .as_ref()?
                    .solve_lower_triangular(&pick(&g.vars, &g.equil))?;
                rg -= g.h.tr_mul(&w);
                Some(w)
            })
            .collect();
        let yg = self.reduced.solve(&rg);
        let mut y = DVector::zeros(r.len());
        for ((&i, v), d) in self.globals.iter().zip(yg.iter()).zip(self.equil.iter()) {
            y[i] = v * d;
        }
        for (g, w) in self.groups.iter().zip(ws) {
            // y_L = F⁻ᵀ (w − H y_G).
            let yl = w.and_then(|w| {
                g.factor
                    .as_ref()?
                    .tr_solve_lower_triangular(&(w - &g.h * &yg))
            });
            if let Some(yl) = yl {
                for ((&i, v), d) in g.vars.iter().zip(yl.iter()).zip(g.equil.iter()) {
                    y[i] = v * d;
                }
            }
        }
        y
    }
}
