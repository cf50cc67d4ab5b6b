//! The combined body from its parts, about frame `O` (the payload centre): the paper's "all
//! parameters transformed about the centre of body O", in general form.
//!
//! Rules (parameter research, sec. 4.5):
//! - **Rigid body.** `m = sum m_i`; CG the mass-weighted mean; inertia about `O` by the parallel-axis
//!   theorem with each part's rotation, `I_O = sum R_i I_i R_i^T + m_i (|p_i|^2 I - p_i p_i^T)`;
//!   `M_RB` the full 6x6 form of [`rigid_body_mass`] about `O`.
//! - **Added mass and linear damping** are carried rigidly: rotated into `O` axes,
//!   `M' = diag(R,R) M diag(R,R)^T`, then moved from the part's hydrodynamic origin `r` to `O`
//!   with `M_O = H(r)^T M' H(r)`. This is exact for each part on its own (it is how a part's
//!   velocity `H(r) nu` and force `H(r)^T f` transform); hydrodynamic interaction between parts
//!   (shielding, gap flow) is neglected.
//! - **Quadratic damping.** With [`Coupling::Full`] the model evaluates it part by part, each with
//!   its own velocity at its own points ([`crate::model::part_drag`]): that is what the plant
//!   integrates and what the connection loads use. The matrix `D_Q` about `O` below is its
//!   composed approximation, shown by `hauv body` and used by the diagonal (paper) model:
//!   each part's matrix is rotated into
//!   `O` axes by [`rotate_quadratic_damping`] (exact for motion along each axis of `O`) and summed; in addition its translational quadratic drag `Q_jj`, spread over the
//!   part's drag stations `s` with weights `w_s`, adds `Q_jj w_s |(e_k x r_s)_j|^3` to the
//!   rotational term `k` (a drag `Q v|v|` at lever `d` under rotation `omega` gives the moment
//!   `Q d^3 omega|omega|`). Translation-rotation cross terms of quadratic drag are not formed.
//! - **Hydrostatics.** `W`, `B` summed; CG weight-weighted, CB buoyancy-weighted.
//!
//! [`Coupling::Diagonal`] keeps only the diagonals of `M_A`, `D_L`, `D_Q` (the paper's "only the
//! diagonal hydrodynamic parameters are considered"); `M_RB` is always kept exact.

use crate::base::math::{Matrix3, Matrix6, Vector3, Vector6, rotation6, symmetrize, transport};
use crate::model::dynamics::{BodyModel, ModelError};
use crate::model::flow_forces::FlowPart;
use crate::model::hydrodynamics::Hydrodynamics;
use crate::model::part::Part;
use crate::model::part_drag::PartDrag;
use crate::model::rigid_body::rigid_body_mass;

/// Keep the full 6x6 hydrodynamic couplings, or reduce to the diagonals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Coupling {
    /// All couplings that the rigid transport produces.
    #[default]
    Full,
    /// Diagonal `M_A`, `D_L`, `D_Q` only (the paper's model).
    Diagonal,
}

/// Mass properties of a set of parts about `O`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Total mass, kg.
    pub mass: f64,
    /// Centre of gravity in `O`, m.
    pub cg: Vector3,
    /// Inertia tensor about the CG, `O` axes, kg m^2.
    pub inertia_cg: Matrix3,
    /// Inertia tensor about `O`, kg m^2.
    pub inertia_o: Matrix3,
}

/// Parallel-axis term `m (|p|^2 I - p p^T)`.
fn parallel_axis(m: f64, p: &Vector3) -> Matrix3 {
    (Matrix3::identity() * p.norm_squared() - p * p.transpose()) * m
}

/// Total mass, CG and inertia of `parts` about `O` (parallel-axis theorem with rotations).
pub fn mass_properties(parts: &[Part]) -> MassProperties {
    let mass: f64 = parts.iter().map(|p| p.mass).sum();
    let mut first = Vector3::zeros();
    let mut inertia_o = Matrix3::zeros();
    for p in parts {
        let pos = p.pose.transform_point(&p.cg);
        first += pos * p.mass;
        let r = p.pose.rotation;
        inertia_o += r * p.inertia_cg * r.transpose() + parallel_axis(p.mass, &pos);
    }
    let cg = if mass > 0.0 { first / mass } else { Vector3::zeros() };
    let inertia_cg = inertia_o - parallel_axis(mass, &cg);
    MassProperties { mass, cg, inertia_cg, inertia_o }
}

