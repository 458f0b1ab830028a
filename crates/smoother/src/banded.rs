//! Symmetric positive-definite band systems, kept as a [`Band`] and solved by
//! [`BandedSpd`] with faer's sparse Cholesky factorisation.
//!
//! The smoother's normal equations couple each vertex with the two before and
//! the two after it (its residuals span three consecutive vertices), so with
//! the unknowns ordered `x₁, y₁, x₂, y₂, …` the matrix has a half-bandwidth of
//! five. The upper band is stored column by column (CSC; faer's analysis
//! without reordering reads the upper triangle), its pattern is analysed once
//! per path segment with no reordering (a band has no fill outside itself), and
//! every solve refactorises the values into the same factor, sequentially: the
//! systems are small and many, so threads would only cost. The values live
//! apart from the solver, so a minimiser can hold the normal equations of two
//! points at once.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side, Spec};

/// Half-bandwidth of the normal equations: a vertex's two coordinates and the
/// four of the next two vertices.
pub const HALF_BANDWIDTH: usize = 5;

/// Why a banded solve failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolveFailure {
    /// faer could not analyse or allocate the factorisation.
    Setup,
    /// The matrix is not numerically positive definite.
    NotPositiveDefinite,
}

/// The lower band of a symmetric `n × n` matrix, stored as the upper band
/// column by column, the layout [`BandedSpd::solve`] reads: column `c` holds
/// rows `c − min(c, HALF_BANDWIDTH) ..= c`.
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    n: usize,
    values: Vec<f64>,
}

impl Band {
    /// An all-zero band of order `n`.
    pub fn new(n: usize) -> Self {
        Self { n, values: vec![0.0; Self::start(n)] }
    }

    /// Where column `c` starts: the columns before it hold
    /// `min(k, HALF_BANDWIDTH) + 1` entries each.
    const fn start(c: usize) -> usize {
        const B: usize = HALF_BANDWIDTH;
        if c <= B + 1 { c * (c + 1) / 2 } else { (B + 1) * (B + 2) / 2 + (B + 1) * (c - B - 1) }
    }

    /// The order of the matrix.
    #[cfg(test)]
    pub fn order(&self) -> usize {
        self.n
    }

    /// Sets every entry to zero.
    pub fn clear(&mut self) {
        self.values.fill(0.0);
    }

    /// Copies the entries of `other`, a band of the same order.
    pub fn copy_from(&mut self, other: &Band) {
        self.values.copy_from_slice(&other.values);
    }

    /// Adds the entries of `other`, a band of the same order.
    pub fn add_from(&mut self, other: &Band) {
        for (a, b) in self.values.iter_mut().zip(&other.values) {
            *a += b;
        }
    }

    /// Adds `value` to entry `(row, col)` of the lower band and so to its
    /// mirror (`row ≥ col`, `row − col ≤` [`HALF_BANDWIDTH`]).
    pub fn add(&mut self, row: usize, col: usize, value: f64) {
        debug_assert!(row >= col && row - col <= HALF_BANDWIDTH && row < self.n);
        // Stored as (col, row) of the upper band: column `row` from row `row − 5`.
        self.values[Self::start(row) + col - row.saturating_sub(HALF_BANDWIDTH)] += value;
    }

    /// Entry `(row, col)` of the lower band (`row ≥ col`, `row − col ≤`
    /// [`HALF_BANDWIDTH`]).
    #[cfg(test)]
    pub fn entry(&self, row: usize, col: usize) -> f64 {
        self.values[Self::start(row) + col - row.saturating_sub(HALF_BANDWIDTH)]
    }

    /// Entry `(i, i)`.
    pub fn diagonal(&self, i: usize) -> f64 {
        self.values[Self::start(i + 1) - 1]
    }

    /// Adds `value` to entry `(i, i)`.
    pub fn add_diagonal(&mut self, i: usize, value: f64) {
        self.values[Self::start(i + 1) - 1] += value;
    }
}

