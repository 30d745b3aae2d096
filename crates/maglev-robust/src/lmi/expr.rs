//! Decision variables and affine matrix expressions in them.

use nalgebra::DMatrix;
use std::ops::{Add, Mul, Neg, Sub};

/// A scalar decision variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Scalar(pub(super) usize);

impl Scalar {
    /// Position of the variable in the solver's `x`.
    pub fn index(self) -> usize {
        self.0
    }
}

/// A symmetric `n×n` matrix variable: `n(n+1)/2` scalars, stored in `svec`
/// order (upper triangle column by column).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SymVar {
    pub(super) n: usize,
    pub(super) first: usize,
}

impl SymVar {
    pub fn size(&self) -> usize {
        self.n
    }

    /// The scalar holding entries `(i, j)` and `(j, i)`.
    pub fn entry(&self, i: usize, j: usize) -> Scalar {
        let (r, c) = if i <= j { (i, j) } else { (j, i) };
        Scalar(self.first + c * (c + 1) / 2 + r)
    }

    /// The matrix as an affine expression (`Σ p_ij (E_ij + E_ji)`).
    pub fn expr(&self) -> Affine {
        let n = self.n;
        let mut terms = Vec::with_capacity(n * (n + 1) / 2);
        for c in 0..n {
            for r in 0..=c {
                let mut e = DMatrix::zeros(n, n);
                e[(r, c)] = 1.0;
                e[(c, r)] = 1.0;
                terms.push((self.entry(r, c).0, e));
            }
        }
        Affine {
            constant: DMatrix::zeros(n, n),
            terms,
        }
    }
}

/// A general `rows×cols` matrix variable, stored column by column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MatVar {
    pub(super) rows: usize,
    pub(super) cols: usize,
    pub(super) first: usize,
}

impl MatVar {
    pub fn shape(&self) -> (usize, usize) {
        (self.rows, self.cols)
    }

    pub fn entry(&self, i: usize, j: usize) -> Scalar {
        Scalar(self.first + j * self.rows + i)
    }

    pub fn expr(&self) -> Affine {
        let mut terms = Vec::with_capacity(self.rows * self.cols);
        for j in 0..self.cols {
            for i in 0..self.rows {
                let mut e = DMatrix::zeros(self.rows, self.cols);
                e[(i, j)] = 1.0;
                terms.push((self.entry(i, j).0, e));
            }
        }
        Affine {
            constant: DMatrix::zeros(self.rows, self.cols),
            terms,
        }
    }
}

/// An affine matrix expression `F0 + Σ_k x_k F_k` in the decision variables.
///
/// Terms are kept sorted by variable with one coefficient matrix each.
#[derive(Debug, Clone, PartialEq)]
pub struct Affine {
    pub(super) constant: DMatrix<f64>,
    pub(super) terms: Vec<(usize, DMatrix<f64>)>,
}

impl Affine {
    /// A constant matrix.
    pub fn constant(m: DMatrix<f64>) -> Self {
        Self {
            constant: m,
            terms: Vec::new(),
        }
    }

    pub fn zeros(rows: usize, cols: usize) -> Self {
        Self::constant(DMatrix::zeros(rows, cols))
    }

    /// `x I_n` for a scalar variable `x`.
    pub fn identity_times(n: usize, x: Scalar) -> Self {
        Self {
            constant: DMatrix::zeros(n, n),
            terms: vec![(x.0, DMatrix::identity(n, n))],
        }
    }

    /// `c · M` for a scalar variable `c` and a constant matrix `M`.
    pub fn scalar_times(x: Scalar, m: DMatrix<f64>) -> Self {
        let (r, c) = m.shape();
        Self {
            constant: DMatrix::zeros(r, c),
            terms: vec![(x.0, m)],
        }
    }

    /// `diag(x_1, …, x_n)`.
    pub fn diagonal(xs: &[Scalar]) -> Self {
        let n = xs.len();
        xs.iter()
            .enumerate()
            .map(|(k, &x)| {
                let mut e = DMatrix::zeros(n, n);
                e[(k, k)] = 1.0;
                Self::scalar_times(x, e)
            })
            .fold(Self::zeros(n, n), |acc, t| acc + t)
    }

    pub fn shape(&self) -> (usize, usize) {
        self.constant.shape()
    }

