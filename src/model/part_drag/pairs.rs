//! A body's part drags, evaluated two parts at a time where two parts take the same path
//! through [`PartDrag::force`] (the two vehicles of a fleet, its two arms): the pair's constants
//! sit in the two lanes of SSE2 vectors on x86_64 and every operation of the scalar evaluation is
//! done once for both, in the same order, so each lane is bit for bit its part's own
//! `PartDrag::force` (the strip's uniform-or-not branch becomes a lane mask; a NaN comes out
//! where the scalar gives NaN, its payload not guaranteed). Other parts, and
//! every part on other targets, are evaluated one by one.

use super::{Block, PartDrag, Stations};
use crate::base::math::Vector6;

/// At most this many parts are evaluated through the pairs (their forces are held on the stack
/// until they are handed out in part order); a body with more is evaluated part by part.
const MAX_PAIRED: usize = 16;

/// The part drags of one body and the plan that pairs them.
#[derive(Debug, Clone, PartialEq)]
pub struct PartDrags {
    parts: Vec<PartDrag>,
    plan: Vec<Eval>,
    /// Whether the plan evaluates the parts in part order (each pair `a, a + 1`), so that its
    /// forces can be handed out as they come, without a buffer.
    in_order: bool,
}

/// One evaluation of the plan.
#[derive(Debug, Clone, PartialEq)]
enum Eval {
    /// Part `i` alone.
    One(usize),
    /// Parts `a` and `b` (`a < b`) in lanes 0 and 1.
    Two { a: usize, b: usize, lanes: Box<Lanes> },
}

/// The path a part takes through [`PartDrag::force`]; two parts pair when theirs are equal.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Path {
    /// One station at the hydro origin, diagonal `Q_tt`; `rr`: a diagonal `Q_rr` (else zero).
    Origin { rr: bool },
    /// A strip on the own x axis (no offset), diagonal `Q_tt`; `rr` as above.
    Strip { rr: bool },
}

fn path_of(p: &PartDrag) -> Option<Path> {
    let rr = match p.q_rr {
        Block::Zero => false,
        Block::Diagonal(_) => true,
        Block::Full(_) => return None,
    };
    if p.cross.is_some() || !matches!(p.q_tt, Block::Diagonal(_)) {
        return None;
    }
    match &p.stations {
        Stations::Origin(_) => Some(Path::Origin { rr }),
        Stations::Strip(s) if s.offset.is_none() => Some(Path::Strip { rr }),
        Stations::Strip(_) | Stations::Points(_) => None,
    }
}

/// Two parts' constants, lane 0 the first part's, lane 1 the second's.
#[derive(Debug, Clone, PartialEq)]
struct Lanes {
    path: Path,
    /// Both parts' rotations diagonal ([`PartDrag::rotate`]).
    diagonal: bool,
    /// `R^T` and `R`, row-major (`[3 i + j]` is entry `(i, j)`).
    rotation_t: [[f64; 2]; 9],
    rotation: [[f64; 2]; 9],
    origin: [[f64; 2]; 3],
    q_tt: [[f64; 2]; 3],
    /// Zeros when the path has no `Q_rr`.
    q_rr: [[f64; 2]; 3],
    /// The origin station's weight (origin path).
    weight: [f64; 2],
    /// The strip's `s0, s1, len, d2, d3, per_len` (strip path).
    strip: [[f64; 2]; 6],
}

