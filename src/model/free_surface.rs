//! Hydrostatics and immersion at a free surface: each part's buoyancy follows the submerged
//! part of its hull ([`crate::model::submerged`]), and its added mass and damping are scaled by
//! its submerged fraction.
//!
//! For part `i` at body pose `eta` the hull's submerged volume fraction is `f_i` and the centroid
//! of its wet part `c_i`. Its buoyancy `f_i B_i` acts up at `c_i + (cb_i - hull centre)` (the
//! offset between the part's centre of buoyancy and its hull's centroid is kept, so a fully
//! submerged part has exactly its own `B_i` at its own CB); its weight `W_i` acts down at its CG.
//! Their sum, moved to `O` in body axes, is the restoring force; `g(eta)` is its negative
//! (Fossen's sign, on the left-hand side of the equations of motion).
//!
//! **Documented approximation.** The added mass and the linear and quadratic damping of a partly
//! emerged part are its deep-water values times `f_i` (no free-surface radiation, no wave making,
//! no change of the added mass near the surface, no `dM/dt` term). When every part is fully
//! submerged the model is exactly the deep-water one.

use nalgebra::Cholesky;

use crate::base::math::{Matrix3, Matrix6, Vector3, Vector6};
use crate::model::kinematics::{angle_sin_cos, rzyx};
use crate::model::part::Part;
use crate::model::submerged::{Hull, SurfacePlane, submerged, top_depth, top_depth_level};

/// Most parts a body with a free surface may have (their fractions live on the stack).
pub const MAX_PARTS: usize = 64;

/// One part as the free surface sees it.
#[derive(Debug, Clone, PartialEq)]
struct PartImmersion {
    name_index: usize,
    hull: Hull,
    /// The hull centre in `O` and its bounding radius: the quick "fully under water" test.
    hull_center_o: Vector3,
    hull_radius: f64,
    /// part -> `O` rotation and the part origin in `O`
    rotation: Matrix3,
    position: Vector3,
    weight: f64,
    buoyancy: f64,
    /// CG in `O`, m.
    cg: Vector3,
    /// CB minus the hull centre, part axes, m.
    cb_offset: Vector3,
    /// The part's added mass and linear damping about `O` (as composed).
    added_mass: Matrix6,
    linear_damping: Matrix6,
    /// Its quadratic drag matrix about `O` (used when the body's drag is the matrix form).
    quadratic_damping: Matrix6,
}

/// The box in body axes (`O`, m) that holds every part's hull: each hull's own box about its
/// centre (a sphere's radius; a box's and a cylinder's half extents along the body axes, the
/// cylinder's radius taken as its clipping polygon's, which is larger), `(low, high)` corners.
fn hull_box(parts: &[PartImmersion]) -> ([f64; 3], [f64; 3]) {
    use crate::model::submerged::{CYLINDER_POLYGON_SCALE, HullShape};
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in parts {
        let r = &p.rotation;
        for i in 0..3 {
            let half = match *p.hull.shape() {
                HullShape::Sphere { radius } => radius,
                HullShape::Box { dims } => 0.5 * (0..3).map(|j| r[(i, j)].abs() * dims[j]).sum::<f64>(),
                HullShape::Cylinder { radius, length } => {
                    let axial = r[(i, 0)];
                    0.5 * length * axial.abs() + radius * CYLINDER_POLYGON_SCALE * (1.0 - axial * axial).max(0.0).sqrt()
                }
            };
            lo[i] = lo[i].min(p.hull_center_o[i] - half);
            hi[i] = hi[i].max(p.hull_center_o[i] + half);
        }
    }
    (lo, hi)
}

/// The immersion of every part at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Immersion {
    /// Submerged fraction of each part's hull (0..=1), in part order; `count` are valid.
    pub fractions: [f64; MAX_PARTS],
    /// Number of parts.
    pub count: usize,
    /// `true` when every part is fully under water (the deep-water model then holds exactly).
    pub all_submerged: bool,
    /// Restoring force `g(eta)` (body axes about `O`, Fossen's sign).
    pub restoring: Vector6,
    /// Depth of the highest point of any hull below the surface, m (negative: out of the water),
    /// and the index of that part.
    pub clearance: (f64, usize),
}

