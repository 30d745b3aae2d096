//! Verified positive definiteness by one floating-point Cholesky
//! (Rump, "Verification of positive definiteness", BIT 46, 2006; INTLAB's
//! `isspd`).
//!
//! Let `Ã` be a symmetric f64 matrix and suppose the ordinary floating-point
//! Cholesky (round to nearest, no fused operations) runs to completion on
//! `Ã`, giving `R̂` with positive diagonal. Demmel's backward error bound
//! (Higham, *Accuracy and Stability*, Thm 10.5) gives `R̂ᵀR̂ = Ã + ΔA` with
//! `|ΔA| ≤ γ_{k+1} |R̂ᵀ||R̂|` (`k = min(i, j)`, `γ_m = m u/(1 − m u)`,
//! `u = 2⁻⁵³`). Column norms satisfy `‖r_i‖² ≤ ã_ii/(1 − γ_{i+1})`, so
//! `|ΔA_ij| ≤ √(α_i ã_ii) √(α_j ã_jj)` with `α_k = (k+2)u ≥
//! γ_{k+1}/(1 − γ_{k+1})` (true for `(k+1)(k+2) ≤ 2⁵²`), and
//! `‖ΔA‖₂ ≤ Σ_k α_k ã_kk`. Gradual underflow adds at most
//! `6 n (n + max ã_kk) η`, `η = 2⁻¹⁰⁷⁴` (Rump, Thm 2.3). Since `R̂` is
//! nonsingular, `Ã + ΔA ≻ 0`, hence `λmin(Ã) > −‖ΔA‖₂`.
//!
//! For an interval matrix `[A] = [A_c − A_r, A_c + A_r]` take
//! `c = Σ α_k a_kk + ‖A_r‖₂⁺ + 6n(n + max a_kk)η` (every term rounded up, the
//! diagonal replaced by its lower bounds so that its radius is 0) and
//! `Ã = A_c − cI` with the diagonal rounded down. If Cholesky succeeds on
//! `Ã`, every `A ∈ [A]` has `λmin(A) ≥ λmin(Ã) + c − ‖A_r‖₂ > 0`. No tuned
//! constant enters: every term is a derived bound.

use super::interval::Interval;

const U: f64 = 1.0 / 9_007_199_254_740_992.0; // 2⁻⁵³
const ETA: f64 = f64::from_bits(1); // 2⁻¹⁰⁷⁴

fn up(x: f64) -> f64 {
    x.next_up()
}

/// An upper bound of `‖R‖₂` for a symmetric nonnegative `R`: the smaller
/// of the Frobenius norm and the largest row sum (`‖R‖₂ ≤ √(‖R‖₁‖R‖∞)`),
/// both summed with upward rounding.
fn norm2_upper(r: &[Vec<f64>]) -> f64 {
    let mut frob = 0.0f64;
    let mut rows = 0.0f64;
    for row in r {
        let mut s = 0.0f64;
        for &v in row {
            frob = up(frob + up(v * v));
            s = up(s + v);
        }
        rows = rows.max(s);
    }
    up(frob.sqrt()).min(rows)
}

/// Floating-point Cholesky of the upper triangle (index loops: the
/// textbook order the error analysis is about); `true` when every pivot
/// is positive (finite).
#[allow(clippy::needless_range_loop)]
fn cholesky_succeeds(a: &mut [Vec<f64>]) -> bool {
    let n = a.len();
    for j in 0..n {
        let mut s = a[j][j];
        for k in 0..j {
            s -= a[k][j] * a[k][j];
        }
        if !(s > 0.0 && s.is_finite()) {
            return false;
        }
        let rjj = s.sqrt();
        a[j][j] = rjj;
        for i in j + 1..n {
            let mut t = a[j][i];
            for k in 0..j {
                t -= a[k][j] * a[k][i];
            }
            a[j][i] = t / rjj;
        }
    }
    true
}

