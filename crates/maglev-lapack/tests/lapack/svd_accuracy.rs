//! How accurate the SVD is where it matters to clarabel: `dgesdd_` with job
//! `S` (as clarabel calls it) on clustered singular values, the inputs its
//! PSD scaling produces near convergence, and on ill-conditioned and graded
//! matrices, against double-double reference singular values ([`dd`]).
//!
//! Each check is one of LAPACK's own SVD test ratios (TESTING/EIG/ddrvbd.f),
//! an error in units of `max(m, n) ulp` (`ulp = 2^-52`):
//! - reconstruction `|A - U S V^T|_F / (|A|_F max(m, n) ulp)`,
//! - orthogonality `|I - U^T U|_max / (m ulp)` and the same for `V`,
//! - singular values `max |s_i - s_ref_i| / (s_ref_1 max(m, n) ulp)`.
//!
//! A backward-stable SVD keeps them O(1); LAPACK's test suite fails a
//! routine above 35 (its TESTING/svd.in threshold), and so does this test.
//! The worst ratios measured here are below 3; nalgebra 0.35's SVD, which
//! this crate does not use for that reason (dimforge/nalgebra#1172), is
//! rejected by the same check with ratios above 1e10 on clarabel's own
//! matrices (the negative control below). Small singular values are only
//! checked relative to the largest (`s_ref_1`): neither LAPACK's `dgesdd`
//! nor this crate promises them to high relative accuracy.

use std::ffi::c_int;

use nalgebra::{DMatrix, DVector};

use crate::common::*;
use crate::dd::{self, Dd};

/// LAPACK's pass threshold for its SVD test ratios.
const THRESHOLD: f64 = 35.0;

/// LAPACK's `ulp` (`dlamch('P')`): the spacing of f64 at 1.
const ULP: f64 = f64::EPSILON;

/// One SVD: descending values, `U` (`m x k`) and `V^T` (`k x n`).
struct Factors {
    s: Vec<f64>,
    u: DMatrix<f64>,
    vt: DMatrix<f64>,
}

/// `dgesdd_` with job `S` and a workspace query, as clarabel calls it.
fn dgesdd(a0: &DMatrix<f64>) -> Factors {
    let (m, n) = a0.shape();
    let k = m.min(n);
    let mut a = a0.clone();
    let (mut s, mut u, mut vt) = (vec![0.0; k], DMatrix::zeros(m, k), DMatrix::zeros(k, n));
    let mut iwork = vec![0; 8 * k];
    let (mut work, mut info) = (vec![0.0; 1], -99);
    let (mi, ni, ki) = (m as c_int, n as c_int, k as c_int);
    let mut call = |work: &mut [f64], lwork: c_int| unsafe {
        dgesdd_(
            &ch(b'S'),
            &mi,
            &ni,
            a.as_mut_ptr(),
            &mi,
            s.as_mut_ptr(),
            u.as_mut_ptr(),
            &mi,
            vt.as_mut_ptr(),
            &ki,
            work.as_mut_ptr(),
            &lwork,
            iwork.as_mut_ptr(),
            &mut info,
        );
        assert_eq!(info, 0);
    };
    call(&mut work, -1);
    let lwork = work[0] as c_int;
    call(&mut vec![0.0; lwork as usize], lwork);
    Factors { s, u, vt }
}

/// nalgebra 0.35's SVD, sorted descending: the negative control.
fn nalgebra_svd(a: &DMatrix<f64>) -> Factors {
    let f = a.clone().svd(true, true);
    let mut order: Vec<usize> = (0..f.singular_values.len()).collect();
    order.sort_by(|&i, &j| f.singular_values[j].total_cmp(&f.singular_values[i]));
    Factors {
        s: order.iter().map(|&i| f.singular_values[i]).collect(),
        u: f.u.unwrap().select_columns(&order),
        vt: f.v_t.unwrap().select_rows(&order),
    }
}

/// The worst of LAPACK's three test ratios for one factorization of `a`.
fn ratio(a: &DMatrix<f64>, f: &Factors) -> f64 {
    let (m, n) = a.shape();
    let k = m.min(n);
    let reference = dd::singular_values(a);
    let s1 = reference[0].to_f64();
    let values =
        f.s.iter()
            .zip(&reference)
            .map(|(got, want)| (Dd::from(*got) - *want).to_f64().abs() / s1)
            .fold(0.0, f64::max);
    let id = DMatrix::<f64>::identity(k, k);
    let orth_u = (f.u.transpose() * &f.u - &id).amax() / m as f64;
    let orth_v = (&f.vt * f.vt.transpose() - &id).amax() / n as f64;
    let sigma = DMatrix::from_diagonal(&DVector::from_column_slice(&f.s));
    let rec = (a - &f.u * sigma * &f.vt).norm() / a.norm();
    let mx = m.max(n) as f64;
    (rec / mx).max(values / mx).max(orth_u).max(orth_v) / ULP
}

