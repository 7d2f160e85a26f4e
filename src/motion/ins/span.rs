//! The error transition over a span of samples without a measurement update, for
//! [`CovarianceStep::BetweenUpdates`](super::CovarianceStep): the covariance is carried
//! once per span instead of once per sample.
//!
//! # Maths
//!
//! The product `Φ_b = Φ_{e-1} ⋯ Φ_a` of the one-sample transitions ([`Transition`])
//! keeps a block upper-triangular shape. In 3 × 3 blocks over `[δp, δv, δa, δb_a, δb_g]`
//! (for `N = 12` without the δb_a row and column):
//!
//! ```text
//!        δp    δv     δa     δb_a    δb_g
//! δp  [  I    t I     PA      PB      PG   ]
//! δv  [  0     I      VA      VB      VG   ]
//! δa  [  0     0      AA       0      AG   ]
//! δb_a[  0     0       0     β_a I     0   ]
//! δb_g[  0     0       0       0     β_g I ]
//! ```
//!
//! and one more step, `Φ_k Φ_b`, updates it with four 3 × 3 products ([`Span::push`]):
//! `PX += dt VX`, `t += dt`, `VA += VA_k AA`, `VB += VB_k β_a`, `VG += VA_k AG`,
//! `AG = AA_k AG - dt β_g I`, `AA = AA_k AA`, `β ← β_k β`. The product is exact: it is
//! the per-sample one, summed in another order.
//!
//! The span's process noise is taken by the trapezoid rule. With `Q` the one-sample
//! noise of the filter (constant: `dt N_a² R Rᵀ = dt N_a² I` for a rotation `R`) and
//! `Q_Σ = (e - a) Q`, the covariance at the span's end is
//!
//! ```text
//! P⁻_e = Φ_b (P_a + ½ Q_Σ) Φ_bᵀ + ½ Q_Σ      (= ½ (Φ_b Q_Σ Φ_bᵀ + Q_Σ) + Φ_b P_a Φ_bᵀ)
//! ```
//!
//! one congruence for the span, positive semi-definite by construction. Against the
//! per-sample recursion `Σ_k Φ_{e←k+1} Q Φ_{e←k+1}ᵀ` it agrees to first order in the
//! span's length `T`, and in the second-order term `(F Q + Q Fᵀ) T²/2` up to the
//! per-sample discretisation's own `dt/T` share. The first terms it misses are of third
//! order, e.g. the position's share of the velocity noise, `N_a² T³/2` instead of
//! `N_a² T³/3`: at 100 Hz and a 0.1-s span, 1e-3 m² of a MEMS accelerometer's
//! `N_a² ≈ 2e-6 m²/s³` gives 1e-9 m² against a 1-cm RTK height's 1e-4.
//! A span of one sample uses the per-sample formula, so that with an update at every
//! sample the two steps give the same numbers bit for bit.
//!
//! # What the smoother takes from it
//!
//! [`Span::mul`] gives `Φ_bᵀ Λ Φ_b`, the Bryson–Frazier adjoint's step over the span
//! (its λ steps sample by sample through the stored transitions: the smoothed state is
//! formed at every sample, see `Smoother::smooth`).

use nalgebra::{Matrix3, SMatrix};

use super::{N_FULL, Transition, bg_idx};

/// `Φ_b`, the transition over a span, by its blocks (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Span {
    /// Samples in the span (0: the identity).
    len: usize,
    t: f64,
    pa: Matrix3<f64>,
    pb: Matrix3<f64>,
    pg: Matrix3<f64>,
    va: Matrix3<f64>,
    vb: Matrix3<f64>,
    vg: Matrix3<f64>,
    aa: Matrix3<f64>,
    ag: Matrix3<f64>,
    ba: f64,
    bg: f64,
}

impl Span {
    /// The empty span, `Φ_b = I`.
    pub(super) fn new() -> Self {
        Span {
            len: 0,
            t: 0.0,
            pa: Matrix3::zeros(),
            pb: Matrix3::zeros(),
            pg: Matrix3::zeros(),
            va: Matrix3::zeros(),
            vb: Matrix3::zeros(),
            vg: Matrix3::zeros(),
            aa: Matrix3::identity(),
            ag: Matrix3::zeros(),
            ba: 1.0,
            bg: 1.0,
        }
    }

