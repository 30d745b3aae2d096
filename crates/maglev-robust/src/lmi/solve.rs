//! Handing a posed problem to its backend.

use super::check::Solution;
use super::problem::{Backend, LmiError, Problem};

impl Problem {
    /// Maps the problem onto its backend, solves it and re-checks every
    /// constraint at the returned point: clarabel gets its standard form (a
    /// feasibility problem with
    /// [`early_stop`](super::SolveOptions::early_stop) is solved again to
    /// full accuracy when the early point fails the re-check), the dense
    /// backend its blocks. Either way the f64 re-check decides.
    pub fn solve(&self) -> Result<Solution, LmiError> {
        let feasibility = self.cost.iter().all(|c| *c == 0.0);
        match self.options.backend {
            Backend::Dense => return self.solve_dense(),
            Backend::Structured => return Err(LmiError::NotGeneral),
            Backend::Clarabel => {}
        }
        let sol = self.solve_once(self.options.early_stop && feasibility)?;
        if sol.status == "CallbackTerminated" && !sol.verified() {
            return self.solve_once(false);
        }
        Ok(sol)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nonsymmetric_lmi_is_rejected() {
        let mut p = Problem::new();
        let y = p.matrix(2, 2);
        p.psd("Y", y.expr(), 0.0);
        assert!(matches!(p.solve(), Err(LmiError::NotSymmetric { .. })));
    }
}
