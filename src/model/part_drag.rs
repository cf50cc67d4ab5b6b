//! Quadratic drag of one part, evaluated with the part's own velocity at its own points and
//! carried to `O`: what a composed body's plant and its connection loads both use, so they agree
//! by construction.
//!
//! A part's quadratic damping `Q` (positive sign, own axes) is given at its hydrodynamic origin
//! `r` (frame `O`). With `nu_r` the body velocity relative to the water about `O`, the part's own
//! velocity there is `nu_p = diag(R^T, R^T) H(r) nu_r` (`H` the rigid transport,
//! [`crate::base::math::transport`]). Its drag wrench at `r` in its own axes is
//!
//! - translational drag over its **stations** `s` (own axes, from `r`) with weights `w_s`:
//!   `F_s = w_s Q_tt (|v_s| .* v_s)` with the station velocity `v_s = v_p + omega_p x s`, moment
//!   `s x F_s`; a straight slender part (stations evenly along its own x axis, the cylinders of
//!   [`crate::model::shapes`]) is integrated **exactly** as a continuous strip (closed form of
//!   `integral |a + b s| (a + b s) ds`), the limit of its stations;
//! - rotational drag `Q_rr (|omega_p| .* omega_p)` (the part's own coefficients, e.g. a vehicle's
//!   `K_p|p|`), and the cross blocks `Q_tr`, `Q_rt` of a general own-axes `Q` at `r`;
//!
//! and the wrench about `O` in `O` axes is `H(r)^T diag(R, R) [F; M]`. Unlike a composed `D_Q`
//! matrix at `O`, this keeps each part's drag at its own place (the lever from `O`) and every
//! coupling its own velocity produces.

use crate::base::math::{Matrix3, Vector3, Vector6};
use crate::model::part::Part;

mod pairs;
mod sink;
pub use pairs::PartDrags;
pub use sink::DragSink;

/// Below this `|b| L / |a|` a strip's velocity counts as uniform along its length and its
/// integral is taken by the first-order Taylor form (the closed form would cancel digits); the
/// Taylor error is of order `(|b| L / |a|)^2`, i.e. 1e-8 relative.
const STRIP_UNIFORM: f64 = 1e-4;

/// A straight strip along the part's own x axis, from `s0` to `s1` (m, from the hydro origin),
/// with the constants its integrals use, computed once.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Strip {
    s0: f64,
    s1: f64,
    /// The strip's offset from the hydro origin across its axis (own y, z), m; `None` when it is
    /// exactly zero (a strip on the axis: the built-in cylinders), whose terms are then skipped.
    offset: Option<Vector3>,
    /// `s1 - s0`, m.
    len: f64,
    /// `s1^2 - s0^2`, m^2, and `s1^3 - s0^3`, m^3 (the Taylor form's moments).
    d2: f64,
    d3: f64,
    /// `weight / len`, 1/m, with `weight` the share of the part's translational drag the strip
    /// carries (the sum of its stations' weights).
    per_len: f64,
}

impl Strip {
    fn new(s0: f64, s1: f64, offset: Vector3, weight: f64) -> Self {
        Self {
            s0,
            s1,
            offset: (offset != Vector3::zeros()).then_some(offset),
            len: s1 - s0,
            d2: s1 * s1 - s0 * s0,
            d3: s1 * s1 * s1 - s0 * s0 * s0,
            per_len: weight / (s1 - s0),
        }
    }

    /// `(integral |a + b s| (a + b s) ds, integral s |a + b s| (a + b s) ds)` over the strip.
    #[inline]
    fn integrals(&self, a: f64, b: f64) -> (f64, f64) {
        let (s0, s1, len) = (self.s0, self.s1, self.len);
        if b.abs() * len <= STRIP_UNIFORM * a.abs() {
            // |x| x ~ |a| a + 2 |a| b s
            let (d2, d3) = (self.d2, self.d3);
            let i0 = a.abs() * a * len + a.abs() * b * d2;
            let i1 = a.abs() * a * d2 / 2.0 + 2.0 * a.abs() * b * d3 / 3.0;
            return (i0, i1);
        }
        // antiderivatives in x = a + b s: G' = |x| x, H' = x^2 |x|
        let g = |x: f64| x * x * x.abs() / 3.0;
        // (`* 0.25` is `/ 4.0` bit for bit: a power of two scales exactly, and both round the
        // same real number)
        let h = |x: f64| x * x * x * x.abs() * 0.25;
        let (x0, x1) = (a + b * s0, a + b * s1);
        let i0 = (g(x1) - g(x0)) / b;
        let i1 = ((h(x1) - h(x0)) - a * (g(x1) - g(x0))) / (b * b);
        (i0, i1)
    }