    /// Samples in the span.
    #[inline(always)]
    pub(super) fn len(&self) -> usize {
        self.len
    }

    /// One more sample: `Φ_b ← Φ_k Φ_b`.
    #[inline(always)]
    pub(super) fn push(&mut self, k: &Transition) {
        let dt = k.dt;
        // δp row: [I, dt I, 0, 0, 0] times the old columns.
        self.pa += self.va * dt;
        self.pb += self.vb * dt;
        self.pg += self.vg * dt;
        self.t += dt;
        // δv row: [0, I, VA_k, VB_k, 0].
        self.va += k.va * self.aa;
        self.vb += k.vb * self.ba;
        self.vg += k.va * self.ag;
        // δa row: [0, 0, AA_k, 0, -dt I].
        self.ag = k.aa * self.ag - Matrix3::identity() * (dt * self.bg);
        self.aa = k.aa * self.aa;
        self.ba *= k.ba;
        self.bg *= k.bg;
        self.len += 1;
    }

    /// `M Φ_bᵀ`: column `j` is `Σ_c Φ_b[j, c] M[:, c]` (row `j` of `Φ_b`).
    #[inline(always)]
    pub(super) fn mul_t<const N: usize>(&self, m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        let bg = bg_idx(N);
        let full = N == N_FULL;
        let mut out = SMatrix::<f64, N, N>::zeros();
        for i in 0..3 {
            let (pa, pb, pg) = (self.pa.row(i), self.pb.row(i), self.pg.row(i));
            let (va, vb, vg) = (self.va.row(i), self.vb.row(i), self.vg.row(i));
            let (aa, ag) = (self.aa.row(i), self.ag.row(i));
            for r in 0..N {
                let (a0, a1, a2) = (m[(r, 6)], m[(r, 7)], m[(r, 8)]);
                let (g0, g1, g2) = (m[(r, bg)], m[(r, bg + 1)], m[(r, bg + 2)]);
                let mut p = m[(r, i)]
                    + self.t * m[(r, 3 + i)]
                    + (pa[0] * a0 + pa[1] * a1 + pa[2] * a2)
                    + (pg[0] * g0 + pg[1] * g1 + pg[2] * g2);
                let mut v = m[(r, 3 + i)]
                    + (va[0] * a0 + va[1] * a1 + va[2] * a2)
                    + (vg[0] * g0 + vg[1] * g1 + vg[2] * g2);
                if full {
                    let (b0, b1, b2) = (m[(r, 9)], m[(r, 10)], m[(r, 11)]);
                    p += pb[0] * b0 + pb[1] * b1 + pb[2] * b2;
                    v += vb[0] * b0 + vb[1] * b1 + vb[2] * b2;
                    out[(r, 9 + i)] = self.ba * m[(r, 9 + i)];
                }
                out[(r, i)] = p;
                out[(r, 3 + i)] = v;
                out[(r, 6 + i)] =
                    (aa[0] * a0 + aa[1] * a1 + aa[2] * a2) + (ag[0] * g0 + ag[1] * g1 + ag[2] * g2);
                out[(r, bg + i)] = self.bg * m[(r, bg + i)];
            }
        }
        out
    }

