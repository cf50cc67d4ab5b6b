//! [`ThrusterState::step_shaft_speed`](super::ThrusterState::step_shaft_speed) two thrusters at a
//! time, in the two lanes of SSE2 vectors (x86_64, where SSE2 is always present).
//!
//! Every lane runs exactly the scalar operations of the one-thruster step, in the same order:
//! the advance speed ([`super::thrust_model::advance_speed`] with nalgebra's cross and dot
//! product written out), the clipped command (`f64::clamp`: `x < lo` then `x > hi`, NaN passing
//! through), the lag update and the thrust `theta K_T(J_a) rho D^4 |n| n` with `K_T`'s Horner
//! fold. IEEE arithmetic is per lane, and each of the scalar step's branches becomes either a
//! comparison mask that selects between the values the two branches give or, for the sign of
//! `n`, a table of both lanes' coefficients indexed by the two signs, so every thrust and shaft
//! speed is bit for bit the scalar one.

use std::arch::x86_64::{
    __m128d, _mm_add_pd, _mm_and_pd, _mm_andnot_pd, _mm_cmpeq_pd, _mm_cmpge_pd, _mm_cmpgt_pd, _mm_cmplt_pd,
    _mm_cmpneq_pd, _mm_div_pd, _mm_loadu_pd, _mm_max_pd, _mm_min_pd, _mm_movemask_pd, _mm_mul_pd, _mm_or_pd,
    _mm_set1_pd, _mm_setzero_pd, _mm_sqrt_pd, _mm_storeu_pd, _mm_sub_pd, _mm_xor_pd,
};

use crate::base::math::{Vector3, Vector6};
use crate::propulsion::thrust_model::{J_CLAMP, KERNEL_COEFFICIENTS, ThrustKernel};

/// The `K_T` coefficients (highest power first) and then the loss factor `theta` of both lanes
/// of a [`Pair`] for one combination of branches.
type Branches = [[f64; 2]; KERNEL_COEFFICIENTS + 1];

/// Two thrusters' constants, lane by lane (`[first, second]`).
#[derive(Debug, Clone, Copy, Default)]
struct Pair {
    position: [[f64; 2]; 3],
    direction: [[f64; 2]; 3],
    /// `1 - w`.
    keep: [f64; 2],
    max_shaft_speed: [f64; 2],
    diameter: [f64; 2],
    rho_d4: [f64; 2],
    /// All ones in the lane of a failed thruster, else zero.
    failed: [f64; 2],
    /// Indexed by `_mm_movemask_pd(n >= 0)`: bit `l` set when lane `l` runs forward (`n >= 0`,
    /// `kt_forward` and `loss_forward`), clear when it runs in reverse.
    branches: [Branches; 4],
}

/// The thrusters of a [`super::ThrusterState`] in pairs, the last one of an odd count left to
/// the scalar step.
#[derive(Debug, Clone)]
pub(crate) struct MotorPairs {
    pairs: Vec<Pair>,
}

/// One thruster's part of a [`Pair`].
pub(crate) struct Lane<'a> {
    pub(crate) position: &'a Vector3,
    pub(crate) direction: &'a Vector3,
    pub(crate) wake_fraction: f64,
    pub(crate) thrust: &'a ThrustKernel,
}

/// `a: &[f64; 2]` (or a slice of two) as a vector.
macro_rules! load {
    ($a:expr) => {{
        let a: &[f64] = $a;
        assert!(a.len() >= 2);
        // SAFETY: `a` holds at least two f64; unaligned load
        unsafe { _mm_loadu_pd(a.as_ptr()) }
    }};
}

/// `if mask { a } else { b }` per lane.
macro_rules! select {
    ($mask:expr, $a:expr, $b:expr) => {{
        let mask = $mask;
        _mm_or_pd(_mm_and_pd(mask, $a), _mm_andnot_pd(mask, $b))
    }};
}

