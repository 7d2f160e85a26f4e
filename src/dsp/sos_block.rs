//! The block state-space kernel behind [`super::sos`]: the same causal SOS filtering,
//! sixteen samples at a time with vector arithmetic. Section maths, streaming state and
//! the public API are `sos`'s; this file only makes the cascade fast.
//!
//! # The maths
//! A cascade of `S` transposed-direct-form-II sections is one linear system of order
//! `N = 2S` whose state `s` is the sections' `[z0, z1]` pairs, in order:
//! `s[n+1] = A s[n] + B x[n]`, `y[n] = C s[n] + D x[n]`. Over a block of `L` samples
//! `x = (x[0], …, x[L−1])` starting in state `s`,
//!
//! ```text
//! y  = T x + O s        T[i][j] = h[i − j] (i ≥ j), O[i] = C Aⁱ        (L × L, L × N)
//! s' = Q x + Aᴸ s       Q[:, j] = A^(L−1−j) B                           (N × L, N × N)
//! ```
//!
//! with `h` the impulse response. The four matrices are computed once per filter by
//! running the sections themselves on unit impulses and unit states. Each block is then
//! `L (L/2 + 2N) + 2N²` multiply–adds with no dependency between rows, so they run eight
//! wide (AVX-512) instead of one sample after another: the direct form is bound by the
//! latency of its recurrence, the block form by multiply–add throughput. The only
//! loop-carried dependency is `s → s'`, kept short by summing `Aᴸ s` in four independent
//! accumulators; `K` blocks are computed together so each matrix column, once loaded,
//! serves all of them.
//!
//! # Exactness and accuracy
//! Every output is one fixed sequence of multiply–adds (the columns of `T`, then of `O`)
//! whatever the grouping of blocks, and a block that a chunk boundary cuts is recomputed
//! with its missing inputs zero (they meet only zero entries of `T`). Blocks are aligned
//! to the stream's sample index, so streaming in any chunks equals one pass bit for bit.
//! Against the direct form the results differ by rounding. The matrices are computed in
//! double-double and rounded once, and `Aᴸ` is kept as a high and a low part: an error
//! in the matrices repeats every block, and in `Aᴸ` it acts as a moved pole, which for
//! poles near z = 1 costs more than all the arithmetic's rounding. So built, the block
//! form's error stays within a few times the direct form's (both ~1e-15–1e-10 of the
//! output's RMS on the golden designs; `tests.rs` checks it against an exact reference).
//! Closer to the unit circle than [`MAX_POLE_RADIUS`] it degrades faster and
//! [`BlockSos::new`] declines, as it does outside the section counts where it is faster
//! ([`FASTER`]): `sos` then keeps the direct form.
//!
//! # Why hand-written
//! No crate filters SOS cascades in blocks (sci-rs and iir_filters run the direct form
//! sample by sample), and a general matrix crate would neither keep the state chain
//! short nor guarantee the fixed operation order that exact streaming needs.

// The kernels' index loops are the matrix formulas written out; LLVM unrolls them fully.
#![allow(clippy::needless_range_loop)]

use std::array;

/// Samples per block. 16 = two 512-bit vectors per column: per sample the work is
/// `L/2 + 2N + N²/L` multiply–adds, least near `L = 16` for 2–8 sections.
pub(crate) const L: usize = 16;
/// Rows per vector: `T` is lower triangular, so whole vectors above its diagonal are
/// skipped (their entries are zero, skipping them changes no result).
const W: usize = 8;
/// Vectors per column of `T` and `O`.
const H: usize = L / W;
/// Blocks computed together (register blocking): 4 keeps the accumulators of
/// `K` blocks in registers while each column load serves `K` blocks.
const K: usize = 4;
/// Longest cascade the block kernel is built for.
pub(crate) const MAX_SECTIONS: usize = 8;
/// Section counts where the block kernel is used: where it measured faster than the
/// direct form (cache-resident, AVX-512, ns per sample: 1 section 2.1 against 1.3;
/// 2: 2.1 against 2.7; 4: 2.2 against 5.3; 8: 18.9 against 10.6, its accumulators
/// spill). Elsewhere `sos` keeps the direct form.
pub(crate) const FASTER: std::ops::RangeInclusive<usize> = 2..=4;
const NMAX: usize = 2 * MAX_SECTIONS;
/// The block form is used only for poles inside this radius (time constants below 10⁴
/// samples; a Butterworth low-pass of order 8 at 0.1 Hz for 1 kHz data is inside). The
/// block form's error over the direct form's grows as poles near z = 1: about 3 at this
/// bound, 5 at `1 − 4·10⁻⁵`, 7 at `1 − 2.4·10⁻⁵` (`tests.rs`).
pub(crate) const MAX_POLE_RADIUS: f64 = 1.0 - 1e-4;