/// Quadratic damping `Q` of a part (own axes) expressed in `O` axes.
///
/// A drag `F_k = -Q_kk |v_k| v_k` in the part's axes is not covariant under rotation, so
/// `R Q R^T` is wrong unless the rotation only permutes axes. For motion along `O` axis `j`
/// (`v_own = R^T e_j v`) the exact force is `F_i = -sum_k R_ik R_jk |R_jk| Q_kk |v| v`, so
/// `Q_O[i][j] = sum_k R_ik R_jk |R_jk| Q_kk`, block by block (translation, rotation): exact for
/// motion along each axis of `O`, and equal to `R Q R^T` for rotations by multiples of 90 deg.
/// Off-diagonal own-axis entries (none for the built-in shapes) are rotated as `R Q R^T`.
pub fn rotate_quadratic_damping(q: &Matrix6, rot: &Matrix3) -> Matrix6 {
    let mut diag_free = *q;
    for i in 0..6 {
        diag_free[(i, i)] = 0.0;
    }
    let r6 = rotation6(rot);
    let mut out = r6 * diag_free * r6.transpose();
    for b in 0..2 {
        let o = 3 * b;
        for i in 0..3 {
            for j in 0..3 {
                let v: f64 = (0..3).map(|k| rot[(i, k)] * rot[(j, k)] * rot[(j, k)].abs() * q[(o + k, o + k)]).sum();
                out[(o + i, o + j)] += v;
            }
        }
    }
    out
}

/// A part's hydrodynamics carried to `O` (see the module doc for the rules).
pub fn part_hydrodynamics_at_o(part: &Part) -> Hydrodynamics {
    let r6 = rotation6(&part.pose.rotation);
    let r = part.pose.transform_point(&part.hydro_origin);
    let h = transport(&r);
    let rigid = |m: &Matrix6| h.transpose() * (r6 * m * r6.transpose()) * h;
    let mut q = rotate_quadratic_damping(&part.hydro.quadratic_damping, &part.pose.rotation);
    // Translational quadratic drag in O axes, per translation axis j (diagonal of the rotated Q).
    let qt = Vector3::new(q[(0, 0)], q[(1, 1)], q[(2, 2)]);
    for (station, w) in &part.drag_stations {
        let rs = part.pose.transform_point(station);
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = 1.0;
            let lever = e.cross(&rs);
            let add: f64 = (0..3).map(|j| qt[j] * w * lever[j].abs().powi(3)).sum();
            q[(3 + k, 3 + k)] += add;
        }
    }
    Hydrodynamics {
        added_mass: symmetrize(&rigid(&part.hydro.added_mass)),
        linear_damping: rigid(&part.hydro.linear_damping),
        quadratic_damping: q,
    }
}

/// The combined body: its model about `O`, with what went into it.
#[derive(Debug, Clone)]
pub struct ComposedBody {
    /// The parts, each with its pose in `O`.
    pub parts: Vec<Part>,
    /// Mass properties about `O`.
    pub mass_properties: MassProperties,
    /// Which couplings were kept.
    pub coupling: Coupling,
    /// The model used by the simulation.
    pub model: BodyModel,
    /// Each part's hydrodynamics carried to `O` ([`part_hydrodynamics_at_o`], not reduced for
    /// [`Coupling::Diagonal`]), in `parts`' order: computed once by [`compose`] for the sums, the
    /// free surface and the connection loads (a `parts` changed afterwards needs a new
    /// composition, as `model` does).
    pub parts_at_o: Vec<Hydrodynamics>,
}

fn diagonal_only(m: &Matrix6) -> Matrix6 {
    Matrix6::from_diagonal(&m.diagonal())
}

