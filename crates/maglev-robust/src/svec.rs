//! The `svec` packing of a symmetric matrix that clarabel's
//! `PSDTriangleConeT` and the dense interior-point method ([`crate::sdp`])
//! share: the one place that knows its order.

use nalgebra::DMatrix;

/// Appends `svec(m)`: the upper triangle of the symmetric `m` column by
/// column, off-diagonal entries times √2 — clarabel's `PSDTriangleConeT`
/// layout.
pub fn svec_into(m: &DMatrix<f64>, out: &mut Vec<f64>) {
    let n = m.nrows();
    for c in 0..n {
        for r in 0..=c {
            out.push(if r == c {
                m[(r, c)]
            } else {
                std::f64::consts::SQRT_2 * 0.5 * (m[(r, c)] + m[(c, r)])
            });
        }
    }
}

/// The inverse of [`svec_into`] for an `n×n` matrix.
pub fn smat(v: &[f64], n: usize) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n, n);
    let mut idx = 0;
    for c in 0..n {
        for r in 0..=c {
            let x = if r == c {
                v[idx]
            } else {
                v[idx] * std::f64::consts::FRAC_1_SQRT_2
            };
            m[(r, c)] = x;
            m[(c, r)] = x;
            idx += 1;
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn svec_follows_clarabel_order_and_scaling() {
        // (0,0), (0,1), (1,1), (0,2), (1,2), (2,2); off-diagonals × √2.
        let m = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 4.0, 2.0, 3.0, 5.0, 4.0, 5.0, 6.0]);
        let mut v = Vec::new();
        svec_into(&m, &mut v);
        let r2 = std::f64::consts::SQRT_2;
        let expect = [1.0, 2.0 * r2, 3.0, 4.0 * r2, 5.0 * r2, 6.0];
        for (a, b) in v.iter().zip(expect) {
            assert!((a - b).abs() < 1e-15);
        }
        // Round trip to round-off (√2 · 1/√2 is not exactly 1 in f64).
        assert!((smat(&v, 3) - &m).amax() < 1e-14);
        // The inner product is preserved: ⟨svec X, svec X⟩ = tr(X²).
        let ip: f64 = v.iter().map(|x| x * x).sum();
        assert!((ip - (&m * &m).trace()).abs() < 1e-12);
    }
}