/// The block matrices of one cascade, and the instruction set chosen for this CPU.
#[derive(Debug, Clone)]
pub(crate) struct BlockSos {
    /// State order `N = 2S`.
    n: usize,
    /// Columns of `T`, as vectors of rows.
    t: Vec<[V; H]>,
    /// Columns of `O` (`N` of them).
    o: Vec<[V; H]>,
    /// Columns of `Q`, `N` values each, column-major.
    q: Vec<f64>,
    /// Columns of `Aᴸ`, `N` values each, column-major: the rounded values and what
    /// rounding left (`Aᴸ = al + al_lo` to ~32 digits).
    al: Vec<f64>,
    al_lo: Vec<f64>,
    isa: Isa,
}

/// Where a chunked stream is inside its current block.
#[derive(Debug, Clone)]
pub(crate) struct BlockState {
    /// State at the start of the current block (first `N` entries used).
    s: [f64; NMAX],
    /// Samples of the current block already seen.
    pos: usize,
    /// Those samples; the rest zero.
    xbuf: [f64; L],
}

impl BlockState {
    /// At the start of a block, in the given section state.
    pub(crate) fn new(zi: &[[f64; 2]]) -> Self {
        debug_assert!(zi.len() <= MAX_SECTIONS);
        let mut s = [0.0; NMAX];
        for (d, z) in s.chunks_exact_mut(2).zip(zi) {
            d.copy_from_slice(z);
        }
        BlockState {
            s,
            pos: 0,
            xbuf: [0.0; L],
        }
    }

    /// Section state at the start of the current block.
    pub(crate) fn block_start(&self, out: &mut [[f64; 2]]) {
        for (z, s) in out.iter_mut().zip(self.s.chunks_exact(2)) {
            *z = [s[0], s[1]];
        }
    }

    /// Inputs of the current block seen so far.
    pub(crate) fn pending(&self) -> &[f64] {
        &self.xbuf[..self.pos]
    }
}

impl BlockSos {
    /// The block matrices of `sos` (rows `[b0, b1, b2, 1, a1, a2]`), or `None` where the
    /// direct form should be kept: a section count outside [`FASTER`], or a pole at or
    /// beyond [`MAX_POLE_RADIUS`] (see [`BlockSos::accurate`]).
    pub(crate) fn new(sos: &[[f64; 6]]) -> Option<Self> {
        if !FASTER.contains(&sos.len()) || !Self::accurate(sos) {
            return None;
        }
        let b = Self::build(sos);
        let tio = b.t.iter().chain(&b.o).flat_map(|c| c.as_flattened());
        let finite = tio.chain(&b.q).chain(&b.al);
        finite.into_iter().all(|v| v.is_finite()).then_some(b)
    }

    /// Whether the block form is as accurate as the direct form: every pole inside
    /// [`MAX_POLE_RADIUS`].
    pub(crate) fn accurate(sos: &[[f64; 6]]) -> bool {
        sos.iter()
            .all(|c| pole_radius(c[4], c[5]) < MAX_POLE_RADIUS)
    }