/// Compose `parts` into one rigid body about `O`.
pub fn compose(parts: Vec<Part>, coupling: Coupling) -> Result<ComposedBody, ModelError> {
    for p in &parts {
        if !(p.mass.is_finite() && p.mass > 0.0) {
            return Err(ModelError::NonPositiveMass(p.mass));
        }
    }
    let mp = mass_properties(&parts);
    let m_rb = rigid_body_mass(mp.mass, &mp.cg, &mp.inertia_cg);
    let mut hydro = Hydrodynamics::zero();
    let (mut w, mut b) = (0.0, 0.0);
    let (mut wg, mut bb) = (Vector3::zeros(), Vector3::zeros());
    // each part's hydrodynamics at `O`, carried once for the sums and the flow parts
    let at_o: Vec<Hydrodynamics> = parts.iter().map(part_hydrodynamics_at_o).collect();
    for (p, h) in parts.iter().zip(&at_o) {
        hydro.added_mass += h.added_mass;
        hydro.linear_damping += h.linear_damping;
        hydro.quadratic_damping += h.quadratic_damping;
        w += p.weight;
        b += p.buoyancy;
        wg += p.pose.transform_point(&p.cg) * p.weight;
        bb += p.pose.transform_point(&p.cb) * p.buoyancy;
    }
    if coupling == Coupling::Diagonal {
        hydro.added_mass = diagonal_only(&hydro.added_mass);
        hydro.linear_damping = diagonal_only(&hydro.linear_damping);
        hydro.quadratic_damping = diagonal_only(&hydro.quadratic_damping);
    }
    let r_g = if w > 0.0 { wg / w } else { mp.cg };
    let r_b = if b > 0.0 { bb / b } else { Vector3::zeros() };
    let mut model = BodyModel::new(mp.mass, m_rb, hydro, w, b, r_g, r_b)?;
    if coupling == Coupling::Full {
        // the plant's drag: every part at its own place with its own velocity
        model = model.with_part_drag(parts.iter().map(PartDrag::new).collect());
    }
    // a non-uniform or unsteady flow acts on each part at its own place
    let model = model.with_flow_parts(
        parts.iter().zip(&at_o).map(|(p, h)| FlowPart::of_part(p, &reduced(*h, coupling))).collect(),
    )?;
    Ok(ComposedBody { parts, mass_properties: mp, coupling, model, parts_at_o: at_o })
}

/// The free-surface model of a composed body's parts (their hydrodynamics carried to `O`, reduced
/// to the diagonals for [`Coupling::Diagonal`]). Errors name a part without a hull.
pub fn free_surface_of(parts: &[Part], coupling: Coupling) -> Result<crate::model::free_surface::FreeSurface, String> {
    let hydro: Vec<Hydrodynamics> = parts.iter().map(|p| part_hydro(p, coupling)).collect();
    crate::model::free_surface::FreeSurface::new(parts, &hydro)
}

/// [`free_surface_of`] with each part's hydrodynamics at `O` given (`at_o[i]` =
/// [`part_hydrodynamics_at_o`]`(&parts[i])`, e.g. [`ComposedBody::parts_at_o`]).
pub fn free_surface_at(
    parts: &[Part],
    at_o: &[Hydrodynamics],
    coupling: Coupling,
) -> Result<crate::model::free_surface::FreeSurface, String> {
    if at_o.len() != parts.len() {
        return Err(format!("{} parts and {} hydrodynamics at O", parts.len(), at_o.len()));
    }
    let hydro: Vec<Hydrodynamics> = at_o.iter().map(|h| reduced(*h, coupling)).collect();
    crate::model::free_surface::FreeSurface::new(parts, &hydro)
}

/// A part's hydrodynamics carried to `O`, reduced to the diagonals for [`Coupling::Diagonal`]
/// (the share of the composed body's matrices that the part contributes).
fn part_hydro(p: &Part, coupling: Coupling) -> Hydrodynamics {
    reduced(part_hydrodynamics_at_o(p), coupling)
}

/// A part's hydrodynamics at `O`, `h`, reduced to the diagonals for [`Coupling::Diagonal`].
fn reduced(h: Hydrodynamics, coupling: Coupling) -> Hydrodynamics {
    match coupling {
        Coupling::Full => h,
        Coupling::Diagonal => Hydrodynamics {
            added_mass: diagonal_only(&h.added_mass),
            linear_damping: diagonal_only(&h.linear_damping),
            quadratic_damping: diagonal_only(&h.quadratic_damping),
        },
    }
}

/// Move a 6x6 matrix given about `O` to a new reference point `r` (in `O` axes): the matrix that,
/// acting on velocities about `r`, gives the same forces carried to `r`. Inverse is `-r`.
pub fn move_reference_point(m: &Matrix6, r: &Vector3) -> Matrix6 {
    let h = transport(&(-r));
    h.transpose() * m * h
}

/// The velocity of a rigid point at `r` (body axes) from the body velocity `nu` about `O`.
pub fn point_velocity(nu: &Vector6, r: &Vector3) -> Vector6 {
    transport(r) * nu
}