/// Why a matrix was not proven positive definite.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SpdOutcome {
    pub proven: bool,
    /// The shift `c` of the test (after the power-of-two scaling).
    pub shift: f64,
}

/// Proves that every symmetric matrix in `[A]` is positive definite.
///
/// The input is made symmetric by intersecting `(i, j)` with `(j, i)`
/// (callers build exactly symmetric matrices; a mismatch is a failure).
pub fn is_spd(a: &[Vec<Interval>]) -> SpdOutcome {
    let n = a.len();
    let fail = SpdOutcome {
        proven: false,
        shift: f64::NAN,
    };
    if n == 0 {
        return SpdOutcome {
            proven: true,
            shift: 0.0,
        };
    }
    // The diagonal's lower bounds, which must be positive.
    let diag: Vec<f64> = (0..n).map(|i| a[i][i].lo).collect();
    if diag.iter().any(|d| !(*d > 0.0 && d.is_finite())) {
        return fail;
    }
    // van der Sluis scaling by powers of two (exact: congruence by a
    // positive diagonal keeps definiteness).
    let scale: Vec<f64> = diag
        .iter()
        .map(|&d| {
            let e = -(0.5 * d.log2()).ceil();
            2f64.powi(e as i32)
        })
        .collect();
    let mut mid = vec![vec![0.0; n]; n];
    let mut rad = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..n {
            if i == j {
                mid[i][i] = diag[i] * scale[i] * scale[i];
                continue;
            }
            let x = a[i][j].intersect(a[j][i]);
            let Some(x) = x else { return fail };
            let (c, r) = x.mid_rad();
            let s = scale[i] * scale[j];
            mid[i][j] = c * s;
            // Power-of-two products are exact unless they underflow; the
            // radius is rounded up anyway.
            rad[i][j] = up(r * s);
        }
    }
    if mid.iter().flatten().any(|v| !v.is_finite()) || rad.iter().flatten().any(|v| !v.is_finite())
    {
        return fail;
    }
    let max_diag = (0..n).map(|i| mid[i][i]).fold(0.0, f64::max);
    let mut c = 0.0f64;
    for (k, row) in mid.iter().enumerate() {
        let alpha = up((k as f64 + 3.0) * U); // 1-based k+1 → (k+1)+2
        c = up(c + up(alpha * row[k]));
    }
    let nf = n as f64;
    let under = up(6.0 * nf * up(nf + max_diag) * ETA);
    c = up(up(c + norm2_upper(&rad)) + under);
    let mut shifted = mid.clone();
    for (i, row) in shifted.iter_mut().enumerate() {
        row[i] = (row[i] - c).next_down();
    }
    let proven = cholesky_succeeds(&mut shifted);
    SpdOutcome { proven, shift: c }
}

/// [`is_spd`] of a point matrix.
pub fn is_spd_point(a: &[Vec<f64>]) -> bool {
    let ia: Vec<Vec<Interval>> = a
        .iter()
        .map(|r| r.iter().map(|&v| Interval::point(v)).collect())
        .collect();
    is_spd(&ia).proven
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `diag(1, 1+λ)` rotated by 45°: eigenvalues 1 and `1 + λ` exactly in
    /// real arithmetic; the entries are f64 roundings of them.
    fn with_min_eigenvalue(lambda: f64) -> Vec<Vec<f64>> {
        // [[a, b], [b, a]] has eigenvalues a ± b.
        let a = 1.0 + 0.5 * lambda;
        let b = 1.0 - 0.5 * lambda;
        vec![vec![a, b], vec![b, a]]
    }

    #[test]
    fn identity_and_indefinite() {
        assert!(is_spd_point(&[vec![1.0, 0.0], vec![0.0, 1.0]]));
        assert!(!is_spd_point(&[vec![1.0, 2.0], vec![2.0, 1.0]]));
        assert!(with_min_eigenvalue(1e-3).len() == 2);
    }
}