    /// [`Self::integrals`] for a velocity uniform along the strip (`b = 0`: the axial component,
    /// which a rotation does not change along the own x axis), the Taylor form with its `b`
    /// terms dropped: they are exact zeros, and the result only differs from the full form in
    /// the sign of a zero, which the drag sums absorb (they start from `+0`).
    #[inline]
    fn uniform_integrals(&self, a: f64) -> (f64, f64) {
        (a.abs() * a * self.len, a.abs() * a * self.d2 / 2.0)
    }
}

/// The drag stations of a part, as the evaluation uses them.
#[derive(Debug, Clone, PartialEq)]
enum Stations {
    /// One station at the hydro origin with weight `w` (a vehicle, a sphere): no moment.
    Origin(f64),
    /// Discrete points `(s, w)`, own axes from the hydro origin.
    Points(Vec<(Vector3, f64)>),
    /// A continuous strip along the own x axis.
    Strip(Strip),
}

/// A 3x3 coefficient block of `Q`, as the evaluation applies it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Block {
    /// All zero: skipped.
    Zero,
    /// Diagonal: applied per axis (every built-in shape).
    Diagonal(Vector3),
    /// General.
    Full(Matrix3),
}

impl Block {
    fn of(m: &Matrix3) -> Self {
        if m.iter().all(|x| *x == 0.0) {
            Self::Zero
        } else if (0..3).all(|i| (0..3).all(|j| i == j || m[(i, j)] == 0.0)) {
            Self::Diagonal(m.diagonal())
        } else {
            Self::Full(*m)
        }
    }

    /// `Q x`; `None` for a zero block. A diagonal block gives `Q x` up to the sign of zero
    /// entries (its products with the zero off-diagonal entries are dropped).
    #[inline]
    fn apply(&self, x: &Vector3) -> Option<Vector3> {
        match self {
            Self::Zero => None,
            Self::Diagonal(d) => Some(d.component_mul(x)),
            Self::Full(m) => Some(m * x),
        }
    }
}

/// One part's quadratic drag, ready to evaluate (no allocation per call).
#[derive(Debug, Clone, PartialEq)]
pub struct PartDrag {
    /// Part -> `O` rotation `R`.
    rotation: Matrix3,
    /// `R^T`, `O` -> part.
    rotation_t: Matrix3,
    /// Whether `R` is diagonal (every off-diagonal entry zero: a part along the body's axes, or
    /// turned about one of them by 180 deg, as every part of the paper's fleet): the rotations
    /// then take the three diagonal products only ([`Self::rotate`]).
    diagonal: bool,
    /// The hydro origin `r` in `O`, m.
    origin: Vector3,
    /// Translational block `Q_tt` (own axes). Never [`Block::Zero`] in use: a zero block is kept
    /// as `Diagonal(0)`, so the stations' sums are formed as before.
    q_tt: Block,
    /// Rotational block `Q_rr` (zero for spheres and cylinders).
    q_rr: Block,
    /// Cross blocks `Q_tr` (force from rotation) and `Q_rt` (moment from translation), when
    /// either is non-zero (never for the built-in shapes).
    cross: Option<(Matrix3, Matrix3)>,
    stations: Stations,
}

/// `|x| x` elementwise.
#[inline]
fn abs_sq(v: &Vector3) -> Vector3 {
    Vector3::new(v.x.abs() * v.x, v.y.abs() * v.y, v.z.abs() * v.z)
}

/// `(integral |a + b s| (a + b s) ds, integral s |a + b s| (a + b s) ds)` over `[s0, s1]`.
#[cfg(test)]
fn strip_integrals(a: f64, b: f64, s0: f64, s1: f64) -> (f64, f64) {
    Strip::new(s0, s1, Vector3::zeros(), 1.0).integrals(a, b)
}