impl Lanes {
    fn new(a: &PartDrag, b: &PartDrag, path: Path) -> Self {
        debug_assert!(path_of(a) == Some(path) && path_of(b) == Some(path), "a pair off its path");
        let pair = |f: &dyn Fn(&PartDrag) -> f64| [f(a), f(b)];
        let diagonal = |blk: &Block, k: usize| match blk {
            Block::Diagonal(d) => d[k],
            Block::Zero | Block::Full(_) => 0.0,
        };
        let weight = |p: &PartDrag| match p.stations {
            Stations::Origin(w) => w,
            Stations::Strip(_) | Stations::Points(_) => 0.0,
        };
        let strip = |p: &PartDrag, k: usize| match &p.stations {
            Stations::Strip(s) => [s.s0, s.s1, s.len, s.d2, s.d3, s.per_len][k],
            Stations::Origin(_) | Stations::Points(_) => 0.0,
        };
        debug_assert!(a.diagonal == b.diagonal, "a pair of rotations of two kinds");
        Self {
            path,
            diagonal: a.diagonal,
            rotation_t: std::array::from_fn(|k| pair(&|p| p.rotation_t[(k / 3, k % 3)])),
            rotation: std::array::from_fn(|k| pair(&|p| p.rotation[(k / 3, k % 3)])),
            origin: std::array::from_fn(|k| pair(&|p| p.origin[k])),
            q_tt: std::array::from_fn(|k| pair(&|p| diagonal(&p.q_tt, k))),
            q_rr: std::array::from_fn(|k| pair(&|p| diagonal(&p.q_rr, k))),
            weight: pair(&weight),
            strip: std::array::from_fn(|k| pair(&|p| strip(p, k))),
        }
    }
}

impl PartDrags {
    /// The drags of a body's parts, in part order, with the pairs planned: each pairable part
    /// goes with the next unpaired part of the same path whose rotation is of the same kind
    /// (diagonal or not, as `PartDrag::rotate` takes it).
    pub fn new(parts: Vec<PartDrag>) -> Self {
        // two parts pair when they take the same path with rotations of the same kind
        let paths: Vec<Option<(Path, bool)>> =
            parts.iter().map(|p| path_of(p).map(|path| (path, p.diagonal))).collect();
        let mut taken = vec![false; parts.len()];
        let mut plan = Vec::new();
        for a in 0..parts.len() {
            if taken[a] {
                continue;
            }
            taken[a] = true;
            let partner = paths[a].and_then(|pa| (a + 1..parts.len()).find(|&b| !taken[b] && paths[b] == Some(pa)));
            match (partner, paths[a]) {
                (Some(b), Some((path, _))) if parts.len() <= MAX_PAIRED => {
                    taken[b] = true;
                    plan.push(Eval::Two { a, b, lanes: Box::new(Lanes::new(&parts[a], &parts[b], path)) });
                }
                _ => plan.push(Eval::One(a)),
            }
        }
        let mut next = 0;
        let in_order = plan.iter().all(|e| {
            let (first, last) = match e {
                Eval::One(i) => (*i, *i),
                Eval::Two { a, b, .. } => (*a, *b),
            };
            let ok = first == next && last - first <= 1;
            next = last + 1;
            ok
        });
        Self { parts, plan, in_order }
    }

    /// How many evaluations of the plan are pairs (for tests and the docs).
    pub fn pairs(&self) -> usize {
        self.plan.iter().filter(|e| matches!(e, Eval::Two { .. })).count()
    }

    /// Hand each part's drag `PartDrag::force(nu_r)` to `each` as `(index, force)`, in part
    /// order: bit for bit `for (i, p) in parts.iter().enumerate() { each(i, &p.force(nu_r)) }`.
    #[inline]
    pub fn for_each_force(&self, nu_r: &Vector6, mut each: impl FnMut(usize, &Vector6)) {
        let n = self.parts.len();
        if n > MAX_PAIRED || self.plan.len() == n {
            for (i, p) in self.parts.iter().enumerate() {
                each(i, &p.force(nu_r));
            }
            return;
        }
        if self.in_order {
            for e in &self.plan {
                match e {
                    Eval::One(i) => each(*i, &self.parts[*i].force(nu_r)),
                    Eval::Two { a, b, lanes } => {
                        let (fa, fb) = two_forces(lanes, &self.parts[*a], &self.parts[*b], nu_r);
                        each(*a, &fa);
                        each(*b, &fb);
                    }
                }
            }
            return;
        }
        let mut forces = [Vector6::zeros(); MAX_PAIRED];
        for e in &self.plan {
            match e {
                Eval::One(i) => forces[*i] = self.parts[*i].force(nu_r),
                Eval::Two { a, b, lanes } => {
                    let (fa, fb) = two_forces(lanes, &self.parts[*a], &self.parts[*b], nu_r);
                    forces[*a] = fa;
                    forces[*b] = fb;
                }
            }
        }
        for (i, f) in forces[..n].iter().enumerate() {
            each(i, f);
        }
    }
}