impl MotorPairs {
    /// The pairs of `lanes` (in column order), or `None` unless every thruster's `K_T` curves are
    /// kernel polynomials ([`ThrustKernel::is_polynomial`]) and every `n_max` is `>= 0`: the
    /// scalar `clamp(-n_max, n_max)` panics for a NaN or negative `n_max` (a model the scenario
    /// refuses, but the library's public fields allow), where `maxpd`/`minpd` would pass the
    /// command on unclamped, so such a model keeps the scalar step.
    pub(crate) fn new(lanes: &[Lane<'_>]) -> Option<Self> {
        if !lanes.iter().all(|l| l.thrust.is_polynomial() && l.thrust.max_shaft_speed >= 0.0) {
            return None;
        }
        let pairs = lanes
            .chunks_exact(2)
            .map(|two| {
                let mut p = Pair::default();
                for (l, t) in two.iter().enumerate() {
                    for a in 0..3 {
                        p.position[a][l] = t.position[a];
                        p.direction[a][l] = t.direction[a];
                    }
                    p.keep[l] = 1.0 - t.wake_fraction;
                    let k = t.thrust;
                    p.max_shaft_speed[l] = k.max_shaft_speed;
                    p.diameter[l] = k.diameter;
                    p.rho_d4[l] = k.rho_d4;
                    for (bits, b) in p.branches.iter_mut().enumerate() {
                        let forward = bits & (1 << l) != 0;
                        let (kt, loss) =
                            if forward { (&k.kt_forward, k.loss_forward) } else { (&k.kt_reverse, k.loss_reverse) };
                        for (coefficient, value) in b.iter_mut().zip(kt.0.iter()) {
                            coefficient[l] = *value;
                        }
                        b[KERNEL_COEFFICIENTS][l] = loss;
                    }
                }
                p
            })
            .collect();
        Some(Self { pairs })
    }

    /// Mark thrusters failed (`failed[i]`, in column order).
    pub(crate) fn set_failed(&mut self, failed: &[bool]) {
        for (p, two) in self.pairs.iter_mut().zip(failed.chunks_exact(2)) {
            p.failed = [0, 1].map(|l| if two[l] { f64::from_bits(u64::MAX) } else { 0.0 });
        }
    }

    /// One step of the paired thrusters (the first `2 * pairs` of the slices): shaft speeds `n`
    /// towards `n_cmd` with lag factors `alpha` (0 command for failed ones), thrusts into `f_out`,
    /// for body velocity `nu` and current `current_body`. Returns how many thrusters it stepped.
    pub(crate) fn step(
        &self,
        n: &mut [f64],
        alpha: &[f64],
        n_cmd: &[f64],
        nu: &Vector6,
        current_body: &Vector3,
        f_out: &mut [f64],
    ) -> usize {
        let count = 2 * self.pairs.len();
        assert!(
            n.len() >= count && alpha.len() >= count && n_cmd.len() >= count && f_out.len() >= count,
            "the paired step needs {count} shaft speeds, lag factors, commands and thrusts"
        );
        // SAFETY: SSE2 is part of every x86_64 CPU (the baseline of the target)
        unsafe { step_sse2(self, n, alpha, n_cmd, nu, current_body, f_out) };
        count
    }
}

/// [`MotorPairs::step`].
///
/// # Safety
/// The CPU must support SSE2 (every x86_64 CPU does).
#[target_feature(enable = "sse2")]
#[inline]
unsafe fn step_sse2(
    motors: &MotorPairs,
    n: &mut [f64],
    alpha: &[f64],
    n_cmd: &[f64],
    nu: &Vector6,
    current_body: &Vector3,
    f_out: &mut [f64],
) {
    let v = [_mm_set1_pd(nu[0]), _mm_set1_pd(nu[1]), _mm_set1_pd(nu[2])];
    let w = [_mm_set1_pd(nu[3]), _mm_set1_pd(nu[4]), _mm_set1_pd(nu[5])];
    let vc = [_mm_set1_pd(current_body[0]), _mm_set1_pd(current_body[1]), _mm_set1_pd(current_body[2])];
    let zero = _mm_setzero_pd();
    let (j_lo, j_hi) = (_mm_set1_pd(-J_CLAMP), _mm_set1_pd(J_CLAMP));
    let sign_bit = _mm_set1_pd(-0.0);
    let lanes =
        n.chunks_exact_mut(2).zip(alpha.chunks_exact(2)).zip(n_cmd.chunks_exact(2).zip(f_out.chunks_exact_mut(2)));
    for (pair, ((n, alpha), (n_cmd, f_out))) in motors.pairs.iter().zip(lanes) {
        // advance speed (1 - w) d . ((v + omega x l) - v_c), nalgebra's cross and dot
        let l = [load!(&pair.position[0]), load!(&pair.position[1]), load!(&pair.position[2])];
        let cross = [
            _mm_sub_pd(_mm_mul_pd(w[1], l[2]), _mm_mul_pd(w[2], l[1])),
            _mm_sub_pd(_mm_mul_pd(w[2], l[0]), _mm_mul_pd(w[0], l[2])),
            _mm_sub_pd(_mm_mul_pd(w[0], l[1]), _mm_mul_pd(w[1], l[0])),
        ];
        let rel: [__m128d; 3] = std::array::from_fn(|a| _mm_sub_pd(_mm_add_pd(v[a], cross[a]), vc[a]));
        let d = [load!(&pair.direction[0]), load!(&pair.direction[1]), load!(&pair.direction[2])];
        let dot = _mm_add_pd(_mm_add_pd(_mm_mul_pd(d[0], rel[0]), _mm_mul_pd(d[1], rel[1])), _mm_mul_pd(d[2], rel[2]));
        let va = _mm_mul_pd(load!(&pair.keep), dot);
        // the command clamped to [-n_max, n_max] (`f64::clamp` is `maxpd(lo, x)` then
        // `minpd(hi, x)`: `x < lo` gives lo, then `x > hi` gives hi, and a NaN x passes), +0 when
        // failed; the lag
        let nmax = load!(&pair.max_shaft_speed);
        let cmd = _mm_min_pd(nmax, _mm_max_pd(_mm_xor_pd(nmax, sign_bit), load!(n_cmd)));
        let cmd = _mm_andnot_pd(load!(&pair.failed), cmd);
        let n_old = load!(n);
        let n_new = _mm_add_pd(n_old, _mm_mul_pd(load!(alpha), _mm_sub_pd(cmd, n_old)));
        // SAFETY: `n` holds two f64; unaligned store
        unsafe { _mm_storeu_pd(n.as_mut_ptr(), n_new) };
        // thrust theta K_T(J) rho D^4 |n| n, J = va / (n D) (+0 at n = 0) clamped to +-J_CLAMP,
        // the branch of sign(n) per lane
        let j = _mm_andnot_pd(_mm_cmpeq_pd(n_new, zero), _mm_div_pd(va, _mm_mul_pd(n_new, load!(&pair.diameter))));
        let j = _mm_min_pd(j_hi, _mm_max_pd(j_lo, j));
        let b = &pair.branches[_mm_movemask_pd(_mm_cmpge_pd(n_new, zero)) as usize & 3];
        let mut kt = zero;
        for c in &b[..KERNEL_COEFFICIENTS] {
            kt = _mm_add_pd(_mm_mul_pd(kt, j), load!(c));
        }
        let coefficient = _mm_mul_pd(load!(&b[KERNEL_COEFFICIENTS]), kt);
        let abs = _mm_andnot_pd(sign_bit, n_new);
        let f = _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(coefficient, load!(&pair.rho_d4)), abs), n_new);
        // SAFETY: `f_out` holds two f64; unaligned store
        unsafe { _mm_storeu_pd(f_out.as_mut_ptr(), f) };
    }
}