impl PartDrag {
    /// The drag of `part` at its pose in `O`.
    pub fn new(part: &Part) -> Self {
        let r = part.pose.transform_point(&part.hydro_origin);
        let q = &part.hydro.quadratic_damping;
        let block = |i: usize, j: usize| q.fixed_view::<3, 3>(i, j).into_owned();
        let rel: Vec<(Vector3, f64)> = part.drag_stations.iter().map(|(s, w)| (s - part.hydro_origin, *w)).collect();
        let nonzero = |m: &Matrix3| m.iter().any(|x| *x != 0.0);
        let q_tt = match Block::of(&block(0, 0)) {
            Block::Zero => Block::Diagonal(Vector3::zeros()),
            b => b,
        };
        let stations = match rel.as_slice() {
            [(s, w)] if *s == Vector3::zeros() => Stations::Origin(*w),
            _ => strip_of(&rel).map_or(Stations::Points(rel), Stations::Strip),
        };
        let rotation = part.pose.rotation;
        Self {
            rotation,
            rotation_t: rotation.transpose(),
            diagonal: (0..3).all(|i| (0..3).all(|j| i == j || rotation[(i, j)] == 0.0)),
            origin: r,
            q_tt,
            q_rr: Block::of(&block(3, 3)),
            cross: (nonzero(&block(0, 3)) || nonzero(&block(3, 0))).then(|| (block(0, 3), block(3, 0))),
            stations,
        }
    }

    /// `Q_tt x`.
    #[inline]
    fn apply_tt(&self, x: &Vector3) -> Vector3 {
        self.q_tt.apply(x).unwrap_or_else(Vector3::zeros)
    }

    /// The drag wrench `D_Q(nu) nu` of the part (positive sign: the force the fluid exerts is its
    /// negative), about `O` in `O` axes, for the body velocity relative to the water `nu_r`
    /// (about `O`, body axes). Allocation-free.
    ///
    /// The force and moment sums start from `+0`, so a term that is zero of either sign adds
    /// nothing: the terms of exactly zero coefficients (off-diagonal entries, a strip's zero
    /// offset, the unit axis's zero components) are skipped without changing a bit of the result.
    #[inline]
    pub fn force(&self, nu_r: &Vector6) -> Vector6 {
        // the part's velocity at its hydro origin, own axes: R^T (v + omega x r), R^T omega
        let (vo, wo) = (Vector3::new(nu_r[0], nu_r[1], nu_r[2]), Vector3::new(nu_r[3], nu_r[4], nu_r[5]));
        let rt = &self.rotation_t;
        let v = self.rotate(rt, &(vo + wo.cross(&self.origin)));
        let w = self.rotate(rt, &wo);
        let (mut f, mut m) = (Vector3::zeros(), Vector3::zeros());
        if let Some(mr) = self.q_rr.apply(&abs_sq(&w)) {
            m += mr;
        }
        if let Some((q_tr, q_rt)) = &self.cross {
            f += q_tr * abs_sq(&w);
            m += q_rt * abs_sq(&v);
        }
        match &self.stations {
            Stations::Origin(weight) => f += self.apply_tt(&abs_sq(&v)) * *weight,
            Stations::Points(points) => {
                for (s, weight) in points {
                    let vs = if *s == Vector3::zeros() { v } else { v + w.cross(s) };
                    let fs = self.apply_tt(&abs_sq(&vs)) * *weight;
                    f += fs;
                    if *s != Vector3::zeros() {
                        m += s.cross(&fs);
                    }
                }
            }
            Stations::Strip(st) => {
                // velocity along the strip: v + omega x (o + s e_x) = (v + omega x o) + s (0, w_z, -w_y)
                let v0 = match &st.offset {
                    Some(o) => v + w.cross(o),
                    None => v,
                };
                let (x0, x1) = st.uniform_integrals(v0.x);
                let (y0, y1) = st.integrals(v0.y, w.z);
                let (z0, z1) = st.integrals(v0.z, -w.y);
                let p = st.per_len;
                let i0 = Vector3::new(x0 * p, y0 * p, z0 * p);
                let i1 = Vector3::new(x1 * p, y1 * p, z1 * p);
                // force q_tt i0; moment of the force density at (o + s e_x)
                let fs = self.apply_tt(&i0);
                let fs1 = self.apply_tt(&i1); // first moment along s
                f += fs;
                // e_x x fs1 = (0, -fs1_z, fs1_y)
                let ex_fs1 = Vector3::new(0.0, -fs1.z, fs1.y);
                match &st.offset {
                    Some(o) => m += o.cross(&fs) + ex_fs1,
                    None => m += ex_fs1,
                }
            }
        }
        // back to O: F_O = R F, M_O = R M + r x F_O
        let fo = self.rotate(&self.rotation, &f);
        let mo = self.rotate(&self.rotation, &m) + self.origin.cross(&fo);
        Vector6::new(fo.x, fo.y, fo.z, mo.x, mo.y, mo.z)
    }