impl std::ops::Deref for PartDrags {
    type Target = [PartDrag];
    fn deref(&self) -> &[PartDrag] {
        &self.parts
    }
}

/// The two parts' forces: in SSE2 lanes on x86_64, one by one elsewhere.
#[inline]
fn two_forces(lanes: &Lanes, a: &PartDrag, b: &PartDrag, nu_r: &Vector6) -> (Vector6, Vector6) {
    #[cfg(target_arch = "x86_64")]
    {
        let _ = (a, b);
        // SAFETY: SSE2 is part of every x86_64 CPU (the baseline of the target)
        unsafe { sse2::two_forces(lanes, nu_r) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = lanes;
        (a.force(nu_r), b.force(nu_r))
    }
}

#[cfg(target_arch = "x86_64")]
mod sse2 {
    use super::{Lanes, Path};
    use crate::base::math::Vector6;
    use crate::model::part_drag::STRIP_UNIFORM;
    use std::arch::x86_64::{
        __m128d, _mm_add_pd, _mm_and_pd, _mm_andnot_pd, _mm_cmple_pd, _mm_div_pd, _mm_loadu_pd, _mm_movemask_pd,
        _mm_mul_pd, _mm_or_pd, _mm_set1_pd, _mm_setzero_pd, _mm_storeu_pd, _mm_sub_pd, _mm_xor_pd,
    };

    type V3 = [__m128d; 3];

    /// # Safety
    /// The CPU must support SSE2 (every x86_64 CPU does).
    ///
    /// Not inlined: one copy in the binary. As an inline function each codegen unit that used
    /// it compiled its own copy, and the copies' register allocations differed (541 and 572
    /// instructions; which one the plant called moved with unrelated changes, by about 20
    /// instructions per call, 1% of a run).
    #[target_feature(enable = "sse2")]
    #[inline(never)]
    pub(super) unsafe fn two_forces(l: &Lanes, nu_r: &Vector6) -> (Vector6, Vector6) {
        let ld = |a: &[f64; 2]| {
            // SAFETY: `a` holds two f64; unaligned load
            unsafe { _mm_loadu_pd(a.as_ptr()) }
        };
        let (add, sub, mul, div) =
            (|a, b| _mm_add_pd(a, b), |a, b| _mm_sub_pd(a, b), |a, b| _mm_mul_pd(a, b), |a, b| _mm_div_pd(a, b));
        let sign = _mm_set1_pd(-0.0);
        let abs = |a| _mm_andnot_pd(sign, a);
        let neg = |a| _mm_xor_pd(sign, a);
        let zero = _mm_setzero_pd();
        // `a x b` as nalgebra forms it: (a_y b_z - a_z b_y, a_z b_x - a_x b_z, a_x b_y - a_y b_x)
        let cross = |a: &V3, b: &V3| -> V3 {
            [
                sub(mul(a[1], b[2]), mul(a[2], b[1])),
                sub(mul(a[2], b[0]), mul(a[0], b[2])),
                sub(mul(a[0], b[1]), mul(a[1], b[0])),
            ]
        };
        // `m x` as nalgebra's gemv: row i is (m_i0 x_0 + m_i1 x_1) + m_i2 x_2
        let matvec = |m: &[[f64; 2]; 9], x: &V3| -> V3 {
            std::array::from_fn(|i| {
                add(add(mul(ld(&m[3 * i]), x[0]), mul(ld(&m[3 * i + 1]), x[1])), mul(ld(&m[3 * i + 2]), x[2]))
            })
        };
        // `PartDrag::rotate`: the diagonal products alone for diagonal rotations
        let rotate = |m: &[[f64; 2]; 9], x: &V3| -> V3 {
            if l.diagonal { [mul(ld(&m[0]), x[0]), mul(ld(&m[4]), x[1]), mul(ld(&m[8]), x[2])] } else { matvec(m, x) }
        };
        let abs_sq = |v: &V3| -> V3 { std::array::from_fn(|k| mul(abs(v[k]), v[k])) };
        let origin: V3 = std::array::from_fn(|k| ld(&l.origin[k]));
        let q_tt: V3 = std::array::from_fn(|k| ld(&l.q_tt[k]));
        let vo: V3 = std::array::from_fn(|k| _mm_set1_pd(nu_r[k]));
        let wo: V3 = std::array::from_fn(|k| _mm_set1_pd(nu_r[3 + k]));
        // the part's velocity at its hydro origin, own axes: R^T (v + omega x r), R^T omega
        let c = cross(&wo, &origin);
        let v = rotate(&l.rotation_t, &[add(vo[0], c[0]), add(vo[1], c[1]), add(vo[2], c[2])]);
        let w = rotate(&l.rotation_t, &wo);
        let (rr, (f, m)) = match l.path {
            Path::Origin { rr } => {
                // f = 0 + (Q_tt (|v| .* v)) * weight
                let weight = ld(&l.weight);
                let sq = abs_sq(&v);
                let f: V3 = std::array::from_fn(|k| add(zero, mul(mul(q_tt[k], sq[k]), weight)));
                (rr, (f, [zero; 3]))
            }
            Path::Strip { rr } => {
                let s: [__m128d; 6] = std::array::from_fn(|k| ld(&l.strip[k]));
                let (s0, s1, len, d2, d3, per_len) = (s[0], s[1], s[2], s[3], s[4], s[5]);
                let half = _mm_set1_pd(0.5);
                let (two, three, quarter) = (_mm_set1_pd(2.0), _mm_set1_pd(3.0), _mm_set1_pd(0.25));
                let uniform = _mm_set1_pd(STRIP_UNIFORM);
                // Strip::integrals(a, b): each lane's form taken by its own test, a form only
                // evaluated when a lane takes it
                let integrals = |a: __m128d, b: __m128d| -> (__m128d, __m128d) {
                    let taylor = _mm_cmple_pd(mul(abs(b), len), mul(uniform, abs(a)));
                    let taylor_form = || {
                        let aa = mul(abs(a), a);
                        let t0 = add(mul(aa, len), mul(mul(abs(a), b), d2));
                        let t1 = add(mul(mul(aa, d2), half), div(mul(mul(mul(two, abs(a)), b), d3), three));
                        (t0, t1)
                    };
                    let closed_form = || {
                        let g = |x: __m128d| div(mul(mul(x, x), abs(x)), three);
                        // `* 0.25`, as the scalar form takes it (`/ 4` bit for bit)
                        let h = |x: __m128d| mul(mul(mul(mul(x, x), x), abs(x)), quarter);
                        let (x0, x1) = (add(a, mul(b, s0)), add(a, mul(b, s1)));
                        let dg = sub(g(x1), g(x0));
                        let c0 = div(dg, b);
                        let c1 = div(sub(sub(h(x1), h(x0)), mul(a, dg)), mul(b, b));
                        (c0, c1)
                    };
                    match _mm_movemask_pd(taylor) {
                        0b11 => taylor_form(),
                        0b00 => closed_form(),
                        _ => {
                            let ((t0, t1), (c0, c1)) = (taylor_form(), closed_form());
                            let pick = |t, c| _mm_or_pd(_mm_and_pd(taylor, t), _mm_andnot_pd(taylor, c));
                            (pick(t0, c0), pick(t1, c1))
                        }
                    }
                };
                // Strip::uniform_integrals(a)
                let ax = mul(abs(v[0]), v[0]);
                let (x0, x1) = (mul(ax, len), mul(mul(ax, d2), half));
                let (y0, y1) = integrals(v[1], w[2]);
                let (z0, z1) = integrals(v[2], neg(w[1]));
                let i0 = [mul(x0, per_len), mul(y0, per_len), mul(z0, per_len)];
                let i1 = [mul(x1, per_len), mul(y1, per_len), mul(z1, per_len)];
                let fs: V3 = std::array::from_fn(|k| mul(q_tt[k], i0[k]));
                let fs1: V3 = std::array::from_fn(|k| mul(q_tt[k], i1[k]));
                // f = 0 + fs; the moment gets e_x x fs1 = (0, -fs1_z, fs1_y) after Q_rr's term
                let f: V3 = std::array::from_fn(|k| add(zero, fs[k]));
                (rr, (f, [zero, neg(fs1[2]), fs1[1]]))
            }
        };
        // m = (0 + Q_rr (|w| .* w)) + strip moment, as the scalar sums it
        let m: V3 = if rr {
            let sq = abs_sq(&w);
            let mr: V3 = std::array::from_fn(|k| add(zero, mul(ld(&l.q_rr[k]), sq[k])));
            match l.path {
                Path::Strip { .. } => std::array::from_fn(|k| add(mr[k], m[k])),
                Path::Origin { .. } => mr,
            }
        } else {
            match l.path {
                Path::Strip { .. } => std::array::from_fn(|k| add(zero, m[k])),
                Path::Origin { .. } => m,
            }
        };
        // back to O: F_O = R F, M_O = R M + r x F_O
        let fo = rotate(&l.rotation, &f);
        let rm = rotate(&l.rotation, &m);
        let rf = cross(&origin, &fo);
        let mo = [add(rm[0], rf[0]), add(rm[1], rf[1]), add(rm[2], rf[2])];
        let mut out = [[0.0; 2]; 6];
        for (o, x) in out.iter_mut().zip(fo.iter().chain(mo.iter())) {
            // SAFETY: `o` holds two f64; unaligned store
            unsafe { _mm_storeu_pd(o.as_mut_ptr(), *x) };
        }
        (Vector6::from_fn(|k, _| out[k][0]), Vector6::from_fn(|k, _| out[k][1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::math::Vector3;
    use crate::model::kinematics::rotation_from_rpy_deg;
    use crate::model::part::{Part, PartKind, Pose};
    use crate::model::shapes::{DragOverrides, Fluid, cuboid, cylinder, sphere};

    const ENV: Fluid = Fluid { rho: 1025.0, gravity: 9.81 };

    fn posed(mut p: Part, at: [f64; 3], rpy_deg: [f64; 3]) -> Part {
        p.pose = Pose { position: Vector3::from(at), rotation: rotation_from_rpy_deg(rpy_deg) };
        p
    }

    /// A part with a diagonal rotational drag (a vehicle's `K_p|p|`, `M_q|q|`, `N_r|r|`) of its own.
    fn with_rotational_drag(mut p: Part, k: [f64; 3]) -> Part {
        for (i, ki) in k.iter().enumerate() {
            p.hydro.quadratic_damping[(3 + i, 3 + i)] = *ki;
        }
        p
    }

    /// Parts of every path, each constant different (a lane reading its partner's constant
    /// changes its result): two of each pairable path, a cuboid (origin path, another `Q_tt`),
    /// and parts that stay alone (a cross-coupled `Q`, off-axis stations).
    fn fleet() -> Vec<Part> {
        let o = DragOverrides::default();
        let mut coupled = sphere("coupled", PartKind::Payload, 0.2, 40.0, 0.1, ENV, o);
        coupled.hydro.quadratic_damping[(0, 4)] = 3.0;
        let mut off_axis = cylinder("off", PartKind::Manipulator, 0.04, 0.6, 3.0, ENV, o);
        for (s, _) in &mut off_axis.drag_stations {
            s.y += 0.05;
        }
        vec![
            posed(sphere("payload", PartKind::Payload, 0.3, 100.0, 0.4, ENV, o), [0.1, -0.05, 0.2], [5.0, 0.0, 0.0]),
            posed(
                with_rotational_drag(
                    cuboid("vehicle a", PartKind::Vehicle, [1.0, 0.6, 0.5], 60.0, ENV, o),
                    [5.0, 9.0, 7.0],
                ),
                [1.6, 0.0, -0.1],
                [0.0, 0.0, 180.0],
            ),
            posed(cylinder("arm a", PartKind::Manipulator, 0.05, 0.5, 4.0, ENV, o), [0.85, 0.02, 0.0], [0.0, 3.0, 0.0]),
            posed(
                with_rotational_drag(
                    cuboid("vehicle b", PartKind::Vehicle, [1.1, 0.55, 0.45], 58.0, ENV, o),
                    [4.0, 8.5, 6.5],
                ),
                [-1.55, 0.1, 0.05],
                // diagonal, as vehicle a's (turned 180 deg): the pair takes the diagonal rotations
                [0.0, 0.0, 0.0],
            ),
            posed(
                cylinder("arm b", PartKind::Manipulator, 0.045, 0.55, 3.8, ENV, o),
                [-0.8, -0.03, 0.01],
                [0.0, 0.0, -170.0],
            ),
            posed(sphere("sphere b", PartKind::Payload, 0.25, 60.0, 0.3, ENV, o), [0.0, 0.7, -0.3], [10.0, 20.0, 30.0]),
            posed(coupled, [0.0, -0.6, 0.0], [0.0; 3]),
            posed(off_axis, [0.3, 0.3, 0.3], [0.0, 0.0, 45.0]),
            // strips with a rotational drag of their own (the strip path with Q_rr)
            posed(
                with_rotational_drag(
                    cylinder("arm c", PartKind::Manipulator, 0.05, 0.45, 3.5, ENV, o),
                    [0.2, 0.9, 0.8],
                ),
                [0.0, 0.9, 0.1],
                [0.0, 0.0, 90.0],
            ),
            posed(
                with_rotational_drag(cylinder("arm d", PartKind::Manipulator, 0.04, 0.5, 3.2, ENV, o), [0.3, 0.7, 1.1]),
                [0.05, -0.95, -0.1],
                [1.0, 0.0, -88.0],
            ),
        ]
    }

    /// For each strip of `d`'s own y and z integrals, whether the scalar evaluation at `nu_r`
    /// takes the Taylor (uniform) form: `|b| L <= STRIP_UNIFORM |a|`, as `Strip::integrals` decides.
    fn taylor_of(d: &PartDrag, nu_r: &Vector6) -> Option<[bool; 2]> {
        let Stations::Strip(st) = &d.stations else { return None };
        let (vo, wo) = (Vector3::new(nu_r[0], nu_r[1], nu_r[2]), Vector3::new(nu_r[3], nu_r[4], nu_r[5]));
        let v = d.rotation_t * (vo + wo.cross(&d.origin));
        let w = d.rotation_t * wo;
        let taylor = |a: f64, b: f64| b.abs() * st.len <= super::super::STRIP_UNIFORM * a.abs();
        Some([taylor(v.y, w.z), taylor(v.z, -w.y)])
    }

    fn same(a: &Vector6, b: &Vector6) -> bool {
        a.iter().zip(b.iter()).all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
    }

    /// Velocities that take every branch: strips with a uniform velocity (the Taylor form), with a
    /// sign change along them, pure rotation, signed zeros, huge and non-finite components.
    fn velocities() -> Vec<Vector6> {
        let mut out = vec![
            Vector6::zeros(),
            -Vector6::zeros(),
            Vector6::new(0.5, 0.0, 0.0, 0.0, 0.0, 0.0),
            Vector6::new(0.0, 0.3, -0.2, 0.0, 0.0, 0.0),
            Vector6::new(0.0, 0.3, -0.2, 1e-7, -1e-7, 1e-7),
            Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, -0.7),
            Vector6::new(0.0, 1e-3, 0.0, 0.0, 0.0, 2.0),
            Vector6::new(-0.0, 0.0, -0.0, 0.0, -0.0, 0.0),
            Vector6::new(1e200, -3e150, 1e-300, 0.0, 1e100, -1e-310),
            Vector6::new(f64::INFINITY, 0.1, 0.0, 0.0, 0.0, 0.0),
            Vector6::new(0.1, 0.2, 0.3, f64::NAN, 0.0, 0.0),
        ];
        let mut state = 0x2545_F491_4F6C_DD1D_u64;
        for k in 0..3000 {
            out.push(Vector6::from_fn(|_, _| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let x = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                x * 2.0
            }));
            // every third velocity turns slowly: its strips mostly take the Taylor form
            if k % 3 == 0 {
                for w in out.last_mut().into_iter().flat_map(|v| v.iter_mut().skip(3)) {
                    *w *= 1e-6;
                }
            }
        }
        // one arm's strip Taylor, its partner's closed (checked below)
        out.push(Vector6::new(0.0, 0.3, 0.0, 1e-3, 0.0, 0.0));
        out
    }

    #[test]
    fn pairs_give_bit_for_bit_each_parts_own_force() {
        let drags: Vec<PartDrag> = fleet().iter().map(PartDrag::new).collect();
        let set = PartDrags::new(drags.clone());
        // four pairs: the vehicles, the plain arms, the arms with a rotational drag, the two plain
        // spheres; the coupled sphere and the off-axis strip alone
        assert_eq!(set.pairs(), 4, "{:?}", set.plan.iter().map(|e| matches!(e, Eval::Two { .. })).collect::<Vec<_>>());
        // the vehicles' rotations are diagonal (their pair takes the diagonal products), the others' not
        let diagonal: Vec<bool> = set
            .plan
            .iter()
            .filter_map(|e| match e {
                Eval::Two { lanes, .. } => Some(lanes.diagonal),
                Eval::One(_) => None,
            })
            .collect();
        assert_eq!(diagonal.iter().filter(|d| **d).count(), 1, "{diagonal:?}");
        // the lanes' branches of the paired strips: both Taylor, both closed, one of each
        let strip_pairs: Vec<(usize, usize)> = set
            .plan
            .iter()
            .filter_map(|e| match e {
                Eval::Two { a, b, lanes } if matches!(lanes.path, Path::Strip { .. }) => Some((*a, *b)),
                _ => None,
            })
            .collect();
        assert_eq!(strip_pairs.len(), 2);
        let mut masks = [0usize; 3];
        for nu_r in velocities() {
            for (a, b) in &strip_pairs {
                let (ta, tb) = (taylor_of(&drags[*a], &nu_r).unwrap(), taylor_of(&drags[*b], &nu_r).unwrap());
                for k in 0..2 {
                    masks[match (ta[k], tb[k]) {
                        (true, true) => 0,
                        (false, false) => 1,
                        _ => 2,
                    }] += 1;
                }
            }
            let mut got = Vec::new();
            set.for_each_force(&nu_r, |i, f| got.push((i, *f)));
            assert_eq!(got.len(), drags.len());
            for (k, (i, f)) in got.iter().enumerate() {
                assert_eq!(*i, k, "handed out in part order");
                let expect = drags[k].force(&nu_r);
                assert!(same(f, &expect), "part {k} at nu_r {nu_r}: {f} != {expect}");
            }
        }
        assert!(masks.iter().all(|m| *m >= 10), "lanes both Taylor / both closed / mixed: {masks:?}");
    }

    #[test]
    fn parts_with_rotations_of_two_kinds_do_not_pair() {
        // two plain spheres on the origin path, one along the body's axes, one turned 30 deg:
        // each is evaluated alone, with its own rotation's form
        let o = DragOverrides::default();
        let parts = [
            posed(sphere("along", PartKind::Payload, 0.3, 100.0, 0.4, ENV, o), [0.4, 0.0, 0.1], [0.0; 3]),
            posed(sphere("turned", PartKind::Payload, 0.3, 100.0, 0.4, ENV, o), [-0.4, 0.0, 0.1], [0.0, 0.0, 30.0]),
        ];
        let drags: Vec<PartDrag> = parts.iter().map(PartDrag::new).collect();
        assert!(drags[0].diagonal && !drags[1].diagonal);
        let set = PartDrags::new(drags.clone());
        assert_eq!(set.pairs(), 0);
        for nu_r in velocities() {
            set.for_each_force(&nu_r, |i, f| assert!(same(f, &drags[i].force(&nu_r)), "part {i} at nu_r {nu_r}"));
        }
        // the same two parts both along the axes pair
        let both = [parts[0].clone(), posed(parts[1].clone(), [-0.4, 0.0, 0.1], [0.0, 0.0, 180.0])];
        assert_eq!(PartDrags::new(both.iter().map(PartDrag::new).collect()).pairs(), 1);
    }

    #[test]
    fn a_plan_in_part_order_hands_out_its_forces_as_they_come() {
        // the test fleet in the order its plan evaluates it: each pair adjacent
        let parts = fleet();
        let plan = PartDrags::new(parts.iter().map(PartDrag::new).collect()).plan;
        let order: Vec<usize> = plan
            .iter()
            .flat_map(|e| match e {
                Eval::One(i) => vec![*i],
                Eval::Two { a, b, .. } => vec![*a, *b],
            })
            .collect();
        let drags: Vec<PartDrag> = order.iter().map(|i| PartDrag::new(&parts[*i])).collect();
        let set = PartDrags::new(drags.clone());
        assert!(set.in_order && set.pairs() == 4, "{order:?}");
        assert!(
            !PartDrags::new(parts.iter().map(PartDrag::new).collect()).in_order,
            "the fleet's own order needs the buffer"
        );
        for nu_r in velocities() {
            let mut k = 0;
            set.for_each_force(&nu_r, |i, f| {
                assert_eq!(i, k, "handed out in part order");
                let expect = drags[i].force(&nu_r);
                assert!(same(f, &expect), "part {i} at nu_r {nu_r}: {f} != {expect}");
                k += 1;
            });
            assert_eq!(k, drags.len());
        }
    }

    #[test]
    fn bigger_bodies_take_the_big_buffer_or_go_part_by_part() {
        let parts = fleet();
        for (count, pairs) in [(9, 3), (16, 7), (17, 0)] {
            let drags: Vec<PartDrag> = parts.iter().cycle().take(count).map(PartDrag::new).collect();
            let set = PartDrags::new(drags.clone());
            assert_eq!(set.pairs(), pairs, "{count} parts");
            for nu_r in velocities().iter().step_by(7) {
                let mut k = 0;
                set.for_each_force(nu_r, |i, f| {
                    assert_eq!(i, k);
                    let expect = drags[i].force(nu_r);
                    assert!(same(f, &expect), "{count} parts, part {i} at nu_r {nu_r}: {f} != {expect}");
                    k += 1;
                });
                assert_eq!(k, count);
            }
        }
    }

    #[test]
    fn a_lone_part_and_unpairable_parts_stay_scalar() {
        let parts = fleet();
        let one = PartDrags::new(vec![PartDrag::new(&parts[1])]);
        assert_eq!(one.pairs(), 0);
        let unpairable = PartDrags::new(vec![PartDrag::new(&parts[6]), PartDrag::new(&parts[7])]);
        assert_eq!(unpairable.pairs(), 0);
        // a vehicle and an arm take different paths
        let mixed = PartDrags::new(vec![PartDrag::new(&parts[1]), PartDrag::new(&parts[2])]);
        assert_eq!(mixed.pairs(), 0);
        assert_eq!(mixed.len(), 2);
    }
}
