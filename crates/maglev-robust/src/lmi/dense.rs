//! The problem as blocks of the dense interior-point method ([`crate::sdp`]),
//! and its solve.

use super::check::Solution;
use super::problem::{LmiError, Problem};
use crate::sdp;
use nalgebra::DVector;

impl Problem {
    /// The dense backend ([`sdp`]): each LMI (with its shift) one block,
    /// divided by its largest data matrix; a feasibility problem stops at
    /// the first strictly feasible point.
    pub(super) fn solve_dense(&self) -> Result<Solution, LmiError> {
        if !self.equalities.is_empty() {
            return Err(LmiError::Unsupported("equality constraints"));
        }
        if !self.geo_means.is_empty() {
            return Err(LmiError::Unsupported("geometric-mean cones"));
        }
        let mut blocks = Vec::with_capacity(self.lmis.len());
        for lmi in &self.lmis {
            let e = lmi.solver_form()?;
            // The largest data matrix: the strict margins make `F0` tiny.
            let scale = e
                .terms
                .iter()
                .map(|(_, f)| f.norm())
                .fold(e.constant.norm(), f64::max)
                .max(f64::MIN_POSITIVE);
            // Affine keeps one term per variable, as a block wants.
            blocks.push(sdp::Block {
                c: &e.constant / scale,
                a: e.terms.iter().map(|(k, f)| (*k, -f / scale)).collect(),
            });
        }
        let problem = sdp::Sdp::new(&blocks, -DVector::from_column_slice(&self.cost));
        let settings = sdp::Settings {
            max_iter: self.options.max_iter,
            tol: self.options.tol,
        };
        let out = if self.cost.iter().all(|c| *c == 0.0) {
            problem.feasibility(&settings)
        } else {
            problem.solve(&settings)
        };
        let x: Vec<f64> = out.y.iter().copied().collect();
        Ok(Solution {
            status: out.status.name().to_owned(),
            objective: self.cost.iter().zip(&x).map(|(c, x)| c * x).sum(),
            iterations: out.iterations,
            checks: self.check(&x),
            x,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lmi::{Affine, Backend, SolveOptions};
    use nalgebra::DMatrix;

    /// A stable, non-normal 4×4 matrix (upper triangular but for one small
    /// entry).
    fn stable() -> DMatrix<f64> {
        DMatrix::from_row_slice(
            4,
            4,
            &[
                -1.0, 5.0, 0.0, 0.3, 0.0, -2.0, 3.0, 0.0, 0.01, 0.0, -0.5, 1.0, 0.0, 0.0, 0.0, -3.0,
            ],
        )
    }

    /// `AᵀP + PA = −I` through the Kronecker form
    /// `(I ⊗ Aᵀ + Aᵀ ⊗ I) vec P = −vec I`.
    fn lyapunov(a: &DMatrix<f64>) -> DMatrix<f64> {
        let n = a.nrows();
        let i = DMatrix::<f64>::identity(n, n);
        let k = i.kronecker(&a.transpose()) + a.transpose().kronecker(&i);
        let rhs = -DVector::from_column_slice(i.as_slice());
        let v = k.lu().solve(&rhs).expect("A and -A share no eigenvalue");
        DMatrix::from_column_slice(n, n, v.as_slice())
    }

    fn with(backend: Backend) -> Problem {
        Problem::with_options(SolveOptions {
            backend,
            ..SolveOptions::default()
        })
    }

    /// min tr P s.t. AᵀP + PA + I ≼ 0: every feasible P dominates the
    /// Lyapunov solution, so it is the optimum. Both backends reach it to
    /// 1e-6 relative (the solvers' tolerance is 1e-8 on a problem with
    /// entries of order 1).
    #[test]
    fn both_backends_find_the_lyapunov_solution() {
        let a = stable();
        assert!(a.complex_eigenvalues().iter().all(|l| l.re < 0.0));
        let want = lyapunov(&a);
        for backend in [Backend::Dense, Backend::Clarabel] {
            let mut prob = with(backend);
            let p = prob.symmetric(4).expr();
            let lmi = p.lmul(&a.transpose()).sym() + Affine::constant(DMatrix::identity(4, 4));
            prob.nsd("AᵀP + PA + I", lmi, 0.0);
            prob.minimize(&p.trace());
            let sol = prob.solve().unwrap();
            assert!(sol.verified(), "{backend:?}: {}", sol.status);
            let got = sol.eval(&p);
            assert!(
                (&got - &want).norm() < 1e-6 * want.norm(),
                "{backend:?}: {got} vs {want}"
            );
        }
    }

    /// A Lyapunov matrix with P ≽ I exists for a stable A and not for an
    /// unstable one; the dense backend's feasibility answer says which, and
    /// its point passes the f64 re-check.
    #[test]
    fn dense_feasibility_tells_stable_from_unstable() {
        for (shift, stable_loop) in [(0.0, true), (1.0, false)] {
            let a = stable() + DMatrix::identity(4, 4) * shift;
            let mut prob = with(Backend::Dense);
            let p = prob.symmetric(4).expr();
            prob.psd(
                "P - I",
                p.clone() - Affine::constant(DMatrix::identity(4, 4)),
                0.0,
            );
            prob.strict_nsd("AᵀP + PA", p.lmul(&a.transpose()).sym());
            let sol = prob.solve().unwrap();
            assert_eq!(sol.verified(), stable_loop, "shift {shift}: {}", sol.status);
            assert_eq!(
                sol.solver_claims_infeasible(),
                !stable_loop,
                "shift {shift}"
            );
        }
    }

    /// An infeasible optimization (no infeasibility detection there): the
    /// iteration ends without a verified point instead of claiming one.
    #[test]
    fn dense_optimization_of_an_infeasible_problem_is_not_verified() {
        let a = stable() + DMatrix::identity(4, 4) * 1.0;
        let mut prob = with(Backend::Dense);
        let p = prob.symmetric(4).expr();
        let lmi = p.lmul(&a.transpose()).sym() + Affine::constant(DMatrix::identity(4, 4));
        prob.nsd("AᵀP + PA + I", lmi, 0.0);
        prob.minimize(&p.trace());
        let sol = prob.solve().unwrap();
        assert!(!sol.verified(), "{}", sol.status);
        assert!(!sol.solver_claims_solved(), "{}", sol.status);
    }

    #[test]
    fn dense_backend_refuses_what_it_cannot_pose() {
        let mut prob = with(Backend::Dense);
        let p = prob.symmetric(2).expr();
        prob.psd("P", p.clone(), 0.0);
        prob.equal(
            "tr P = 2",
            p.trace() - Affine::constant(DMatrix::from_element(1, 1, 2.0)),
        );
        let err = prob.solve().unwrap_err();
        assert!(err.to_string().contains("equality"), "{err}");
    }
}