/// A reusable Cholesky solver for SPD band systems of one order: the band's
/// pattern analysed once, the factor and scratch kept between solves.
pub struct BandedSpd {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    symbolic: SymbolicCholesky<usize>,
    factor: Vec<f64>,
    scratch: MemBuffer,
}

impl std::fmt::Debug for BandedSpd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BandedSpd").field("n", &self.n).finish_non_exhaustive()
    }
}

impl BandedSpd {
    /// The solver for bands of order `n`, their pattern analysed.
    pub fn new(n: usize) -> Result<Self, SolveFailure> {
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for c in 0..n {
            row_idx.extend(c.saturating_sub(HALF_BANDWIDTH)..=c);
            col_ptr.push(row_idx.len());
        }
        debug_assert!((0..=n).all(|c| col_ptr[c] == Band::start(c)));
        let pattern = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
        let symbolic = factorize_symbolic_cholesky(
            pattern,
            Side::Upper,
            SymmetricOrdering::Identity,
            CholeskySymbolicParams::default(),
        )
        .map_err(|_| SolveFailure::Setup)?;
        let factor = vec![0.0; symbolic.len_val()];
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Spec::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let scratch = MemBuffer::try_new(req).map_err(|_| SolveFailure::Setup)?;
        Ok(Self { n, col_ptr, row_idx, symbolic, factor, scratch })
    }

    /// Solves `A x = b` in place of `rhs`, `A` given by its band (both of the
    /// solver's order).
    pub fn solve(&mut self, band: &Band, rhs: &mut [f64]) -> Result<(), SolveFailure> {
        assert_eq!(band.n, self.n, "band of the wrong order");
        assert_eq!(rhs.len(), self.n, "right-hand side of the wrong length");
        let pattern = SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.col_ptr, None, &self.row_idx);
        let matrix = SparseColMatRef::new(pattern, &band.values);
        let stack = MemStack::new(&mut self.scratch);
        self.symbolic
            .factorize_numeric_llt::<f64>(
                &mut self.factor,
                matrix,
                Side::Upper,
                LltRegularization::default(),
                Par::Seq,
                stack,
                Spec::default(),
            )
            .map_err(|_| SolveFailure::NotPositiveDefinite)?;
        let llt = LltRef::new(&self.symbolic, &self.factor);
        let n = self.n;
        llt.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(rhs, n, 1),
            Par::Seq,
            MemStack::new(&mut self.scratch),
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dense copy of the band, for checking against a direct product.
    fn dense(a: &Band) -> Vec<Vec<f64>> {
        let n = a.order();
        let mut m = vec![vec![0.0; n]; n];
        for c in 0..n {
            for (k, r) in (c.saturating_sub(HALF_BANDWIDTH)..=c).enumerate() {
                m[r][c] = a.values[Band::start(c) + k];
                m[c][r] = a.values[Band::start(c) + k];
            }
        }
        m
    }

    #[test]
    fn solves_a_pentadiagonal_system() {
        for n in [1, 2, 5, 6, 7, 40] {
            let mut a = Band::new(n);
            for i in 0..n {
                a.add_diagonal(i, 12.0 + i as f64 * 0.1);
                for d in 1..=HALF_BANDWIDTH.min(n - 1 - i) {
                    a.add(i + d, i, -1.0 / d as f64);
                }
            }
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin() + 0.3).collect();
            let m = dense(&a);
            let mut b: Vec<f64> = (0..n).map(|r| (0..n).map(|c| m[r][c] * x[c]).sum()).collect();
            BandedSpd::new(n).unwrap().solve(&a, &mut b).unwrap();
            for (got, want) in b.iter().zip(&x) {
                assert!((got - want).abs() < 1e-12, "n = {n}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn refuses_an_indefinite_matrix() {
        let mut a = Band::new(3);
        a.add_diagonal(0, 1.0);
        a.add_diagonal(1, -1.0);
        a.add_diagonal(2, 1.0);
        let mut b = vec![1.0; 3];
        assert_eq!(BandedSpd::new(3).unwrap().solve(&a, &mut b), Err(SolveFailure::NotPositiveDefinite));
    }
}
