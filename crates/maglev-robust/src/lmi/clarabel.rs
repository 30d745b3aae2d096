//! The problem in clarabel's conic standard form `s = b − A x ∈ K`, and
//! clarabel's solve of it.

use super::check::Solution;
use super::expr::Affine;
use super::problem::{GeoMean, LmiError, Problem};
use crate::svec::svec_into;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultInfo, DefaultSettingsBuilder, DefaultSolver, IPSolver, SupportedConeT,
};

impl Problem {
    /// clarabel's solve; `early_stop` ends it at a negligible primal
    /// residual ([`SolveOptions::early_stop`](super::SolveOptions::early_stop)).
    pub(super) fn solve_once(&self, early_stop: bool) -> Result<Solution, LmiError> {
        let (a, data) = self.standard_form()?;
        let settings = DefaultSettingsBuilder::default()
            .max_iter(self.options.max_iter)
            .tol_gap_abs(self.options.tol)
            .tol_gap_rel(self.options.tol)
            .tol_feas(self.options.tol)
            .direct_solve_method(self.options.linear_solver.to_owned())
            .max_threads(1)
            .verbose(self.options.verbose)
            .build()
            .expect("the layer's settings are valid");
        let p = CscMatrix::zeros((self.n_vars, self.n_vars));
        let mut solver = DefaultSolver::new(&p, &self.cost, &a, &data.b, &data.cones, settings)?;
        if early_stop {
            // Residual negligible and κ/τ small: the iterate is a point, not
            // an infeasibility certificate in the making.
            solver.set_termination_callback(|info: &DefaultInfo<f64>| {
                info.iterations >= 3 && info.res_primal < 1e-10 && info.ktratio < 1.0
            });
        }
        solver.solve();
        let s = &solver.solution;
        let checks = self.check(&s.x);
        Ok(Solution {
            status: format!("{:?}", s.status),
            objective: self.cost.iter().zip(&s.x).map(|(c, x)| c * x).sum(),
            iterations: s.iterations,
            x: s.x.clone(),
            checks,
        })
    }

    /// The constraints in clarabel's form `s = b − A x ∈ K`.
    fn standard_form(&self) -> Result<(CscMatrix<f64>, StandardForm), LmiError> {
        let mut out = StandardForm::default();
        for eq in &self.equalities {
            out.push_equality(&eq.expr);
        }
        for lmi in &self.lmis {
            out.push_lmi(&lmi.solver_form()?);
        }
        for g in &self.geo_means {
            out.push_geo_mean(g);
        }
        let a = CscMatrix::new_from_triplets(
            out.b.len(),
            self.n_vars,
            std::mem::take(&mut out.rows),
            std::mem::take(&mut out.cols),
            std::mem::take(&mut out.vals),
        );
        Ok((a, out))
    }
}

#[derive(Default)]
struct StandardForm {
    b: Vec<f64>,
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

impl StandardForm {
    /// `s = svec(F(x)) = svec(F0) + Σ x_k svec(F_k)`, so `b = svec(F0)` and
    /// column `k` of `A` is `−svec(F_k)`. A 1×1 LMI is a nonnegative-cone row.
    fn push_lmi(&mut self, e: &Affine) {
        let n = e.shape().0;
        let row0 = self.b.len();
        svec_into(&e.constant, &mut self.b);
        let mut packed = Vec::with_capacity(n * (n + 1) / 2);
        for (k, f) in &e.terms {
            packed.clear();
            svec_into(f, &mut packed);
            for (r, v) in packed.iter().enumerate() {
                if *v != 0.0 {
                    self.rows.push(row0 + r);
                    self.cols.push(*k);
                    self.vals.push(-v);
                }
            }
        }
        self.cones.push(if n == 1 {
            SupportedConeT::NonnegativeConeT(1)
        } else {
            SupportedConeT::PSDTriangleConeT(n)
        });
    }

    /// `s = vec F(x)` in the zero cone.
    fn push_equality(&mut self, e: &Affine) {
        let (rows, cols) = e.shape();
        let row0 = self.b.len();
        self.b.extend(e.constant.iter());
        for (k, f) in &e.terms {
            for (r, v) in f.iter().enumerate() {
                if *v != 0.0 {
                    self.rows.push(row0 + r);
                    self.cols.push(*k);
                    self.vals.push(-v);
                }
            }
        }
        self.cones.push(SupportedConeT::ZeroConeT(rows * cols));
    }

    /// `s = (u_1(x), …, u_n(x), w(x))` in `GenPowerConeT([1/n; n], 1)`.
    fn push_geo_mean(&mut self, g: &GeoMean) {
        for e in g.u.iter().chain(std::iter::once(&g.w)) {
            let row = self.b.len();
            self.b.push(e.constant[(0, 0)]);
            for (k, f) in &e.terms {
                self.rows.push(row);
                self.cols.push(*k);
                self.vals.push(-f[(0, 0)]);
            }
        }
        let n = g.u.len();
        self.cones
            .push(SupportedConeT::GenPowerConeT(vec![1.0 / n as f64; n], 1));
    }
}