    /// `M Φ_b`: column `j` is `Σ_c M[:, c] Φ_b[c, j]` (column `j` of `Φ_b`).
    #[inline(always)]
    pub(super) fn mul<const N: usize>(&self, m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        let bg = bg_idx(N);
        let full = N == N_FULL;
        let mut out = SMatrix::<f64, N, N>::zeros();
        for i in 0..3 {
            let (pa, pb, pg) = (self.pa.column(i), self.pb.column(i), self.pg.column(i));
            let (va, vb, vg) = (self.va.column(i), self.vb.column(i), self.vg.column(i));
            let (aa, ag) = (self.aa.column(i), self.ag.column(i));
            for r in 0..N {
                let (p0, p1, p2) = (m[(r, 0)], m[(r, 1)], m[(r, 2)]);
                let (v0, v1, v2) = (m[(r, 3)], m[(r, 4)], m[(r, 5)]);
                let (a0, a1, a2) = (m[(r, 6)], m[(r, 7)], m[(r, 8)]);
                out[(r, i)] = m[(r, i)];
                out[(r, 3 + i)] = self.t * m[(r, i)] + m[(r, 3 + i)];
                out[(r, 6 + i)] = (pa[0] * p0 + pa[1] * p1 + pa[2] * p2)
                    + (va[0] * v0 + va[1] * v1 + va[2] * v2)
                    + (aa[0] * a0 + aa[1] * a1 + aa[2] * a2);
                if full {
                    out[(r, 9 + i)] = (pb[0] * p0 + pb[1] * p1 + pb[2] * p2)
                        + (vb[0] * v0 + vb[1] * v1 + vb[2] * v2)
                        + self.ba * m[(r, 9 + i)];
                }
                out[(r, bg + i)] = (pg[0] * p0 + pg[1] * p1 + pg[2] * p2)
                    + (vg[0] * v0 + vg[1] * v1 + vg[2] * v2)
                    + (ag[0] * a0 + ag[1] * a1 + ag[2] * a2)
                    + self.bg * m[(r, bg + i)];
            }
        }
        out
    }

    /// The full matrix (for the tests).
    #[cfg(test)]
    pub(super) fn dense<const N: usize>(&self) -> SMatrix<f64, N, N> {
        let bg = bg_idx(N);
        let full = N == N_FULL;
        let mut phi = SMatrix::<f64, N, N>::identity();
        for i in 0..3 {
            phi[(i, 3 + i)] = self.t;
            phi[(bg + i, bg + i)] = self.bg;
            if full {
                phi[(9 + i, 9 + i)] = self.ba;
            }
            for j in 0..3 {
                phi[(i, 6 + j)] = self.pa[(i, j)];
                phi[(i, bg + j)] = self.pg[(i, j)];
                phi[(3 + i, 6 + j)] = self.va[(i, j)];
                phi[(3 + i, bg + j)] = self.vg[(i, j)];
                phi[(6 + i, 6 + j)] = self.aa[(i, j)];
                phi[(6 + i, bg + j)] = self.ag[(i, j)];
                if full {
                    phi[(i, 9 + j)] = self.pb[(i, j)];
                    phi[(3 + i, 9 + j)] = self.vb[(i, j)];
                }
            }
        }
        phi
    }
}

#[cfg(test)]
mod tests {
    use super::super::Vec3;
    use super::*;

    fn step(k: usize) -> Transition {
        let t = k as f64 * 0.01;
        let r = nalgebra::Rotation3::from_euler_angles(0.1 * t.sin(), -0.2 + 0.05 * t, 1.0 + t);
        Transition::new(
            0.01,
            r.matrix(),
            &Vec3::new(0.3 * t.cos(), -0.1, -9.8 + 0.5 * t.sin()),
            &Vec3::new(0.2 * t.sin(), 0.1, -0.05 * t),
            0.01,
            1.0 / 300.0,
        )
    }

    /// The span's blocks are the product of the steps' dense matrices, and its `M Φ_bᵀ`
    /// and `M Φ_b` are the dense products, for both state sizes.
    #[test]
    fn span_is_the_product_of_its_steps() {
        fn check<const N: usize>() {
            let mut span = Span::new();
            let mut dense = SMatrix::<f64, N, N>::identity();
            for k in 0..13 {
                let t = step(k);
                span.push(&t);
                dense = t.dense::<N>() * dense;
            }
            assert_eq!(span.len(), 13);
            let d = span.dense::<N>();
            assert!(
                (d - dense).abs().max() < 1e-14,
                "{:e}",
                (d - dense).abs().max()
            );
            let m = SMatrix::<f64, N, N>::from_fn(|r, c| ((r * 7 + c * 3) % 11) as f64 - 5.0);
            assert!((span.mul_t(&m) - m * d.transpose()).abs().max() < 1e-12);
            assert!((span.mul(&m) - m * d).abs().max() < 1e-12);
        }
        check::<15>();
        check::<12>();
    }
}