    /// The matrices, without the decision (any 1–[`MAX_SECTIONS`] sections).
    pub(crate) fn build(sos: &[[f64; 6]]) -> Self {
        debug_assert!(!sos.is_empty() && sos.len() <= MAX_SECTIONS);
        // Each entry is computed in double-double and rounded once: an error in the
        // matrices repeats every block (in Aᴸ it acts as a moved pole), so they must be
        // as exact as f64 allows.
        let n = 2 * sos.len();
        let mut z = vec![Dd::ZERO; n];
        let impulse = |i: usize| Dd::from(f64::from(i == 0));
        // T from the impulse response.
        let h: Vec<f64> = (0..L).map(|i| step_dd(sos, &mut z, impulse(i))).collect();
        let t = (0..L)
            .map(|c| columns(|i| if i >= c { h[i - c] } else { 0.0 }))
            .collect();
        // O and Aᴸ from unit states, zero input.
        let mut o = Vec::with_capacity(n);
        let (mut al, mut al_lo) = (Vec::with_capacity(n * n), Vec::with_capacity(n * n));
        for k in 0..n {
            z.iter_mut()
                .enumerate()
                .for_each(|(r, v)| *v = Dd::from(f64::from(r == k)));
            let col: Vec<f64> = (0..L).map(|_| step_dd(sos, &mut z, Dd::ZERO)).collect();
            o.push(columns(|i| col[i]));
            al.extend(z.iter().map(|v| v.0));
            al_lo.extend(z.iter().map(|v| v.1));
        }
        // Q: the state after an impulse, advanced by zero-input steps.
        let mut q = vec![0.0; n * L];
        z.iter_mut().for_each(|v| *v = Dd::ZERO);
        step_dd(sos, &mut z, Dd::from(1.0));
        for m in 0..L {
            for (d, v) in q[(L - 1 - m) * n..(L - m) * n].iter_mut().zip(&z) {
                *d = v.0;
            }
            step_dd(sos, &mut z, Dd::ZERO);
        }
        BlockSos {
            n,
            t,
            o,
            q,
            al,
            al_lo,
            isa: Isa::detect(),
        }
    }

    /// Filters `io` in place from `st`, carrying the state on.
    pub(crate) fn process<I: Io>(&self, st: &mut BlockState, io: &mut I) {
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Isa::detect` chose `Avx512` only where the CPU has these features.
            Isa::Avx512 => unsafe { run_avx512(self, st, io) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Isa::detect` chose `Avx2` only where the CPU has these features.
            Isa::Avx2 => unsafe { run_avx2(self, st, io) },
            Isa::Portable => by_order::<Plain, I>(self, st, io),
        }
    }

    fn view<const N: usize>(&self) -> View<'_, N> {
        View {
            t: self.t.as_slice().try_into().expect("L columns"),
            o: self.o.as_slice().try_into().expect("N columns"),
            q: self.q.as_chunks::<N>().0.try_into().expect("L columns"),
            al: self.al.as_chunks::<N>().0.try_into().expect("N columns"),
            al_lo: self.al_lo.as_chunks::<N>().0.try_into().expect("N columns"),
        }
    }
}

/// A column of `L` rows as vectors.
fn columns(f: impl Fn(usize) -> f64) -> [V; H] {
    array::from_fn(|h| array::from_fn(|i| f(h * W + i)))
}

/// One sample through the cascade in the state basis of [`BlockSos`] (scipy's order of
/// operations), in double-double arithmetic; returns the output rounded to f64.
fn step_dd(sos: &[[f64; 6]], z: &mut [Dd], x: Dd) -> f64 {
    let mut u = x;
    for (c, zz) in sos.iter().zip(z.chunks_exact_mut(2)) {
        let y = u.mul(c[0]).add(zz[0]);
        zz[0] = u.mul(c[1]).add(y.mul(-c[4])).add(zz[1]);
        zz[1] = u.mul(c[2]).add(y.mul(-c[5]));
        u = y;
    }
    u.0
}

/// A double-double number `hi + lo`, |lo| ≤ ulp(hi)/2 (Dekker; Knuth's two-sum), about
/// 106 bits: enough that the block matrices are correctly rounded in practice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Dd(pub(crate) f64, pub(crate) f64);

