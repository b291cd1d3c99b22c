//! A matrix inverse for any const size without a panic path.
//!
//! nalgebra's `try_inverse` dispatches on the size: closed-form cofactor
//! formulas up to 4 x 4, an LU decomposition above. The LU code indexes its
//! storage at run-time positions (the pivot row, the permutation), and those
//! bounds checks survive optimisation: a 6-joint controller's `step` calling
//! it keeps a panic path (the firmware's link-time proof does not link).
//!
//! [`try_inverse`] keeps nalgebra's dispatch where it is panic-free (up to
//! 4 x 4, the same closed forms, so every result of the 2-link arm is bit for
//! bit what it was) and above 4 x 4 inverts by Gauss-Jordan elimination with
//! partial pivoting over fixed-size arrays, each element reached through
//! `get`/`get_mut` (an out-of-range position returns `None` instead of
//! panicking, and the loops over `0..N` let the compiler drop those checks).
//! One code path for every scalar type ([`Real`]: `f32`, `f64`, [`Q32`]).
//!
//! [`Q32`]: crate::real::Q32

use nalgebra::{ArrayStorage, SMatrix};

use crate::real::Real;

/// Largest size nalgebra inverts in closed form (its per-size dispatch in
/// `try_inverse_mut`: 0 to 4 by cofactors, above by LU).
const CLOSED_FORM_MAX: usize = 4;

/// The inverse of `m`, or `None` if `m` is singular.
///
/// Up to 4 x 4, nalgebra's closed-form `try_inverse`, untouched so that its
/// results stay bit for bit (`None` on a zero determinant; a non-finite
/// entry gives a non-finite inverse, which the callers' finiteness checks
/// catch); above, [`gauss_jordan`] (`None` also on non-finite input).
pub fn try_inverse<T: Real, const N: usize>(m: &SMatrix<T, N, N>) -> Option<SMatrix<T, N, N>> {
    if N <= CLOSED_FORM_MAX {
        m.try_inverse()
    } else {
        gauss_jordan(m)
    }
}

/// Gauss-Jordan inversion with partial pivoting: at column `k`, the row of
/// largest magnitude at or below `k` is swapped up, scaled to a unit pivot
/// and subtracted from every other row; the same row operations turn the
/// identity into `m^-1`. `None` on a zero or non-finite pivot or a
/// non-finite result. About `N^3` multiplications, no allocation.
pub fn gauss_jordan<T: Real, const N: usize>(m: &SMatrix<T, N, N>) -> Option<SMatrix<T, N, N>> {
    // Storage is column-major: the transpose's columns are `m`'s rows.
    let mut a: [[T; N]; N] = m.transpose().data.0;
    let mut inv: [[T; N]; N] = SMatrix::<T, N, N>::identity().data.0;
    for k in 0..N {
        let mut pivot = k;
        let mut largest = a.get(k)?.get(k)?.abs();
        for (i, row) in a.iter().enumerate().skip(k + 1) {
            let v = row.get(k)?.abs();
            if v > largest {
                (pivot, largest) = (i, v);
            }
        }
        if largest == T::zero() || !largest.is_finite() {
            return None;
        }
        swap_rows(&mut a, k, pivot)?;
        swap_rows(&mut inv, k, pivot)?;
        let scale = T::one() / *a.get(k)?.get(k)?;
        let row_a = a.get(k)?.map(|x| x * scale);
        let row_inv = inv.get(k)?.map(|x| x * scale);
        for (i, (ra, ri)) in a.iter_mut().zip(inv.iter_mut()).enumerate() {
            if i == k {
                (*ra, *ri) = (row_a, row_inv);
                continue;
            }
            let f = *ra.get(k)?;
            for (x, p) in ra.iter_mut().zip(row_a.iter()) {
                *x -= f * *p;
            }
            for (x, p) in ri.iter_mut().zip(row_inv.iter()) {
                *x -= f * *p;
            }
        }
    }
    let inv = SMatrix::from_data(ArrayStorage(inv)).transpose();
    inv.iter().all(|x| x.is_finite()).then_some(inv)
}

/// Exchanges rows `i` and `j` by value (`[T]::swap` has a panic path for
/// positions it cannot prove in range); `None` if either is out of range.
fn swap_rows<T: Copy, const N: usize>(rows: &mut [[T; N]; N], i: usize, j: usize) -> Option<()> {
    let (ri, rj) = (*rows.get(i)?, *rows.get(j)?);
    *rows.get_mut(i)? = rj;
    *rows.get_mut(j)? = ri;
    Some(())
}