/// `tau = T f` for the column-major `6 x N` matrix `columns` and the thrusts `f` (the first
/// `min(N, f.len())`), each row summed `((0.0 + t_k0 f_0) + t_k1 f_1) + ...` as the scalar loop
/// `tau[k] += column[k] * f_i` sums it, rows in pairs (two lanes of SSE2 vectors).
#[inline]
pub(crate) fn wrench(columns: &[f64], f: &[f64]) -> [f64; 6] {
    /// # Safety
    /// The CPU must support SSE2 (every x86_64 CPU does).
    #[target_feature(enable = "sse2")]
    #[inline]
    unsafe fn sse2(columns: &[f64], f: &[f64]) -> [f64; 6] {
        let mut tau = [_mm_setzero_pd(); 3];
        for (column, fi) in columns.chunks_exact(6).zip(f) {
            let fi = _mm_set1_pd(*fi);
            for (r, t) in tau.iter_mut().enumerate() {
                *t = _mm_add_pd(*t, _mm_mul_pd(load!(&column[2 * r..]), fi));
            }
        }
        let mut out = [0.0; 6];
        for (r, t) in tau.into_iter().enumerate() {
            // SAFETY: `out[2 r..]` holds two f64; unaligned store
            unsafe { _mm_storeu_pd(out[2 * r..].as_mut_ptr(), t) };
        }
        out
    }
    // SAFETY: SSE2 is part of every x86_64 CPU (the baseline of the target)
    unsafe { sse2(columns, f) }
}