impl From<f64> for Dd {
    fn from(v: f64) -> Self {
        Dd(v, 0.0)
    }
}

impl Dd {
    pub(crate) const ZERO: Dd = Dd(0.0, 0.0);

    fn two_sum(a: f64, b: f64) -> Dd {
        let s = a + b;
        let bb = s - a;
        Dd(s, (a - (s - bb)) + (b - bb))
    }

    pub(crate) fn add(self, o: Dd) -> Dd {
        let s = Dd::two_sum(self.0, o.0);
        let t = Dd::two_sum(self.1, o.1);
        let s = Dd::two_sum(s.0, s.1 + t.0);
        Dd::two_sum(s.0, s.1 + t.1)
    }

    /// Times an f64; the exact product's low part by a fused multiply–add (exact even
    /// where the CPU emulates it).
    pub(crate) fn mul(self, c: f64) -> Dd {
        let p = self.0 * c;
        let e = self.0.mul_add(c, -p);
        Dd::two_sum(p, e + self.1 * c)
    }
}

/// Largest pole radius of `1 + a1 z⁻¹ + a2 z⁻²`.
fn pole_radius(a1: f64, a2: f64) -> f64 {
    let disc = a1 * a1 - 4.0 * a2;
    if disc < 0.0 {
        a2.abs().sqrt()
    } else {
        let s = disc.sqrt();
        ((-a1 + s) / 2.0).abs().max(((-a1 - s) / 2.0).abs())
    }
}

/// Instruction set of the kernel, chosen once per filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Isa {
    Avx512,
    Avx2,
    Portable,
}

impl Isa {
    fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            if has!("avx512f") && has!("avx2") && has!("fma") {
                return Isa::Avx512;
            }
            if has!("avx2") && has!("fma") {
                return Isa::Avx2;
            }
        }
        Isa::Portable
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn run_avx512<I: Io>(b: &BlockSos, st: &mut BlockState, io: &mut I) {
    by_order::<Fused, I>(b, st, io);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_avx2<I: Io>(b: &BlockSos, st: &mut BlockState, io: &mut I) {
    by_order::<Fused, I>(b, st, io);
}

/// The kernel for the state order, a compile-time constant so every loop unrolls.
#[inline(always)]
fn by_order<A: Arith, I: Io>(b: &BlockSos, st: &mut BlockState, io: &mut I) {
    match b.n {
        2 => drive::<A, 2, I>(&b.view(), st, io),
        4 => drive::<A, 4, I>(&b.view(), st, io),
        6 => drive::<A, 6, I>(&b.view(), st, io),
        8 => drive::<A, 8, I>(&b.view(), st, io),
        10 => drive::<A, 10, I>(&b.view(), st, io),
        12 => drive::<A, 12, I>(&b.view(), st, io),
        14 => drive::<A, 14, I>(&b.view(), st, io),
        16 => drive::<A, 16, I>(&b.view(), st, io),
        n => unreachable!("state order {n} is not built"),
    }
}

/// Multiply–add `a · b + c`: fused where the CPU has FMA, plain otherwise.
trait Arith {
    fn fma(a: f64, b: f64, c: f64) -> f64;
}

/// Separate multiply and add.
struct Plain;
/// Fused multiply–add (only inside the `target_feature` kernels).
struct Fused;

impl Arith for Plain {
    #[inline(always)]
    fn fma(a: f64, b: f64, c: f64) -> f64 {
        a * b + c
    }
}

impl Arith for Fused {
    #[inline(always)]
    fn fma(a: f64, b: f64, c: f64) -> f64 {
        a.mul_add(b, c)
    }
}

/// A buffer the kernel reads and overwrites, in logical sample order.
pub(crate) trait Io {
    fn len(&self) -> usize;
    fn get(&self, i: usize) -> f64;
    fn set(&mut self, i: usize, v: f64);
    /// Samples `i .. i + L`.
    fn load(&self, i: usize) -> [f64; L];
    fn store(&mut self, i: usize, y: &[f64; L]);
}

/// Front to back.
pub(crate) struct Forward<'a>(pub &'a mut [f64]);
/// Back to front (the backward pass of `sosfiltfilt`, without reversing the buffer).
pub(crate) struct Backward<'a>(pub &'a mut [f64]);