/// The parts of a composed body with their hulls, and the still-water surface `z = 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeSurface {
    parts: Vec<PartImmersion>,
    surface: SurfacePlane,
    /// The box in body axes (`O`, m) that holds every hull, `(low, high)` corners, for
    /// [`Self::clearance_floor`].
    hull_box: ([f64; 3], [f64; 3]),
    /// The largest `|position| + |hull centre|` (1-norms, m) of a part: the scale of the terms a
    /// clearance is summed from, for [`Self::clearance_floor`]'s margin.
    lever: f64,
    /// The depth of `O` (m, NED) below which every hull's bounding sphere is under the calm
    /// surface at any attitude: the largest `|hull centre| + hull radius` of a part, plus 1e-9 of
    /// it (far more than the round-off of [`Self::all_deep_sc`]'s sums), for its shortcut.
    deep_at_any_attitude: f64,
}

impl FreeSurface {
    /// The free-surface model of `parts` whose hydrodynamics about `O` are `hydro_at_o` (per part,
    /// as the composition carried them). Errors name a part without a hull, or too many parts.
    pub fn new(parts: &[Part], hydro_at_o: &[crate::model::hydrodynamics::Hydrodynamics]) -> Result<Self, String> {
        if parts.len() > MAX_PARTS {
            return Err(format!("{} parts; the free surface handles at most {MAX_PARTS}", parts.len()));
        }
        let mut out = Vec::with_capacity(parts.len());
        for (i, (p, h)) in parts.iter().zip(hydro_at_o).enumerate() {
            let hull = p.hull.ok_or_else(|| {
                format!("part `{}` has no hull: give its vehicle model a `hull` (or set free_surface = false)", p.name)
            })?;
            out.push(PartImmersion {
                name_index: i,
                hull_center_o: p.pose.transform_point(hull.center()),
                hull_radius: hull.shape().bounding_radius(),
                cb_offset: p.cb - hull.center(),
                hull,
                rotation: p.pose.rotation,
                position: p.pose.position,
                weight: p.weight,
                buoyancy: p.buoyancy,
                cg: p.pose.transform_point(&p.cg),
                added_mass: h.added_mass,
                linear_damping: h.linear_damping,
                quadratic_damping: h.quadratic_damping,
            });
        }
        let hull_box = hull_box(&out);
        let lever = out
            .iter()
            .map(|p| p.position.iter().chain(p.hull.center().iter()).map(|x| x.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        // (a NaN reach makes the bound NaN, which no depth exceeds: the sums then decide)
        let reach = out
            .iter()
            .map(|p| p.hull_center_o.norm() + p.hull_radius)
            .fold(0.0, |a: f64, r| if a.is_nan() || r.is_nan() { f64::NAN } else { a.max(r) });
        let deep_at_any_attitude = reach * (1.0 + 1e-9);
        Ok(Self { parts: out, surface: SurfacePlane::calm(), hull_box, lever, deep_at_any_attitude })
    }

    /// A lower bound, at a pose with `O` at depth `z` (m, NED) and body -> NED rotation `r`, on
    /// [`Self::clearance`] and on [`Self::clearance_in`] with no part's local surface more than
    /// `elevation_bound` m below the still one (every elevation at least `-elevation_bound`: a
    /// trough brings the surface down to the hulls, a crest takes it away;
    /// `Environment::elevation_bound` bounds the elevation both ways): the highest point of the
    /// box that holds every hull, less `elevation_bound` and a margin of 1e-9 of the magnitudes
    /// the clearance is formed from (depth, box, part positions and hull centres; far more than
    /// the round-off of either clearance). A few flops: a step can skip the clearance when this
    /// already lies deeper than a recorder asks (`Recorder::clearance_need`).
    pub fn clearance_floor(&self, z: f64, r: &Matrix3, elevation_bound: f64) -> f64 {
        let (lo, hi) = &self.hull_box;
        let (mut top, mut scale) = (z - elevation_bound, 1.0 + z.abs() + elevation_bound.abs() + self.lever);
        for i in 0..3 {
            // the depth of a body point p is z + r_2 . p: its least over the box, axis by axis
            let (a, b) = (r[(2, i)] * lo[i], r[(2, i)] * hi[i]);
            top += a.min(b);
            scale += lo[i].abs().max(hi[i].abs());
        }
        top - 1e-9 * scale
    }

    /// Number of parts.
    pub fn len(&self) -> usize {
        self.parts.len()
    }

    /// `true` without parts.
    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }

    /// `true` when every hull's bounding sphere is under the calm surface at pose `eta` (then the
    /// deep-water model holds exactly); a few flops per part, no trigonometry beyond the pose's.
    pub fn all_deep(&self, eta: &Vector6) -> bool {
        self.all_deep_sc(eta[2], angle_sin_cos(eta[3]), angle_sin_cos(eta[4]))
    }

    /// [`Self::all_deep`] at depth `z` (m, NED, of `O`) with the sine and cosine of roll `phi`
    /// and of pitch `theta` given.
    ///
    /// Below the depth where every bounding sphere is under the surface at any attitude the
    /// answer is `true` without the per-part sums: the same answer they give there, since
    /// `row . c >= -|row| |c|`, the sines and cosines given are checked to make `|row|` at most
    /// `1 + 1e-12` (true sines and cosines do; NaN, infinite ones and the meaningless values of
    /// angles beyond about 1e15 rad do not, and take the sums), and the margin covers the rest.
    #[inline]
    pub fn all_deep_sc(&self, z: f64, phi: (f64, f64), theta: (f64, f64)) -> bool {
        let ((sph, cph), (sth, cth)) = (phi, theta);
        // third row of R(phi, theta, psi): the depth of a body-frame point is eta_z + row . p
        let row = Vector3::new(-sth, cth * sph, cth * cph);
        if z > self.deep_at_any_attitude && sth * sth + cth * cth * (sph * sph + cph * cph) <= 1.0 + 1e-12 {
            return true;
        }
        self.parts.iter().all(|p| z + row.dot(&p.hull_center_o) > p.hull_radius)
    }

    /// `true` when every hull's bounding sphere is under its local surface `z = -elevations[i]`
    /// (m, positive up; one per part, in part order) at pose `eta`.
    pub fn all_deep_in(&self, eta: &Vector6, elevations: &[f64]) -> bool {
        let (sph, cph) = angle_sin_cos(eta[3]);
        let (sth, cth) = angle_sin_cos(eta[4]);
        let row = Vector3::new(-sth, cth * sph, cth * cph);
        self.parts.iter().zip(elevations).all(|(p, z)| eta[2] + row.dot(&p.hull_center_o) + z > p.hull_radius)
    }

    /// Immersion of every part at pose `eta` (NED position of `O`, zyx Euler angles) under the
    /// calm surface `z = 0`. Allocation-free.
    pub fn immersion(&self, eta: &Vector6) -> Immersion {
        self.immersion_under(eta, |_| self.surface)
    }

    /// Immersion of every part at pose `eta` with part `i` under a level surface at elevation
    /// `elevations[i]` (m, positive up: the plane `z = -elevations[i]`), the local water level of a
    /// wave at the part (the wave's slope across one part is neglected). Allocation-free.
    pub fn immersion_in(&self, eta: &Vector6, elevations: &[f64]) -> Immersion {
        self.immersion_under(eta, |k| SurfacePlane::level(elevations[k]))
    }

    /// The [`Immersion::clearance`] of [`Self::immersion`] alone, bit for bit, at pose `eta` whose
    /// body -> NED rotation `rotation` (`rzyx` of its angles) is given: the depth of the highest
    /// point of any hull below the calm surface (m, negative: out of the water) and that part's
    /// index, from each hull's placement without its submerged volume. Allocation-free.
    #[inline]
    pub fn clearance(&self, eta: &Vector6, rotation: &Matrix3) -> (f64, usize) {
        self.clearance_under(eta, rotation, |_| self.surface)
    }

    /// [`Self::clearance`] with part `i` under the level surface at elevation `elevations[i]` (m,
    /// positive up), as [`Self::immersion_in`] places it.
    #[inline]
    pub fn clearance_in(&self, eta: &Vector6, rotation: &Matrix3, elevations: &[f64]) -> (f64, usize) {
        self.clearance_under(eta, rotation, |k| SurfacePlane::level(elevations[k]))
    }

    /// The clearance loop of [`Self::immersion_under`], the same placement of every hull.
    #[inline]
    fn clearance_under(&self, eta: &Vector6, r: &Matrix3, surface: impl Fn(usize) -> SurfacePlane) -> (f64, usize) {
        let o = Vector3::new(eta[0], eta[1], eta[2]);
        let mut clearance = (f64::INFINITY, 0);
        // under a level surface only the third rows of the placement enter the top depth
        let finite = eta.iter().all(|x| x.is_finite());
        let dot2 = |a: &Vector3| r[(2, 0)] * a.x + r[(2, 1)] * a.y + r[(2, 2)] * a.z;
        for (k, p) in self.parts.iter().enumerate() {
            let plane = surface(k);
            let level = finite.then(|| {
                let pr = &p.rotation;
                let r2 = Vector3::new(
                    dot2(&pr.column(0).into_owned()),
                    dot2(&pr.column(1).into_owned()),
                    dot2(&pr.column(2).into_owned()),
                );
                top_depth_level(&p.hull, &r2, o.z + dot2(&p.position), &plane)
            });
            let top = level.flatten().unwrap_or_else(|| {
                let rot = r * p.rotation;
                let pos = o + r * p.position;
                top_depth(&p.hull, &rot, &pos, &plane)
            });
            if top < clearance.0 {
                clearance = (top, p.name_index);
            }
        }
        clearance
    }

    #[inline]
    fn immersion_under(&self, eta: &Vector6, surface: impl Fn(usize) -> SurfacePlane) -> Immersion {
        let r = rzyx(eta[3], eta[4], eta[5]);
        let o = Vector3::new(eta[0], eta[1], eta[2]);
        let mut fractions = [0.0; MAX_PARTS];
        let mut all = true;
        let mut force = Vector3::zeros();
        let mut moment = Vector3::zeros();
        let mut clearance = (f64::INFINITY, 0);
        let down = Vector3::new(0.0, 0.0, 1.0);
        for (k, p) in self.parts.iter().enumerate() {
            let rot = r * p.rotation;
            let pos = o + r * p.position;
            let s = submerged(&p.hull, &rot, &pos, &surface(k));
            fractions[k] = s.fraction;
            all &= s.fraction >= 1.0;
            if s.top_depth < clearance.0 {
                clearance = (s.top_depth, p.name_index);
            }
            // forces in NED, points relative to O in NED
            let w = down * p.weight;
            let b = -down * (p.buoyancy * s.fraction);
            let cg = r * p.cg;
            let cb = (s.centroid - o) + rot * p.cb_offset;
            force += w + b;
            moment += cg.cross(&w) + cb.cross(&b);
        }
        // to body axes; g is minus the restoring force
        let (fb, mb) = (r.transpose() * force, r.transpose() * moment);
        Immersion {
            fractions,
            count: self.parts.len(),
            all_submerged: all,
            restoring: -Vector6::new(fb.x, fb.y, fb.z, mb.x, mb.y, mb.z),
            clearance,
        }
    }

    /// The added mass and linear damping about `O` with each part's share scaled by its submerged
    /// fraction: `(M_A(f), D_L(f))`.
    pub fn scaled_hydrodynamics(&self, im: &Immersion) -> (Matrix6, Matrix6, Matrix6) {
        let mut ma = Matrix6::zeros();
        let mut dl = Matrix6::zeros();
        let mut dq = Matrix6::zeros();
        for (p, f) in self.parts.iter().zip(&im.fractions[..im.count]) {
            ma += p.added_mass * *f;
            dl += p.linear_damping * *f;
            dq += p.quadratic_damping * *f;
        }
        (ma, dl, dq)
    }
}

/// `M^-1 rhs` for the mass matrix `m_rb + m_a`, or `None` when it is not positive definite.
pub fn solve_mass(m_rb: &Matrix6, m_a: &Matrix6, rhs: &Vector6) -> Option<Vector6> {
    Cholesky::new(m_rb + m_a).map(|c| c.solve(rhs))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::kinematics::{rotation_from_rpy_deg, rzyx};
    use crate::model::part::{PartKind, Pose};
    use crate::model::shapes::{DragOverrides, Fluid, cuboid, cylinder, sphere};

    const ENV: Fluid = Fluid { rho: 1025.0, gravity: 9.81 };

    /// `part` placed at `position` (m, from `O`) turned by `rpy` (deg, zyx).
    fn placed(mut part: Part, position: [f64; 3], rpy: [f64; 3]) -> Part {
        part.pose = Pose { position: Vector3::from(position), rotation: rotation_from_rpy_deg(rpy) };
        part
    }

    /// A sphere payload of radius 0.3 m and a cylinder arm of 0.8 m by 0.05 m, at the levers and
    /// turns given.
    fn sphere_and_arm(sphere_at: [f64; 3], arm_at: [f64; 3], arm_rpy: [f64; 3]) -> [Part; 2] {
        let s = sphere("s", PartKind::Payload, 0.3, 100.0, 0.4, ENV, DragOverrides::default());
        let c = cylinder("c", PartKind::Manipulator, 0.05, 0.8, 4.0, ENV, DragOverrides::default());
        [placed(s, sphere_at, [0.0; 3]), placed(c, arm_at, arm_rpy)]
    }

    #[test]
    fn the_clearance_floor_is_below_every_clearance_and_close_to_it_when_level() {
        // a sphere, a tilted cylinder and a box whose hull sits off its part's origin, each at a
        // lever from O; poses from 4 m deep to through the surface, any attitude short of the
        // Euler singularity, with and without waves
        let [s, c] = sphere_and_arm([0.5, -0.2, 0.1], [-0.4, 0.3, -0.6], [10.0, 35.0, 70.0]);
        let b = cuboid("b", PartKind::Vehicle, [1.2, 0.6, 0.4], 60.0, ENV, DragOverrides::default());
        let mut b = placed(b, [0.1, 1.5, -0.2], [-5.0, 15.0, 120.0]);
        b.hull = Some(Hull::new(*b.hull.unwrap().shape(), Vector3::new(0.2, -0.1, 0.05)).unwrap());
        let parts = [s, c, b];
        let hydro: Vec<_> = parts.iter().map(|p| p.hydro).collect();
        let fs = FreeSurface::new(&parts, &hydro).unwrap();
        let mut rng = crate::base::test_lcg::Lcg::new(0x2545_F491_4F6C_DD1D_u64);
        let mut unit = || rng.unit();
        for k in 0..20_000 {
            let level = k % 10 == 0;
            let z = -2.0 + 6.0 * unit();
            let (phi, theta) = if level { (0.0, 0.0) } else { (6.0 * unit() - 3.0, 2.8 * unit() - 1.4) };
            let eta = Vector6::new(3.0 * unit(), -2.0 * unit(), z, phi, theta, 6.0 * unit() - 3.0);
            let r = rzyx(eta[3], eta[4], eta[5]);
            let (top, _) = fs.clearance(&eta, &r);
            let floor = fs.clearance_floor(z, &r, 0.0);
            assert!(floor <= top, "calm, eta {eta}: floor {floor} above the clearance {top}");
            if level {
                // upright, the box's top is a hull's top (the cylinder's polygon radius aside)
                assert!(top - floor < 1e-3, "level, eta {eta}: floor {floor} far below {top}");
            }
            let bound = 0.8;
            let elevations = [bound * (2.0 * unit() - 1.0), bound * (2.0 * unit() - 1.0), bound];
            let (top, _) = fs.clearance_in(&eta, &r, &elevations);
            let floor = fs.clearance_floor(z, &r, bound);
            assert!(floor <= top, "waves, eta {eta}: floor {floor} above the clearance {top}");
        }
    }

    #[test]
    fn the_deep_shortcut_gives_the_per_part_answer() {
        // the three hulls of the clearance test, at levers; depths around the shortcut's bound
        let [s, c] = sphere_and_arm([0.5, -0.2, 0.1], [-0.4, 0.3, -0.6], [10.0, 35.0, 70.0]);
        let b = cuboid("b", PartKind::Vehicle, [1.2, 0.6, 0.4], 60.0, ENV, DragOverrides::default());
        let b = placed(b, [0.1, 1.5, -0.2], [-5.0, 15.0, 120.0]);
        let parts = [s, c, b];
        let hydro: Vec<_> = parts.iter().map(|p| p.hydro).collect();
        let fs = FreeSurface::new(&parts, &hydro).unwrap();
        let bound = fs.deep_at_any_attitude;
        let reach = fs.parts.iter().map(|p| p.hull_center_o.norm() + p.hull_radius).fold(0.0, f64::max);
        assert!(bound > reach && bound - reach < 1e-8 * reach, "bound {bound} m for a reach of {reach} m");
        let by_parts = |z: f64, (sph, cph): (f64, f64), (sth, cth): (f64, f64)| {
            let row = Vector3::new(-sth, cth * sph, cth * cph);
            fs.parts.iter().all(|p| z + row.dot(&p.hull_center_o) > p.hull_radius)
        };
        let mut rng = crate::base::test_lcg::Lcg::new(0x9E37_79B9_7F4A_7C15_u64);
        let mut unit = || rng.unit();
        let (mut shortcut, mut shallow_false) = (0, 0);
        for k in 0..50_000 {
            // from 1.5 m above the bound to 0.5 m below it, and the bound's neighbours exactly
            let z = match k % 50 {
                0 => bound,
                1 => f64::from_bits(bound.to_bits() + 1),
                _ => bound + 2.0 * (unit() - 0.75),
            };
            let (phi, theta) =
                (std::f64::consts::TAU * unit() - std::f64::consts::PI, std::f64::consts::PI * unit() - 1.5);
            let (sp, st) = (angle_sin_cos(phi), angle_sin_cos(theta));
            let (fast, slow) = (fs.all_deep_sc(z, sp, st), by_parts(z, sp, st));
            assert_eq!(fast, slow, "z {z} m (bound {bound}), phi {phi}, theta {theta}");
            shortcut += usize::from(z > bound);
            shallow_false += usize::from(!slow);
        }
        assert!(
            shortcut > 10_000 && shallow_false > 100,
            "{shortcut} poses took the shortcut, {shallow_false} were not deep"
        );
        // a NaN angle takes the sums (not deep) at any depth
        let nan = angle_sin_cos(f64::NAN);
        assert!(!fs.all_deep_sc(bound + 10.0, nan, (0.0, 1.0)) && !fs.all_deep_sc(bound + 10.0, (0.0, 1.0), nan));
        // far beyond any attitude a run reaches, angles whose reduction fails give finite
        // "sines" far off the unit circle (about 1e40 at 1e20 rad): they take the sums too
        for (phi, theta) in [(1e20, 0.0), (0.0, 1e20), (-3e17, 2e16), (1e300, 1e300)] {
            let (sp, st) = (angle_sin_cos(phi), angle_sin_cos(theta));
            for z in [bound + 1.0, bound * 10.0] {
                assert_eq!(fs.all_deep_sc(z, sp, st), by_parts(z, sp, st), "phi {phi}, theta {theta}: {sp:?} {st:?}");
            }
        }
        // sines and cosines off the unit circle, given directly
        for (sp, st) in [((3.0, 4.0), (0.0, 1.0)), ((0.6, 0.8), (-2.0, 0.5)), ((1e40, -1e40), (1.0, 0.0))] {
            assert_eq!(fs.all_deep_sc(bound + 1.0, sp, st), by_parts(bound + 1.0, sp, st), "{sp:?} {st:?}");
        }
        // a part whose hull centre is NaN makes the bound NaN: the sums decide (not deep)
        let mut nan_parts = parts.to_vec();
        nan_parts[1].pose.position.x = f64::NAN;
        let odd = FreeSurface::new(&nan_parts, &hydro).unwrap();
        assert!(odd.deep_at_any_attitude.is_nan());
        assert!(!odd.all_deep_sc(bound + 10.0, (0.0, 1.0), (0.0, 1.0)));
    }

    #[test]
    fn clearance_alone_is_bit_for_bit_the_immersions() {
        let parts = sphere_and_arm([0.5, -0.2, 0.1], [-0.4, 0.3, -0.1], [10.0, 20.0, 90.0]);
        let hydro: Vec<_> = parts.iter().map(|p| p.hydro).collect();
        let fs = FreeSurface::new(&parts, &hydro).unwrap();
        for (k, z) in [-0.5, -0.05, 0.0, 0.2, 0.35, 3.0].into_iter().enumerate() {
            let a = 0.3 * k as f64;
            let eta = Vector6::new(1.0, -2.0, z, 0.2 - a, 0.1 + 0.5 * a, 2.0 * a);
            let r = rzyx(eta[3], eta[4], eta[5]);
            let (top, i) = fs.clearance(&eta, &r);
            let (top_im, i_im) = fs.immersion(&eta).clearance;
            assert_eq!((top.to_bits(), i), (top_im.to_bits(), i_im), "calm, eta {eta}");
            let elevations = [0.1 * a, -0.2];
            let (top, i) = fs.clearance_in(&eta, &r, &elevations);
            let (top_im, i_im) = fs.immersion_in(&eta, &elevations).clearance;
            assert_eq!((top.to_bits(), i), (top_im.to_bits(), i_im), "waves, eta {eta}");
        }
    }
}