/// `Q1 diag(sigma) Q2^T` (`m x n`) with random orthogonal `Q1`, `Q2`.
fn with_values(rng: &mut SplitMix64, m: usize, n: usize, sigma: &[f64]) -> DMatrix<f64> {
    let (q1, q2) = (rng.matrix(m, m).qr().q(), rng.matrix(n, n).qr().q());
    let mut d = DMatrix::zeros(m, n);
    for (i, s) in sigma.iter().enumerate() {
        d[(i, i)] = *s;
    }
    &q1 * d * q2.transpose()
}

/// faer 0.21's thin SVD of `A / max|A|`, scaled back: the candidate
/// replacement for this crate's Jacobi SVD. faer does not scale `A` itself
/// (unscaled it fails near overflow and underflow), so the scaling here is
/// what a faer-based `dgesdd_` would have to do.
fn faer_svd(a: &DMatrix<f64>) -> Factors {
    let (m, n) = a.shape();
    let scale = a.amax();
    let f = faer::Mat::<f64>::from_fn(m, n, |i, j| a[(i, j)] / scale)
        .thin_svd()
        .expect("faer's SVD converges");
    let k = m.min(n);
    let s = f.S().column_vector();
    Factors {
        s: (0..k).map(|i| s[i] * scale).collect(),
        u: DMatrix::from_fn(m, k, |i, j| f.U()[(i, j)]),
        vt: DMatrix::from_fn(k, n, |i, j| f.V()[(j, i)]),
    }
}

/// Worst ratios of this crate's `dgesdd_` and of faer's SVD on one family.
#[derive(Clone, Copy, Debug)]
struct Worst {
    jacobi: f64,
    faer: f64,
}

/// Panics unless `dgesdd_` passes on every matrix, and faer's SVD too;
/// returns both worst ratios so the tests can compare them.
fn check(name: &str, cases: &[DMatrix<f64>]) -> Worst {
    let worst = |svd: fn(&DMatrix<f64>) -> Factors| {
        cases.iter().map(|a| ratio(a, &svd(a))).fold(0.0, f64::max)
    };
    let w = Worst {
        jacobi: worst(dgesdd),
        faer: worst(faer_svd),
    };
    println!(
        "{name}: worst ratio {:.2} (faer {:.2}) over {} matrices",
        w.jacobi,
        w.faer,
        cases.len()
    );
    assert!(w.jacobi <= THRESHOLD, "{name}: ratio {}", w.jacobi);
    assert!(w.faer <= THRESHOLD, "{name}: faer's ratio {}", w.faer);
    w
}

/// `count` matrices `m x n` whose singular values `values` draws.
fn family(
    seed: u64,
    count: usize,
    (m, n): (usize, usize),
    values: impl Fn(&mut SplitMix64, usize) -> f64,
) -> Vec<DMatrix<f64>> {
    let mut rng = SplitMix64::new(seed);
    (0..count)
        .map(|_| {
            let sigma: Vec<f64> = (0..m.min(n)).map(|i| values(&mut rng, i)).collect();
            with_values(&mut rng, m, n, &sigma)
        })
        .collect()
}

/// The captured `dgesdd_` inputs in tests/data/clarabel-svd.txt.
fn captured() -> Vec<DMatrix<f64>> {
    let text = include_str!("../data/clarabel-svd.txt");
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let f: Vec<&str> = l.split(' ').collect();
            let (m, n): (usize, usize) = (f[0].parse().unwrap(), f[1].parse().unwrap());
            let bits = f[2..].iter().map(|h| u64::from_str_radix(h, 16).unwrap());
            assert_eq!(bits.len(), m * n);
            DMatrix::from_iterator(m, n, bits.map(f64::from_bits))
        })
        .collect()
}