    /// The variables this expression depends on, ascending.
    pub fn variables(&self) -> impl Iterator<Item = Scalar> + '_ {
        self.terms.iter().map(|(k, _)| Scalar(*k))
    }

    /// `F0`.
    pub fn constant_part(&self) -> &DMatrix<f64> {
        &self.constant
    }

    /// The value at `x`.
    pub fn value(&self, x: &[f64]) -> DMatrix<f64> {
        let mut v = self.constant.clone();
        for (k, f) in &self.terms {
            add_scaled(&mut v, x[*k], f);
        }
        v
    }

    /// A bound on the size of the terms at `x`: `‖F0‖ + Σ |x_k| ‖F_k‖`
    /// (Frobenius), the scale of the round-off in [`Affine::value`].
    pub fn magnitude(&self, x: &[f64]) -> f64 {
        self.constant.norm()
            + self
                .terms
                .iter()
                .map(|(k, f)| x[*k].abs() * f.norm())
                .sum::<f64>()
    }

    /// The size of the expression's data: `‖F0‖` when it has a constant
    /// part, else the largest `‖F_k‖` (Frobenius); 1 for the zero expression.
    pub fn scale(&self) -> f64 {
        let c = self.constant.norm();
        if c > 0.0 {
            return c;
        }
        let t = self.terms.iter().map(|(_, f)| f.norm()).fold(0.0, f64::max);
        if t > 0.0 {
            t
        } else {
            1.0
        }
    }

    fn map(&self, f: impl Fn(&DMatrix<f64>) -> DMatrix<f64>) -> Self {
        Self {
            constant: f(&self.constant),
            terms: self.terms.iter().map(|(k, m)| (*k, f(m))).collect(),
        }
    }

    /// `M · F(x)`.
    pub fn lmul(&self, m: &DMatrix<f64>) -> Self {
        self.map(|f| m * f)
    }

    /// `F(x) · M`.
    pub fn rmul(&self, m: &DMatrix<f64>) -> Self {
        self.map(|f| f * m)
    }

    pub fn transpose(&self) -> Self {
        self.map(|f| f.transpose())
    }

    /// `tr F(x)` as a 1×1 expression.
    pub fn trace(&self) -> Affine {
        Affine {
            constant: DMatrix::from_element(1, 1, self.constant.trace()),
            terms: self
                .terms
                .iter()
                .map(|(k, f)| (*k, DMatrix::from_element(1, 1, f.trace())))
                .collect(),
        }
    }

    /// `F + Fᵀ`.
    pub fn sym(&self) -> Self {
        self.clone() + self.transpose()
    }

    /// `Mᵀ F M`, a congruence.
    pub fn congruence(&self, m: &DMatrix<f64>) -> Self {
        let mt = m.transpose();
        self.map(|f| &mt * f * m)
    }

    /// The block matrix `[[B_00, B_01, …], [B_10, …], …]`; the blocks of a
    /// block row share their row count and those of a block column their
    /// column count.
    ///
    /// # Panics
    /// When the block shapes do not fit together.
    pub fn block(blocks: &[Vec<Affine>]) -> Self {
        let heights: Vec<usize> = blocks.iter().map(|row| row[0].shape().0).collect();
        let widths: Vec<usize> = blocks[0].iter().map(|b| b.shape().1).collect();
        let (rows, cols) = (heights.iter().sum(), widths.iter().sum());
        let mut vars: Vec<usize> = blocks
            .iter()
            .flatten()
            .flat_map(|b| b.terms.iter().map(|(k, _)| *k))
            .collect();
        vars.sort_unstable();
        vars.dedup();
        let mut constant = DMatrix::zeros(rows, cols);
        let mut coeffs: Vec<DMatrix<f64>> = vec![DMatrix::zeros(rows, cols); vars.len()];
        let mut r0 = 0;
        for (bi, row) in blocks.iter().enumerate() {
            assert_eq!(
                row.len(),
                widths.len(),
                "block row {bi} has the wrong length"
            );
            let mut c0 = 0;
            for (bj, b) in row.iter().enumerate() {
                assert_eq!(
                    b.shape(),
                    (heights[bi], widths[bj]),
                    "block ({bi},{bj}) has the wrong shape"
                );
                let (h, w) = b.shape();
                constant.view_mut((r0, c0), (h, w)).copy_from(&b.constant);
                for (k, f) in &b.terms {
                    let slot = vars.binary_search(k).expect("collected above");
                    coeffs[slot].view_mut((r0, c0), (h, w)).copy_from(f);
                }
                c0 += widths[bj];
            }
            r0 += heights[bi];
        }
        Self {
            constant,
            terms: vars.into_iter().zip(coeffs).collect(),
        }
    }

    /// The symmetric block matrix `[[A, B], [Bᵀ, C]]`.
    pub fn sym_block(a: Affine, b: Affine, c: Affine) -> Self {
        let bt = b.transpose();
        Self::block(&[vec![a, b], vec![bt, c]])
    }

    fn merge(mut self, other: &Affine, sign: f64) -> Self {
        assert_eq!(self.shape(), other.shape(), "shapes of a sum differ");
        add_scaled(&mut self.constant, sign, &other.constant);
        let mut out = Vec::with_capacity(self.terms.len() + other.terms.len());
        let mut mine = std::mem::take(&mut self.terms).into_iter().peekable();
        let mut theirs = other.terms.iter().peekable();
        loop {
            match (mine.peek(), theirs.peek()) {
                (Some((a, _)), Some((b, _))) if a == b => {
                    let (k, mut f) = mine.next().expect("peeked");
                    let (_, g) = theirs.next().expect("peeked");
                    add_scaled(&mut f, sign, g);
                    out.push((k, f));
                }
                (Some((a, _)), Some((b, _))) if a < b => out.push(mine.next().expect("peeked")),
                (Some(_), None) => out.push(mine.next().expect("peeked")),
                (_, Some(_)) => {
                    let (k, g) = theirs.next().expect("peeked");
                    out.push((*k, g * sign));
                }
                (None, None) => break,
            }
        }
        self.terms = out;
        self
    }
}

/// `y += c x`, elementwise.
fn add_scaled(y: &mut DMatrix<f64>, c: f64, x: &DMatrix<f64>) {
    y.iter_mut().zip(x.iter()).for_each(|(a, b)| *a += c * b);
}

impl From<Scalar> for Affine {
    /// The 1×1 expression `x`.
    fn from(x: Scalar) -> Self {
        Affine::identity_times(1, x)
    }
}

impl Add for Affine {
    type Output = Affine;
    fn add(self, rhs: Affine) -> Affine {
        self.merge(&rhs, 1.0)
    }
}

impl Sub for Affine {
    type Output = Affine;
    fn sub(self, rhs: Affine) -> Affine {
        self.merge(&rhs, -1.0)
    }
}

impl Neg for Affine {
    type Output = Affine;
    fn neg(self) -> Affine {
        self * -1.0
    }
}

impl Mul<f64> for Affine {
    type Output = Affine;
    fn mul(self, c: f64) -> Affine {
        self.map(|f| f * c)
    }
}