    /// `r x` for `r` the part's rotation or its transpose: nalgebra's product, or for a diagonal
    /// rotation the diagonal products alone. Each row of nalgebra's product adds the off-diagonal
    /// entries' `0 x_j` to `r_ii x_i`, which changes nothing unless `r_ii x_i` is zero (then the
    /// zero's sign can differ) or an `x_j` is not finite (then nalgebra's row is NaN, this one
    /// whatever `r_ii x_i` gives), as for the split products of
    /// [`crate::base::mat6::Matrix6Kernel`].
    #[inline]
    fn rotate(&self, r: &Matrix3, x: &Vector3) -> Vector3 {
        if self.diagonal { Vector3::new(r[(0, 0)] * x.x, r[(1, 1)] * x.y, r[(2, 2)] * x.z) } else { r * x }
    }
}

/// A strip when the stations are evenly spaced along a line parallel to the own x axis with equal
/// weights (the midpoint rule of that strip), else `None`.
fn strip_of(stations: &[(Vector3, f64)]) -> Option<Strip> {
    let n = stations.len();
    if n < 2 {
        return None;
    }
    let (first, w0) = stations[0];
    let dx = stations[1].0.x - first.x;
    let tol = 1e-9 * (dx.abs() * n as f64).max(1e-12);
    if dx.abs() <= tol {
        return None;
    }
    for (k, (s, w)) in stations.iter().enumerate() {
        let expect = first.x + k as f64 * dx;
        if (s.x - expect).abs() > tol || (s.y - first.y).abs() > tol || (s.z - first.z).abs() > tol {
            return None;
        }
        if (w - w0).abs() > 1e-12 * w0.abs().max(1e-300) {
            return None;
        }
    }
    let (lo, hi) = if dx > 0.0 {
        (first.x - 0.5 * dx, first.x + (n as f64 - 0.5) * dx)
    } else {
        (first.x + (n as f64 - 0.5) * dx, first.x - 0.5 * dx)
    };
    Some(Strip::new(lo, hi, Vector3::new(0.0, first.y, first.z), w0 * n as f64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::part::{PartKind, Pose};
    use crate::model::shapes::{DragOverrides, Fluid, cylinder, sphere};

    const ENV: Fluid = Fluid { rho: 1025.0, gravity: 9.81 };

    /// Midpoint sum of the strip law, as an independent numerical reference.
    fn strip_by_points(a: f64, b: f64, s0: f64, s1: f64, n: usize) -> (f64, f64) {
        let ds = (s1 - s0) / n as f64;
        (0..n).fold((0.0, 0.0), |(i0, i1), k| {
            let s = s0 + (k as f64 + 0.5) * ds;
            let x = a + b * s;
            (i0 + x.abs() * x * ds, i1 + s * x.abs() * x * ds)
        })
    }

    #[test]
    fn a_diagonal_rotation_is_nalgebras_product_but_for_the_sign_of_a_zero() {
        let turned = |rpy: [f64; 3]| {
            let mut p = sphere("s", PartKind::Payload, 0.2, 30.0, 0.2, ENV, DragOverrides::default());
            p.pose = Pose {
                position: Vector3::new(0.5, 0.0, 0.0),
                rotation: crate::model::kinematics::rotation_from_rpy_deg(rpy),
            };
            PartDrag::new(&p)
        };
        assert!(!turned([0.0, 0.0, 90.0]).diagonal && !turned([0.0, 1.0, 0.0]).diagonal);
        let values = [0.0, -0.0, 1.5, -2.25e-3, 7.0e8];
        let mut zeros = 0;
        for rpy in [[0.0, 0.0, 0.0], [0.0, 0.0, 180.0], [180.0, 0.0, 0.0], [0.0, 180.0, 0.0]] {
            let d = turned(rpy);
            assert!(d.diagonal, "{rpy:?}");
            for k in 0..values.len().pow(3) {
                let x = Vector3::new(values[k % 5], values[k / 5 % 5], values[k / 25]);
                for r in [&d.rotation, &d.rotation_t] {
                    let (got, want) = (d.rotate(r, &x), r * x);
                    for i in 0..3 {
                        if want[i] == 0.0 {
                            assert_eq!(got[i], 0.0);
                            zeros += 1;
                        } else {
                            assert_eq!(got[i].to_bits(), want[i].to_bits(), "{rpy:?} {x}");
                        }
                    }
                }
            }
        }
        assert!(zeros > 0);
    }

    #[test]
    fn strip_integrals_match_fine_sums_including_a_sign_change() {
        for (a, b) in [(0.3, 0.0), (0.3, 1e-9), (0.2, 1.5), (-0.1, 0.8), (0.0, -2.0), (1.0, 1e-5)] {
            let (i0, i1) = strip_integrals(a, b, -0.25, 0.35);
            let (r0, r1) = strip_by_points(a, b, -0.25, 0.35, 200_000);
            assert!((i0 - r0).abs() < 1e-9 * (1.0 + r0.abs()), "a {a} b {b}: {i0} vs {r0}");
            assert!((i1 - r1).abs() < 1e-9 * (1.0 + r1.abs()), "a {a} b {b}: {i1} vs {r1}");
        }
    }

    #[test]
    fn a_sphere_at_a_lever_feels_its_drag_there() {
        // a sphere 2 m ahead of O on the x axis, body rotating in yaw at r: its velocity is
        // v = r x 2 sideways; drag Q v|v| sideways, and the yaw moment about O is 2 Q v|v|
        let mut s = sphere("s", PartKind::Payload, 0.3, 100.0, 0.4, ENV, DragOverrides::default());
        s.pose = Pose { position: Vector3::new(2.0, 0.0, 0.0), rotation: Matrix3::identity() };
        let q = s.hydro.quadratic_damping[(1, 1)];
        let d = PartDrag::new(&s);
        let r = 0.4;
        let f = d.force(&Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, r));
        let v = 2.0 * r;
        assert!((f[1] - q * v * v).abs() < 1e-12 * q, "{f}");
        assert!((f[5] - 2.0 * q * v * v).abs() < 1e-12 * q, "{f}");
        // pure surge: drag along x only, no moment (the sphere is on the x axis)
        let f = d.force(&Vector6::new(0.5, 0.0, 0.0, 0.0, 0.0, 0.0));
        assert!((f[0] - q * 0.25).abs() < 1e-12 * q && f.fixed_rows::<5>(1).norm() < 1e-12 * q, "{f}");
    }

    #[test]
    fn a_turned_part_keeps_its_own_drag_law() {
        // a cylinder turned 90 deg about z: its own x (axial, low drag) is O's y
        let mut c = cylinder("c", PartKind::Manipulator, 0.05, 0.5, 4.0, ENV, DragOverrides::default());
        c.pose = Pose {
            position: Vector3::zeros(),
            rotation: crate::model::kinematics::rotation_from_rpy_deg([0.0, 0.0, 90.0]),
        };
        let (qa, qc) = (c.hydro.quadratic_damping[(0, 0)], c.hydro.quadratic_damping[(1, 1)]);
        let d = PartDrag::new(&c);
        let fy = d.force(&Vector6::new(0.0, 0.3, 0.0, 0.0, 0.0, 0.0));
        assert!((fy[1] - qa * 0.09).abs() < 1e-12 && fy[0].abs() < 1e-12, "axial along O's y: {fy}");
        let fx = d.force(&Vector6::new(0.3, 0.0, 0.0, 0.0, 0.0, 0.0));
        assert!((fx[0] - qc * 0.09).abs() < 1e-12, "cross-flow along O's x: {fx}");
    }

    #[test]
    fn a_slender_arm_in_pure_rotation_gives_q_l4_over_32() {
        // an arm of length L centred on the rotation axis, yaw rate r: lateral velocity s r;
        // moment integral_{-L/2}^{L/2} (Q/L) s |s r| s r ds = Q r|r| L^3 / 32 (closed form)
        let c = cylinder("c", PartKind::Manipulator, 0.05, 0.5, 4.0, ENV, DragOverrides::default());
        let q = c.hydro.quadratic_damping[(1, 1)];
        let d = PartDrag::new(&c);
        assert!(matches!(d.stations, Stations::Strip(_)), "32 even stations become a strip");
        let r = -0.7;
        let m = d.force(&Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, r));
        let expect = q * r * r.abs() * 0.5f64.powi(3) / 32.0;
        assert!((m[5] - expect).abs() < 1e-12 * expect.abs(), "{} vs {expect}", m[5]);
        assert!(m[1].abs() < 1e-12, "no net side force in a pure spin: {m}");
    }
}