/// A named family of test matrices.
type Family = (&'static str, Vec<DMatrix<f64>>);

/// Clustered singular values, the inputs clarabel's PSD scaling produces
/// near convergence.
fn clustered() -> Vec<Family> {
    let near_one = |spread: f64| move |r: &mut SplitMix64, _| 1.0 + spread * r.signed();
    let two = |r: &mut SplitMix64, i| if i < 4 { 1.0 } else { 1e-6 } * (1.0 + 1e-3 * r.signed());
    vec![
        ("1 +- 5e-3, 8x8", family(30, 100, (8, 8), near_one(5e-3))),
        ("1 +- 5e-3, 16x16", family(31, 20, (16, 16), near_one(5e-3))),
        ("1 +- 5e-3, 7x4", family(32, 50, (7, 4), near_one(5e-3))),
        ("1 +- 5e-3, 4x7", family(33, 50, (4, 7), near_one(5e-3))),
        ("1 +- 1e-8, 8x8", family(34, 50, (8, 8), near_one(1e-8))),
        ("all 1, 8x8", family(35, 20, (8, 8), |_, _| 1.0)),
        ("1 and 1e-6, 8x8", family(36, 50, (8, 8), two)),
    ]
}

/// Log-spaced singular values down to 1e-12, and graded columns.
fn ill_conditioned() -> Vec<Family> {
    let spaced = |_: &mut SplitMix64, i| 10f64.powf(-12.0 * i as f64 / 7.0);
    // B D with D = diag(2^-4j): exact column scaling, condition above 1e8.
    let mut rng = SplitMix64::new(38);
    let graded: Vec<_> = (0..50)
        .map(|_| {
            let mut b = rng.matrix(8, 8);
            for j in 0..8 {
                b.column_mut(j).scale_mut(2f64.powi(-4 * j as i32));
            }
            b
        })
        .collect();
    vec![
        ("1 .. 1e-12 log-spaced, 8x8", family(37, 50, (8, 8), spaced)),
        ("graded 2^-4j columns, 8x8", graded),
    ]
}

#[test]
fn svd_passes_lapack_ratios_on_clustered_singular_values() {
    for (name, cases) in clustered() {
        check(name, &cases);
    }
}

#[test]
fn svd_passes_lapack_ratios_on_ill_conditioned_matrices() {
    for (name, cases) in ill_conditioned() {
        check(name, &cases);
    }
}

/// Why the crate keeps its Jacobi SVD rather than faer's, which is in the
/// tree already: both pass LAPACK's ratios, but Jacobi's worst ratio is the
/// smaller one over all the families here (1.75 against faer's 2.61 when this
/// was decided), and changing the SVD would move clarabel's iterates in
/// the last digits and with them every `--solver clarabel` output. If faer
/// ever does better, this test fails and the choice should be revisited.
#[test]
fn jacobi_svd_is_no_less_accurate_than_faers() {
    let mut families = clustered();
    families.extend(ill_conditioned());
    families.push(("captured from clarabel", captured()));
    let worst = families
        .iter()
        .map(|(name, cases)| check(name, cases))
        .fold((0.0f64, 0.0f64), |(j, f), w| {
            (j.max(w.jacobi), f.max(w.faer))
        });
    println!(
        "overall worst ratio: Jacobi {:.2}, faer {:.2}",
        worst.0, worst.1
    );
    assert!(worst.0 <= worst.1, "Jacobi {} > faer {}", worst.0, worst.1);
}

#[test]
fn svd_passes_lapack_ratios_on_clarabels_own_matrices() {
    let cases = captured();
    assert_eq!(cases.len(), 12);
    check("captured from clarabel", &cases);
    // The negative control: the first captured matrix is where nalgebra's
    // SVD reconstructs worst (3e-5 relative, a ratio near 2e10).
    let nalgebra = ratio(&cases[0], &nalgebra_svd(&cases[0]));
    assert!(nalgebra > 1e6 * THRESHOLD, "nalgebra's ratio {nalgebra}");
}

#[test]
fn svd_keeps_its_accuracy_near_overflow_and_underflow() {
    // Exact scalings by 2^k: the singular values scale by 2^k, U and V not.
    // An SVD that does not scale A first fails here: faer's alone does not
    // converge at 2^1000 and loses the singular values at 2^-990.
    let b = SplitMix64::new(39).matrix(8, 8);
    for k in [1000, -990] {
        let p = 2f64.powi(k);
        let f = dgesdd(&(&b * p));
        let back = Factors {
            s: f.s.iter().map(|s| s / p).collect(),
            ..f
        };
        let r = ratio(&b, &back);
        assert!(r <= THRESHOLD, "2^{k}: ratio {r}");
    }
}