impl Io for Forward<'_> {
    #[inline(always)]
    fn len(&self) -> usize {
        self.0.len()
    }
    #[inline(always)]
    fn get(&self, i: usize) -> f64 {
        self.0[i]
    }
    #[inline(always)]
    fn set(&mut self, i: usize, v: f64) {
        self.0[i] = v;
    }
    #[inline(always)]
    fn load(&self, i: usize) -> [f64; L] {
        self.0[i..i + L].try_into().expect("L samples")
    }
    #[inline(always)]
    fn store(&mut self, i: usize, y: &[f64; L]) {
        self.0[i..i + L].copy_from_slice(y);
    }
}

impl Io for Backward<'_> {
    #[inline(always)]
    fn len(&self) -> usize {
        self.0.len()
    }
    #[inline(always)]
    fn get(&self, i: usize) -> f64 {
        self.0[self.0.len() - 1 - i]
    }
    #[inline(always)]
    fn set(&mut self, i: usize, v: f64) {
        let n = self.0.len();
        self.0[n - 1 - i] = v;
    }
    #[inline(always)]
    fn load(&self, i: usize) -> [f64; L] {
        let e = self.0.len() - i;
        let mut x: [f64; L] = self.0[e - L..e].try_into().expect("L samples");
        x.reverse();
        x
    }
    #[inline(always)]
    fn store(&mut self, i: usize, y: &[f64; L]) {
        let e = self.0.len() - i;
        let d = &mut self.0[e - L..e];
        for (d, v) in d.iter_mut().zip(y.iter().rev()) {
            *d = *v;
        }
    }
}

/// The matrices as fixed-size arrays.
struct View<'a, const N: usize> {
    t: &'a [[V; H]; L],
    o: &'a [[V; H]; N],
    q: &'a [[f64; N]; L],
    al: &'a [[f64; N]; N],
    al_lo: &'a [[f64; N]; N],
}

/// Streams `io` through: completes the pending block, then `K` blocks at a time, then
/// single blocks, and keeps the tail as the new pending block.
#[inline(always)]
fn drive<A: Arith, const N: usize, I: Io>(m: &View<'_, N>, st: &mut BlockState, io: &mut I) {
    let n = io.len();
    let mut s: [f64; N] = st.s[..N].try_into().expect("N states");
    let mut i = 0;
    if st.pos > 0 {
        let take = (L - st.pos).min(n);
        for j in 0..take {
            st.xbuf[st.pos + j] = io.get(j);
        }
        let y = outputs::<A, N, 1>(m, &[s], &[st.xbuf])[0];
        for j in 0..take {
            io.set(j, y[st.pos + j]);
        }
        st.pos += take;
        if st.pos < L {
            return;
        }
        s = advance::<A, N>(m, &s, &inputs_to_state::<A, N, 1>(m, &[st.xbuf])[0]);
        st.pos = 0;
        st.xbuf = [0.0; L];
        i = take;
    }
    while i + K * L <= n {
        let x: [[f64; L]; K] = array::from_fn(|b| io.load(i + b * L));
        let y = blocks::<A, N, K>(m, &mut s, &x);
        for (b, y) in y.iter().enumerate() {
            io.store(i + b * L, y);
        }
        i += K * L;
    }
    while i + L <= n {
        let y = blocks::<A, N, 1>(m, &mut s, &[io.load(i)]);
        io.store(i, &y[0]);
        i += L;
    }
    if i < n {
        let k = n - i;
        for j in 0..k {
            st.xbuf[j] = io.get(i + j);
        }
        let y = outputs::<A, N, 1>(m, &[s], &[st.xbuf])[0];
        for j in 0..k {
            io.set(i + j, y[j]);
        }
        st.pos = k;
    }
    st.s[..N].copy_from_slice(&s);
}

