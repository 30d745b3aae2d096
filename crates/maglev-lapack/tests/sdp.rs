//! End to end: clarabel 0.11 solves small SDPs through this crate's symbols.
//!
//! minimize trace(C X) s.t. trace(X) = 1, X PSD has the optimum λmin(C),
//! attained at X = v v^T for the unit eigenvector v of λmin. The PSD cone
//! takes svec(X): the upper triangle column by column, off-diagonals
//! scaled by √2, so trace(C X) = <svec(C), svec(X)>, on the slack
//! s = b - A x = x (A = -I, b = 0).
//!
//! clarabel factors 1x1 to 3x3 cones in closed form and calls LAPACK
//! (dpotrf_, dgesdd_, dsyevr_) from n = 4 on; gemm_/syrk_/syr2k_ are used
//! at every size. Hence one 3x3 and one 5x5 problem.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::DMatrix;

// The crate that depends on clarabel links the symbols like this.
use maglev_lapack as _;

/// svec(M): upper triangle column by column, off-diagonals times √2.
fn svec(m: &DMatrix<f64>) -> Vec<f64> {
    let n = m.nrows();
    (0..n)
        .flat_map(|j| (0..=j).map(move |i| (i, j)))
        .map(|(i, j)| {
            if i == j {
                m[(i, i)]
            } else {
                2f64.sqrt() * m[(i, j)]
            }
        })
        .collect()
}

/// The symmetric matrix X with svec(X) = x.
fn smat(x: &[f64], n: usize) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n, n);
    let mut k = 0;
    for j in 0..n {
        for i in 0..=j {
            let v = if i == j { x[k] } else { x[k] / 2f64.sqrt() };
            m[(i, j)] = v;
            m[(j, i)] = v;
            k += 1;
        }
    }
    m
}

/// Solves min trace(C X) s.t. trace(X) = 1, X PSD, X(i, j) = 0 for
/// |i - j| > band; returns (status, value, X). The variables are the svec
/// entries inside the band; `merge` is clarabel's chordal merge method, or
/// `None` to switch chordal decomposition off.
fn min_trace_banded(
    c: &DMatrix<f64>,
    band: usize,
    merge: Option<&str>,
) -> (SolverStatus, f64, DMatrix<f64>) {
    let n = c.nrows();
    let nvec = n * (n + 1) / 2;
    let full: Vec<(usize, usize)> = (0..n).flat_map(|j| (0..=j).map(move |i| (i, j))).collect();
    let vars: Vec<usize> = (0..nvec)
        .filter(|&k| full[k].1 - full[k].0 <= band)
        .collect();
    // PSD rows: s = -A x = svec(X) (svec positions outside the band stay 0);
    // row nvec: trace(X) = 1 in the zero cone.
    let (mut rows, mut cols, mut vals) = (vec![], vec![], vec![]);
    for (col, &k) in vars.iter().enumerate() {
        rows.push(k);
        cols.push(col);
        vals.push(-1.0);
        if full[k].0 == full[k].1 {
            rows.push(nvec);
            cols.push(col);
            vals.push(1.0);
        }
    }
    let a = CscMatrix::new_from_triplets(nvec + 1, vars.len(), rows, cols, vals);
    let p = CscMatrix::zeros((vars.len(), vars.len()));
    let mut b = vec![0.0; nvec];
    b.push(1.0);
    let q: Vec<f64> = vars.iter().map(|&k| svec(c)[k]).collect();
    let cones = [
        SupportedConeT::PSDTriangleConeT(n),
        SupportedConeT::ZeroConeT(1),
    ];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .chordal_decomposition_enable(merge.is_some())
        .chordal_decomposition_merge_method(merge.unwrap_or("none").to_string())
        .build()
        .unwrap();
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).unwrap();
    solver.solve();
    let sol = &solver.solution;
    let mut x = vec![0.0; nvec];
    for (col, &k) in vars.iter().enumerate() {
        x[k] = sol.x[col];
    }
    (sol.status, sol.obj_val, smat(&x, n))
}