#[cfg(test)]
mod tests {
    use nalgebra::SMatrix;

    use super::{gauss_jordan, try_inverse};
    use crate::real::{Real, Q32};

    /// A deterministic generator of well-conditioned test matrices: entries
    /// uniform in [-1, 1] (a 64-bit LCG), plus `N` on the diagonal, so the
    /// matrix is strictly diagonally dominant (each off-diagonal row sum is
    /// below `N - 1`) and its condition number stays below about `2N`.
    fn dominant<const N: usize>(seed: &mut u64) -> SMatrix<f64, N, N> {
        SMatrix::from_fn(|i, j| {
            *seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let u = (*seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
            if i == j {
                u + N as f64
            } else {
                u
            }
        })
    }

    /// Against nalgebra's LU inverse on 200 matrices: both are backward
    /// stable, so each differs from the exact inverse by about
    /// `N * cond * eps` relative (6 * 12 * 2.2e-16 = 1.6e-14 for these
    /// matrices); 1e-12 of the largest entry leaves a factor of 60 and still
    /// fails on any wrong row operation (an error of order 1).
    fn agrees_with_nalgebra<const N: usize>() {
        let mut seed = 0x5eed + N as u64;
        for _ in 0..200 {
            let m = dominant::<N>(&mut seed);
            let ours = gauss_jordan(&m).unwrap();
            let reference = m.try_inverse().unwrap();
            let scale = reference.amax();
            assert!((ours - reference).amax() <= 1e-12 * scale, "{m}");
            assert!((ours * m - SMatrix::<f64, N, N>::identity()).amax() <= 1e-12);
        }
    }

    #[test]
    fn gauss_jordan_agrees_with_nalgebra_at_5_and_6() {
        agrees_with_nalgebra::<5>();
        agrees_with_nalgebra::<6>();
    }

    #[test]
    fn a_permutation_needs_the_row_swap() {
        // Zero on the whole diagonal: no pivot without swapping rows.
        let p = SMatrix::<f64, 6, 6>::from_fn(|i, j| if j == (i + 1) % 6 { 2.0 } else { 0.0 });
        let inv = try_inverse(&p).unwrap();
        assert_eq!(inv, p.transpose() / 4.0);
    }

    #[test]
    fn singular_and_non_finite_matrices_have_no_inverse() {
        let mut seed = 7;
        let mut m = dominant::<6>(&mut seed);
        // Row 4 = row 1 + row 2: rank 5.
        let sum = m.row(1) + m.row(2);
        m.set_row(4, &sum);
        // Exactly singular in exact arithmetic; elimination may leave a
        // rounding residue instead of a zero pivot, so a zero matrix and a
        // zero column are the cases that must give `None`.
        assert_eq!(try_inverse(&SMatrix::<f64, 6, 6>::zeros()), None);
        let mut z = dominant::<6>(&mut seed);
        z.set_column(3, &nalgebra::SVector::<f64, 6>::zeros());
        assert_eq!(try_inverse(&z), None);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut n = dominant::<6>(&mut seed);
            n[(2, 5)] = bad;
            assert_eq!(try_inverse(&n), None, "{bad}");
        }
        // The rank-5 matrix: either no inverse or one whose product with
        // `m` is far from the identity (the residue's reciprocal is huge).
        if let Some(inv) = try_inverse(&m) {
            assert!(inv.amax() > 1e10);
        }
    }

    #[test]
    fn small_sizes_are_nalgebras_closed_form_bit_for_bit() {
        let mut seed = 3;
        for _ in 0..50 {
            let m2 = dominant::<2>(&mut seed);
            assert_eq!(try_inverse(&m2), m2.try_inverse());
            let m4 = dominant::<4>(&mut seed);
            assert_eq!(try_inverse(&m4), m4.try_inverse());
        }
    }

    #[test]
    fn fixed_point_inverse_of_a_6x6() {
        // Q32.32 resolves 2^-32 = 2.3e-10; the entries of this inverse are
        // below 1 and each is a sum of about N^2 rounded products, so 1e-7
        // of error is a factor of ~400 over the rounding and far below any
        // wrong operation.
        let mut seed = 11;
        let m = dominant::<6>(&mut seed);
        let mq = m.map(Q32::c);
        let inv = try_inverse(&mq).unwrap().map(Q32::to_f64);
        let reference = m.try_inverse().unwrap();
        assert!((inv - reference).amax() <= 1e-7, "{inv} vs {reference}");
        assert_eq!(try_inverse(&SMatrix::<Q32, 6, 6>::zeros()), None);
    }
}