/// `KB` consecutive blocks from state `s`: their outputs, and `s` advanced past them.
#[inline(always)]
fn blocks<A: Arith, const N: usize, const KB: usize>(
    m: &View<'_, N>,
    s: &mut [f64; N],
    x: &[[f64; L]; KB],
) -> [[f64; L]; KB] {
    let qx = inputs_to_state::<A, N, KB>(m, x);
    let mut starts = [[0.0; N]; KB];
    for b in 0..KB {
        starts[b] = *s;
        *s = advance::<A, N>(m, s, &qx[b]);
    }
    outputs::<A, N, KB>(m, &starts, x)
}

/// One vector's worth of rows.
type V = [f64; W];

/// `acc += col · x`, one vector.
#[inline(always)]
fn vfma<A: Arith>(col: &V, x: f64, acc: &mut V) {
    for i in 0..W {
        acc[i] = A::fma(col[i], x, acc[i]);
    }
}

/// `y = T x + O s` for each block: the columns of `T`, then of `O`, in order. The
/// accumulators are indexed by constants only (blocks, vectors), so they stay in
/// registers; the column loops need not unroll.
#[inline(always)]
fn outputs<A: Arith, const N: usize, const KB: usize>(
    m: &View<'_, N>,
    s: &[[f64; N]; KB],
    x: &[[f64; L]; KB],
) -> [[f64; L]; KB] {
    let mut y = [[[0.0; W]; H]; KB];
    for c in 0..L {
        let col = &m.t[c];
        for b in 0..KB {
            let xc = x[b][c];
            for h in 0..H {
                // Vectors above the diagonal's are zero in T.
                if h >= c / W {
                    vfma::<A>(&col[h], xc, &mut y[b][h]);
                }
            }
        }
    }
    for k in 0..N {
        let col = &m.o[k];
        for b in 0..KB {
            let sk = s[b][k];
            for h in 0..H {
                vfma::<A>(&col[h], sk, &mut y[b][h]);
            }
        }
    }
    array::from_fn(|b| {
        let mut out = [0.0; L];
        out.copy_from_slice(y[b].as_flattened());
        out
    })
}

/// `Q x` for each block, one accumulator per row: `Q`'s columns alternate in sign
/// where the poles are near z = −1, and partial sums over alternate columns would cancel.
#[inline(always)]
fn inputs_to_state<A: Arith, const N: usize, const KB: usize>(
    m: &View<'_, N>,
    x: &[[f64; L]; KB],
) -> [[f64; N]; KB] {
    let mut acc = [[0.0; N]; KB];
    for j in 0..L {
        for b in 0..KB {
            let xj = x[b][j];
            for r in 0..N {
                acc[b][r] = A::fma(m.q[j][r], xj, acc[b][r]);
            }
        }
    }
    acc
}

/// `s' = Q x + Aᴸ s`, the low part of `Aᴸ` first: four accumulators, one per section
/// (mod 4), so the state's dependency chain is four multiply–adds and two additions
/// long (N = 8) instead of 2N.
#[inline(always)]
fn advance<A: Arith, const N: usize>(m: &View<'_, N>, s: &[f64; N], qx: &[f64; N]) -> [f64; N] {
    let mut acc = [*qx, [0.0; N], [0.0; N], [0.0; N]];
    for al in [m.al_lo, m.al] {
        // Section p = p0 + g adds into accumulator g: a constant index, so the
        // accumulators stay in registers.
        for p0 in (0..N / 2).step_by(4) {
            for (g, a) in acc.iter_mut().enumerate() {
                let p = p0 + g;
                if p < N / 2 {
                    for k in [2 * p, 2 * p + 1] {
                        for r in 0..N {
                            a[r] = A::fma(al[k][r], s[k], a[r]);
                        }
                    }
                }
            }
        }
    }
    array::from_fn(|r| (acc[0][r] + acc[1][r]) + (acc[2][r] + acc[3][r]))
}

#[cfg(test)]
mod tests;