/// The bollard constants of two thrusters in lanes (see [`BollardPairs`]).
#[derive(Debug, Clone, Copy)]
struct BollardPair {
    forward: [f64; 2],
    reverse: [f64; 2],
    max_shaft_speed: [f64; 2],
}

/// [`ThrustKernel::bollard_shaft_speed`] two thrusters at a time, the last one of an odd count
/// left to the scalar map.
#[derive(Debug, Clone)]
pub(crate) struct BollardPairs {
    pairs: Vec<BollardPair>,
}

impl BollardPairs {
    /// The pairs of `kernels` (column order), or `None` when a bollard constant or `n_max` is NaN:
    /// then the scalar `sqrt(|f| / k0).min(n_max)` (a `minnum`, which drops a NaN operand) may
    /// differ from `minpd`, which returns its second operand.
    pub(crate) fn new(kernels: &[&ThrustKernel]) -> Option<Self> {
        if kernels
            .iter()
            .any(|k| k.bollard_forward.is_nan() || k.bollard_reverse.is_nan() || k.max_shaft_speed.is_nan())
        {
            return None;
        }
        let pairs = kernels
            .chunks_exact(2)
            .map(|two| BollardPair {
                forward: [two[0].bollard_forward, two[1].bollard_forward],
                reverse: [two[0].bollard_reverse, two[1].bollard_reverse],
                max_shaft_speed: [two[0].max_shaft_speed, two[1].max_shaft_speed],
            })
            .collect();
        Some(Self { pairs })
    }

    /// The bollard shaft speeds `n_cmd` of the paired thrusters' commands `f_cmd` (the first
    /// `2 * pairs` of the slices), each lane exactly [`ThrustKernel::bollard_shaft_speed`]:
    /// `+0` unless `f` is finite and non-zero and `k0 > 0` (never NaN here), else
    /// `signum(f) * min(sqrt(|f| / k0), n_max)` (`x` is never NaN there, so `minpd` is `minnum`).
    /// Returns how many thrusters it mapped.
    #[inline]
    pub(crate) fn map(&self, f_cmd: &[f64], n_cmd: &mut [f64]) -> usize {
        /// # Safety
        /// The CPU must support SSE2 (every x86_64 CPU does).
        #[target_feature(enable = "sse2")]
        #[inline]
        unsafe fn sse2(pairs: &[BollardPair], f_cmd: &[f64], n_cmd: &mut [f64]) {
            let zero = _mm_setzero_pd();
            let (sign_bit, one, inf) = (_mm_set1_pd(-0.0), _mm_set1_pd(1.0), _mm_set1_pd(f64::INFINITY));
            for (p, (f, n)) in pairs.iter().zip(f_cmd.chunks_exact(2).zip(n_cmd.chunks_exact_mut(2))) {
                let f = load!(f);
                let abs = _mm_andnot_pd(sign_bit, f);
                let k0 = select!(_mm_cmpgt_pd(f, zero), load!(&p.forward), load!(&p.reverse));
                let ok = _mm_and_pd(_mm_and_pd(_mm_cmpneq_pd(f, zero), _mm_cmplt_pd(abs, inf)), _mm_cmpgt_pd(k0, zero));
                let bollard = _mm_min_pd(_mm_sqrt_pd(_mm_div_pd(abs, k0)), load!(&p.max_shaft_speed));
                let signum = _mm_or_pd(_mm_and_pd(f, sign_bit), one);
                // SAFETY: `n` holds two f64; unaligned store
                unsafe { _mm_storeu_pd(n.as_mut_ptr(), _mm_and_pd(ok, _mm_mul_pd(signum, bollard))) };
            }
        }
        let count = 2 * self.pairs.len();
        assert!(f_cmd.len() >= count && n_cmd.len() >= count, "the paired bollard map needs {count} commands");
        // SAFETY: SSE2 is part of every x86_64 CPU (the baseline of the target)
        unsafe { sse2(&self.pairs, f_cmd, n_cmd) };
        count
    }
}