/// Solves min trace(C X) s.t. trace(X) = 1, X PSD (dense).
fn min_trace(c: &DMatrix<f64>) -> (SolverStatus, f64, DMatrix<f64>) {
    min_trace_banded(c, c.nrows(), Some("clique_graph"))
}

/// The tridiagonal matrix tridiag(-1, 2, -1) of order n; its eigenvalues
/// are 2 - 2 cos(k π / (n + 1)), k = 1..n.
fn laplacian(n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
        0 => 2.0,
        1 => -1.0,
        _ => 0.0,
    })
}

/// Solves the problem for `c` and checks it against `lambda_min`.
///
/// Tolerance 1e-6: clarabel stops at relative gap and feasibility 1e-8 on
/// these O(1) problems, so the objective is good to ~1e-8 and X to ~1e-4
/// (X's error is about the square root of the gap along the eigenvector);
/// 1e-6 on the value and 1e-3 on X leave margin.
fn check(c: &DMatrix<f64>, lambda_min: f64) {
    let (status, value, x) = min_trace(c);
    assert_eq!(status, SolverStatus::Solved);
    assert!(
        (value - lambda_min).abs() < 1e-6,
        "value {value}, want {lambda_min}"
    );
    assert!((x.trace() - 1.0).abs() < 1e-6);
    let eig = c.clone().symmetric_eigen();
    let (imin, _) = eig.eigenvalues.argmin();
    let v = eig.eigenvectors.column(imin);
    assert!((&x - v * v.transpose()).amax() < 1e-3, "X = v v^T");
}

#[test]
fn sdp_3x3_min_eigenvalue() {
    // eigenvalues 2 - √2, 2, 2 + √2
    check(&laplacian(3), 2.0 - 2f64.sqrt());
}

#[test]
fn sdp_5x5_min_eigenvalue_through_lapack() {
    // eigenvalues 2 - 2 cos(k π / 6): the smallest is 2 - √3
    check(&laplacian(5), 2.0 - 3f64.sqrt());
    // and a dense matrix (no zero pattern), against nalgebra's eigenvalue
    let c = laplacian(5) + DMatrix::from_fn(5, 5, |i, j| 1e-3 * ((i + j) as f64).cos());
    let want = c.clone().symmetric_eigen().eigenvalues.min();
    check(&c, want);
}

#[test]
fn sdp_chordal_band_completes_through_dpotrs() {
    // A 10x10 band of half-width 4: cliques {i..i+4} overlapping in 4
    // indices. Without merging, clarabel solves five-by-five cones and
    // completes the dual through 4x4 Cholesky factor/solve (dpotrf_,
    // dpotrs_). The decomposition is exact (Agler), so the optimum must equal
    // the undecomposed one; both within 1e-6 as in `check`.
    let n = 10;
    let c = laplacian(n) + DMatrix::from_fn(n, n, |i, j| 0.1 * ((i * j) as f64).sin());
    let c = (&c + c.transpose()) * 0.5;
    let (status, value, x) = min_trace_banded(&c, 4, Some("none"));
    let (status_dense, value_dense, x_dense) = min_trace_banded(&c, 4, None);
    assert_eq!(
        (status, status_dense),
        (SolverStatus::Solved, SolverStatus::Solved)
    );
    assert!(
        (value - value_dense).abs() < 1e-6,
        "{value} vs {value_dense}"
    );
    assert!((x.trace() - 1.0).abs() < 1e-6);
    // the band restriction binds: the optimum lies above λmin(C)
    let lambda_min = c.clone().symmetric_eigen().eigenvalues.min();
    assert!(value > lambda_min + 1e-4);
    assert!(x_dense.symmetric_eigen().eigenvalues.min() > -1e-6, "X PSD");
}
