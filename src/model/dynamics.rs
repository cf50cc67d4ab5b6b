//! The 6-DOF equations of motion of one rigid body (the combined system):
//!
//! `M nu_dot + C(nu) nu + D(nu) nu + g(eta) = tau` (paper eq. 1.2; Fossen 2021, eq. 7.190) with
//! `M = M_RB + M_A`, `C = C_RB + C_A`, `D = D_L + D_Q(|nu|)`.
//!
//! The paper's six scalar equations (eq. 1.1) are the special case of this matrix form with
//! diagonal `M_RB`, `M_A`, `D_L`, `D_Q`, `r_g = 0`, `x_b = y_b = 0`; the test
//! `paper_scalar_equations_match_matrix_form` in `tests/model_validation.rs` evaluates them
//! term by term. Eq. 1.1 as printed writes `N_r` in two places where the yaw added mass
//! `N_rdot` is meant (roll equation `(M_qdot - N_rdot) q r`, yaw inertia `I_z - N_rdot`), drops the
//! factor `|u|` from `X_u|u| |u| u` (it prints `X_u|u| |u|`), and omits `Z_wdot`/`K_pdot` in places;
//! the matrix form is what the code evaluates.
//!
//! Ocean current: with a constant, irrotational current `v_c` (NED, m/s) the hydrodynamic terms
//! act on the relative velocity `nu_r = nu - [R^T v_c; 0]` (Fossen 2021, eq. 10.138):
//! `M_RB nu_dot + C_RB(nu) nu + M_A nu_r_dot + C_A(nu_r) nu_r + D(nu_r) nu_r + g = tau`.

use nalgebra::Cholesky;

use crate::base::mat6::{Mat6Times, Matrix6Kernel, kernel_vec6_pair};
use crate::base::math::{Matrix3, Matrix6, Vector3, Vector6, Vector12, all_finite};
use crate::environment::{FlowSample, Water};
use crate::model::flow_forces::FlowPart;
use crate::model::free_surface::{FreeSurface, Immersion, MAX_PARTS, solve_mass};
use crate::model::hydrodynamics::Hydrodynamics;
use crate::model::hydrostatics::{RestoringTerms, restoring_force};
use crate::model::kinematics::eta_dot;
use crate::model::kinematics::{Attitude, angles_sin_cos, rzyx, rzyx_sc};
use crate::model::part_drag::{DragSink, PartDrag, PartDrags};
use crate::model::rigid_body::{coriolis, coriolis_force, coriolis_force_of};

/// A complete rigid-body model about its origin `O` (body axes).
///
/// [`Self::new`] forms the derived terms once (`M`, `M^-1`, the restoring force's factors): read
/// the public fields, and build a new model (not assign a field) to change one.
#[derive(Debug, Clone)]
pub struct BodyModel {
    /// Total mass, kg.
    pub mass: f64,
    /// Rigid-body mass matrix `M_RB` about `O`.
    pub m_rb: Matrix6,
    /// Hydrodynamic coefficients about `O` (positive sign convention).
    pub hydro: Hydrodynamics,
    /// Weight `W`, N (acts at `r_g`, down in NED).
    pub weight: f64,
    /// Buoyancy `B`, N (acts at `r_b`, up in NED).
    pub buoyancy: f64,
    /// Centre of gravity from `O`, body axes, m.
    pub r_g: Vector3,
    /// Centre of buoyancy from `O`, body axes, m.
    pub r_b: Vector3,
    /// `M`, `M^-1` and aligned copies of `M_RB` and `D_L`, formed once (the model is fixed
    /// during a run), for the products a step takes.
    kernels: KernelMatrices,
    /// `W - B` and `r_g W - r_b B`, formed once (the restoring force's pose-independent factors).
    restoring_terms: RestoringTerms,
    /// How the quadratic drag is evaluated.
    quadratic: QuadraticDrag,
    /// The free surface (buoyancy and immersion of each part), or `None`: deeply submerged.
    free_surface: Option<Box<FreeSurface>>,
    /// The parts as a non-uniform or unsteady flow acts on them ([`crate::model::flow_forces`]):
    /// one lumped part for an explicit body, the composition's parts for a composed one (same
    /// order as [`QuadraticDrag::Parts`] and the free surface's parts).
    flow_parts: Vec<FlowPart>,
}

/// The matrices a [`BodyModel`] multiplies every step, as [`Matrix6Kernel`]s: 16-byte aligned
/// (the dense products take fewer instructions, bit for bit the same), and split where their
/// entries with `i + j` odd are zero (a body symmetric about its x-z plane: half the
/// arithmetic). `M_A`'s two products of a derivative are taken together
/// ([`kernel_vec6_pair`]).
#[derive(Debug, Clone)]
struct KernelMatrices {
    /// `M = M_RB + M_A`.
    m_total: Matrix6Kernel,
    /// `M^-1`.
    m_inv: Matrix6Kernel,
    /// `M_RB` (a copy of [`BodyModel::m_rb`]).
    m_rb: Matrix6Kernel,
    /// `D_L` (a copy of the model's `hydro.linear_damping`).
    linear_damping: Matrix6Kernel,
    /// `M_A` (a copy of the model's `hydro.added_mass`).
    added_mass: Matrix6Kernel,
}

/// How a [`BodyModel`] evaluates its quadratic drag.
#[derive(Debug, Clone, PartialEq)]
pub enum QuadraticDrag {
    /// `D_Q (|nu| .* nu)` with the matrix `hydro.quadratic_damping` about `O` (explicit bodies, the
    /// paper's diagonal reduction of a composed body).
    Matrix,
    /// The sum over parts of each part's drag at its own points with its own velocity
    /// ([`PartDrag`]), a composed body with full couplings; `hydro.quadratic_damping` is then only
    /// its composed approximation for display.
    Parts(PartDrags),
}

/// Why a [`BodyModel`] was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// Mass zero, negative or not finite.
    #[error("total mass must be positive and finite, got {0} kg")]
    NonPositiveMass(f64),
    /// A matrix entry is NaN or infinite.
    #[error("matrix {0} has a non-finite entry")]
    NonFinite(&'static str),
    /// A mass matrix that must be symmetric is not.
    #[error("matrix {name} is not symmetric (largest asymmetry {asym:.3e})")]
    NotSymmetric {
        /// Which matrix.
        name: &'static str,
        /// max |A - A^T| entry.
        asym: f64,
    },
    /// `M = M_RB + M_A` is not positive definite: the body could accelerate with no force.
    #[error(
        "the total mass matrix M = M_RB + M_A is not positive definite (check signs: SNAME added-mass derivatives are negative numbers)"
    )]
    MassNotPositiveDefinite,
    /// `M_RB` is not positive definite (e.g. inertia violating the triangle inequality).
    #[error("the rigid-body mass matrix M_RB is not positive definite")]
    RigidBodyNotPositiveDefinite,
    /// A body must have 1 to [`MAX_PARTS`] flow parts, as many as its drag parts.
    #[error("a body with {0} parts: the flow model takes 1 to {MAX_PARTS} parts, one per drag part")]
    PartCount(usize),
    /// Weight or buoyancy negative or not finite.
    #[error("{name} must be non-negative and finite, got {value} N")]
    BadForce {
        /// `weight` or `buoyancy`.
        name: &'static str,
        /// The value.
        value: f64,
    },
}

impl BodyModel {
    /// Build and check a model. `m_rb` and `hydro.added_mass` must be symmetric, `M_RB` and
    /// `M_RB + M_A` positive definite.
    pub fn new(
        mass: f64,
        m_rb: Matrix6,
        hydro: Hydrodynamics,
        weight: f64,
        buoyancy: f64,
        r_g: Vector3,
        r_b: Vector3,
    ) -> Result<Self, ModelError> {
        if !(mass.is_finite() && mass > 0.0) {
            return Err(ModelError::NonPositiveMass(mass));
        }
        for (name, m) in [
            ("M_RB", &m_rb),
            ("M_A", &hydro.added_mass),
            ("D_L", &hydro.linear_damping),
            ("D_Q", &hydro.quadratic_damping),
        ] {
            if !all_finite(m) {
                return Err(ModelError::NonFinite(name));
            }
        }
        if !(r_g.iter().chain(r_b.iter()).all(|x| x.is_finite())) {
            return Err(ModelError::NonFinite("r_g/r_b"));
        }
        for (name, value) in [("weight", weight), ("buoyancy", buoyancy)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ModelError::BadForce { name, value });
            }
        }
        for (name, m) in [("M_RB", &m_rb), ("M_A", &hydro.added_mass)] {
            let asym = (m - m.transpose()).abs().max();
            let scale = m.abs().max().max(1.0);
            if asym > 1e-9 * scale {
                return Err(ModelError::NotSymmetric { name, asym });
            }
        }
        if Cholesky::new(m_rb).is_none() {
            return Err(ModelError::RigidBodyNotPositiveDefinite);
        }
        let m_rb = crate::base::math::symmetrize(&m_rb);
        let hydro = Hydrodynamics { added_mass: crate::base::math::symmetrize(&hydro.added_mass), ..hydro };
        let m_total = m_rb + hydro.added_mass;
        let chol = Cholesky::new(m_total).ok_or(ModelError::MassNotPositiveDefinite)?;
        let m_inv = chol.inverse();
        Ok(Self {
            mass,
            m_rb,
            hydro,
            weight,
            buoyancy,
            r_g,
            r_b,
            kernels: KernelMatrices {
                m_total: Matrix6Kernel::new(m_total),
                m_inv: Matrix6Kernel::new(m_inv),
                m_rb: Matrix6Kernel::new(m_rb),
                linear_damping: Matrix6Kernel::new(hydro.linear_damping),
                added_mass: Matrix6Kernel::new(hydro.added_mass),
            },
            restoring_terms: RestoringTerms::new(weight, buoyancy, &r_g, &r_b),
            quadratic: QuadraticDrag::Matrix,
            free_surface: None,
            flow_parts: vec![FlowPart::lumped(&hydro, buoyancy, &r_b, weight, mass)],
        })
    }

    /// The same model with its quadratic drag evaluated part by part (see [`QuadraticDrag::Parts`]).
    pub fn with_part_drag(mut self, parts: Vec<PartDrag>) -> Self {
        self.quadratic = QuadraticDrag::Parts(PartDrags::new(parts));
        self
    }

    /// The same model with the flow acting on `parts` one by one (a composed body's parts, in the
    /// order of its drag and free-surface parts). At most [`MAX_PARTS`].
    pub fn with_flow_parts(mut self, parts: Vec<FlowPart>) -> Result<Self, ModelError> {
        if parts.is_empty() || parts.len() > MAX_PARTS {
            return Err(ModelError::PartCount(parts.len()));
        }
        if let QuadraticDrag::Parts(d) = &self.quadratic
            && d.len() != parts.len()
        {
            return Err(ModelError::PartCount(parts.len()));
        }
        self.flow_parts = parts;
        Ok(self)
    }

    /// The parts the flow acts on.
    pub fn flow_parts(&self) -> &[FlowPart] {
        &self.flow_parts
    }

    /// The same model at a free surface ([`crate::model::free_surface`]): buoyancy follows each
    /// part's wet hull, added mass and damping its submerged fraction. Exactly the deep model
    /// while every part is under water.
    pub fn with_free_surface(mut self, fs: FreeSurface) -> Self {
        self.free_surface = Some(Box::new(fs));
        self
    }

    /// The immersion at pose `eta`, if the model has a free surface.
    pub fn immersion(&self, eta: &Vector6) -> Option<Immersion> {
        self.free_surface.as_ref().map(|fs| fs.immersion(eta))
    }

    /// The immersion at `eta` when some part is (partly) out of the water, with its model.
    #[inline]
    fn emerged(&self, eta: &Vector6) -> Option<(&FreeSurface, Immersion)> {
        let fs = self.free_surface.as_deref()?;
        if fs.all_deep(eta) {
            return None;
        }
        let im = fs.immersion(eta);
        if im.all_submerged { None } else { Some((fs, im)) }
    }

    /// Added mass and all passive forces of a partly emerged body (see the free-surface module).
    fn emerged_forces(
        &self,
        fs: &FreeSurface,
        im: &Immersion,
        eta: &Vector6,
        nu: &Vector6,
        current_ned: &Vector3,
    ) -> (Matrix6, Vector6) {
        let (ma, dl, dq) = fs.scaled_hydrodynamics(im);
        let r = rzyx(eta[3], eta[4], eta[5]);
        let (nu_r, omega_x_vc) = relative_velocity(&r, nu, current_ned);
        let quadratic = match &self.quadratic {
            QuadraticDrag::Matrix => dq * nu_r.map(|x| x.abs() * x),
            QuadraticDrag::Parts(parts) => parts
                .iter()
                .zip(&im.fractions[..im.count])
                .fold(Vector6::zeros(), |acc, (p, f)| acc + p.force(&nu_r) * *f),
        };
        let passive = coriolis_force(&self.kernels.m_rb, nu)
            + coriolis_force(&ma, &nu_r)
            + dl * nu_r
            + quadratic
            + im.restoring
            + ma * omega_x_vc;
        (ma, passive)
    }

    /// The mass matrix at pose `eta`: [`Self::mass_matrix`] unless a part is out of the water.
    pub fn mass_matrix_at(&self, eta: &Vector6) -> Matrix6 {
        match self.emerged(eta) {
            None => self.kernels.m_total.dense.0,
            Some((fs, im)) => self.m_rb + fs.scaled_hydrodynamics(&im).0,
        }
    }

    /// How the quadratic drag is evaluated.
    pub fn quadratic_drag(&self) -> &QuadraticDrag {
        &self.quadratic
    }

    /// The damping force `D(nu_r) nu_r = D_L nu_r + quadratic drag` for the velocity relative to
    /// the water `nu_r` (about `O`, body axes). Allocation-free.
    #[inline]
    fn damping_of(&self, nu_r: &Vector6) -> Vector6 {
        self.damping_with(nu_r, |_, _| {})
    }

    /// [`Self::damping_of`] handing each part's drag `(index, PartDrag::force(nu_r))` to `sink`
    /// as it is summed (with [`QuadraticDrag::Parts`]; never with the matrix form).
    #[inline]
    fn damping_with(&self, nu_r: &Vector6, mut sink: impl FnMut(usize, &Vector6)) -> Vector6 {
        let linear = self.kernels.linear_damping.times(nu_r);
        match &self.quadratic {
            QuadraticDrag::Matrix => linear + self.hydro.quadratic_damping * nu_r.map(|x| x.abs() * x),
            QuadraticDrag::Parts(parts) => {
                let mut acc = linear;
                parts.for_each_force(nu_r, |i, f| {
                    sink(i, f);
                    acc += f;
                });
                acc
            }
        }
    }

    /// `M = M_RB + M_A`.
    pub fn mass_matrix(&self) -> &Matrix6 {
        &self.kernels.m_total.dense.0
    }

    /// `M^-1`.
    pub fn mass_matrix_inverse(&self) -> &Matrix6 {
        &self.kernels.m_inv.dense.0
    }

    /// `C_RB(nu)`.
    pub fn c_rb(&self, nu: &Vector6) -> Matrix6 {
        coriolis(&self.m_rb, nu)
    }

    /// `C_A(nu)`.
    pub fn c_a(&self, nu: &Vector6) -> Matrix6 {
        coriolis(&self.hydro.added_mass, nu)
    }

    /// `C(nu) = C_RB(nu) + C_A(nu)`.
    pub fn coriolis(&self, nu: &Vector6) -> Matrix6 {
        coriolis(&self.kernels.m_total.dense.0, nu)
    }

    /// `C(nu) nu`.
    pub fn coriolis_force(&self, nu: &Vector6) -> Vector6 {
        coriolis_force(&self.kernels.m_total, nu)
    }

    /// `D(nu) = D_L + D_Q diag(|nu|)` with the matrix `hydro.quadratic_damping`. For a model with
    /// [`QuadraticDrag::Parts`] this is the composed approximation; [`Self::damping_force`] is
    /// the force the model integrates.
    pub fn damping(&self, nu: &Vector6) -> Matrix6 {
        self.hydro.damping_matrix(nu)
    }

    /// `D(nu) nu`: linear damping plus the quadratic drag as [`QuadraticDrag`] says.
    pub fn damping_force(&self, nu: &Vector6) -> Vector6 {
        self.damping_of(nu)
    }

    /// `g(eta)`.
    pub fn restoring(&self, eta: &Vector6) -> Vector6 {
        restoring_force(self.weight, self.buoyancy, &self.r_g, &self.r_b, eta[3], eta[4])
    }

    /// All forces except inertia, `C(nu) nu + D(nu) nu + g(eta)`, with current `v_c` (NED, m/s).
    #[inline]
    pub fn passive_forces(&self, eta: &Vector6, nu: &Vector6, current_ned: &Vector3) -> Vector6 {
        if let Some((fs, im)) = self.emerged(eta) {
            return self.emerged_forces(fs, &im, eta, nu, current_ned).1;
        }
        let g = self.restoring(eta);
        if current_ned.iter().all(|c| *c == 0.0) {
            return self.coriolis_force(nu) + self.damping_force(nu) + g;
        }
        let r = rzyx(eta[3], eta[4], eta[5]);
        let (nu_r, omega_x_vc) = relative_velocity(&r, nu, current_ned);
        coriolis_force(&self.kernels.m_rb, nu)
            + coriolis_force(&self.hydro.added_mass, &nu_r)
            + self.damping_of(&nu_r)
            + g
            + self.hydro.added_mass * omega_x_vc
    }

    /// `(M(eta), C nu + D nu + g)` as [`Self::mass_matrix_at`] and [`Self::passive_forces`] with
    /// the constant NED current `current_ned`, the pose's sines, cosines and rotation given in
    /// `att` (`Attitude::of(eta)`): bit for bit those two functions, without their trigonometry
    /// when the body is deep (a partly emerged body takes their own path).
    #[inline]
    pub fn mass_and_passive_at(
        &self,
        eta: &Vector6,
        nu: &Vector6,
        current_ned: &Vector3,
        att: &Attitude,
    ) -> (Matrix6, Vector6) {
        if let Some(fs) = self.free_surface.as_deref()
            && !fs.all_deep_sc(eta[2], att.phi, att.theta)
        {
            return (self.mass_matrix_at(eta), self.passive_forces(eta, nu, current_ned));
        }
        (self.kernels.m_total.dense.0, self.deep_passive_at(nu, current_ned, att))
    }

    /// [`Self::nu_dot`] with the pose's attitude terms given (see [`Self::mass_and_passive_at`]).
    #[inline]
    pub fn nu_dot_at(
        &self,
        eta: &Vector6,
        nu: &Vector6,
        tau: &Vector6,
        current_ned: &Vector3,
        att: &Attitude,
    ) -> Vector6 {
        if let Some(fs) = self.free_surface.as_deref()
            && !fs.all_deep_sc(eta[2], att.phi, att.theta)
        {
            return self.nu_dot(eta, nu, tau, current_ned);
        }
        self.kernels.m_inv.times(&(tau - self.deep_passive_at(nu, current_ned, att)))
    }

    /// The passive forces of a body deep under any surface (the expression of
    /// [`Self::passive_forces`], term for term).
    #[inline]
    fn deep_passive_at(&self, nu: &Vector6, current_ned: &Vector3, att: &Attitude) -> Vector6 {
        let rel = || RelativeVelocity::at(att, nu, current_ned);
        self.deep_passive_with(nu, current_ned, att, rel, |nu_r| self.damping_of(nu_r))
    }

    /// [`Self::deep_passive_at`] with the damping `D(nu_r) nu_r` given by `damping` and the
    /// relative velocity by `rel` (called only in a non-zero current).
    #[inline]
    fn deep_passive_with(
        &self,
        nu: &Vector6,
        current_ned: &Vector3,
        att: &Attitude,
        rel: impl FnOnce() -> RelativeVelocity,
        damping: impl Fn(&Vector6) -> Vector6,
    ) -> Vector6 {
        let g = self.restoring_terms.force(att.phi, att.theta);
        if current_ned.iter().all(|c| *c == 0.0) {
            return self.coriolis_force(nu) + damping(nu) + g;
        }
        let RelativeVelocity { nu_r, omega_x_vc } = rel();
        // `M_A nu_r` (its Coriolis term's momentum) and `M_A (omega x v_c)` in one pass over `M_A`
        let (ma_nu_r, ma_omega_x_vc) = kernel_vec6_pair(&self.kernels.added_mass, &nu_r, &omega_x_vc);
        coriolis_force(&self.kernels.m_rb, nu) + coriolis_force_of(&ma_nu_r, &nu_r) + damping(&nu_r) + g + ma_omega_x_vc
    }

    /// `M(eta) nu_dot + C nu + D nu + g` as [`Self::mass_and_passive_at`] gives them, for a body
    /// whose quadratic drag is one part's ([`QuadraticDrag::Parts`] with one [`PartDrag`]) with
    /// that drag at the body's velocity relative to the water given (`drag`, its
    /// `PartDrag::force`, evaluated elsewhere at this state): bit for bit the same, without
    /// evaluating the drag again when the body is deep (otherwise, or for any other drag, the
    /// body's own evaluation is taken and `drag` is not used). `rel` is the body's velocity
    /// relative to the water there, `RelativeVelocity::at(att, nu, current_ned)` (the same for
    /// every part of a body: its callers evaluate it once).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn wrench_with_drag_at(
        &self,
        eta: &Vector6,
        nu: &Vector6,
        nu_dot: &Vector6,
        current_ned: &Vector3,
        att: &Attitude,
        rel: &RelativeVelocity,
        drag: &Vector6,
    ) -> Vector6 {
        let one_part = matches!(&self.quadratic, QuadraticDrag::Parts(p) if p.len() == 1);
        let deep = self.free_surface.as_deref().is_none_or(|fs| fs.all_deep_sc(eta[2], att.phi, att.theta));
        if !(one_part && deep) {
            let (m, passive) = self.mass_and_passive_at(eta, nu, current_ned, att);
            return m * nu_dot + passive;
        }
        let linear = &self.kernels.linear_damping;
        self.kernels.m_total.times(nu_dot)
            + self.deep_passive_with(nu, current_ned, att, || *rel, |nu_r| linear.times(nu_r) + drag)
    }

    /// `nu_dot = M^-1 (tau - C(nu) nu - D(nu) nu - g(eta))`, with an optional constant NED current.
    #[inline]
    pub fn nu_dot(&self, eta: &Vector6, nu: &Vector6, tau: &Vector6, current_ned: &Vector3) -> Vector6 {
        if let Some((fs, im)) = self.emerged(eta) {
            let (ma, passive) = self.emerged_forces(fs, &im, eta, nu, current_ned);
            // M_RB is positive definite and M_A(f) a sum of positive semi-definite parts; a failed
            // factorisation (never seen) gives NaN, which the checked step reports with the state
            return solve_mass(&self.m_rb, &ma, &(tau - passive)).unwrap_or(Vector6::from_element(f64::NAN));
        }
        self.kernels.m_inv.times(&(tau - self.passive_forces(eta, nu, current_ned)))
    }

    /// State derivative `x_dot = [J(eta) nu; nu_dot]` for `x = [eta; nu]`.
    ///
    /// Same result as [`eta_dot`] and [`Self::nu_dot`], with each sine and cosine of the Euler
    /// angles ([`angles_sin_cos`]) computed once per call, also for the free-surface test (this is
    /// the integrator's inner loop, and the navigation filter's model).
    ///
    /// Not inlined: one copy in the binary (inline, two codegen units compiled copies of 978 and
    /// 1435 instructions). The yaw's sine and cosine are taken even when the body is partly
    /// emerged, whose derivative does not use them.
    #[inline(never)]
    pub fn state_derivative(&self, x: &Vector12, tau: &Vector6, current_ned: &Vector3) -> Vector12 {
        let [phi, theta, psi] = angles_sin_cos([x[3], x[4], x[5]]);
        self.state_derivative_sc(x, tau, current_ned, phi, theta, psi, &mut DragSink::none())
    }

    /// [`Self::state_derivative`] with the `(sin, cos)` of roll, pitch and yaw given; the parts'
    /// drags go to `sink` as in [`Self::state_derivative_in_at_with`].
    ///
    /// Not inlined, and with a sink of one type: one copy in the binary for the integrator's
    /// four stages (the first one's drags kept, the others' not). With the first stage's own
    /// copy inlined in the engine, the code a campaign run's step executes was 42 KB, more than
    /// a 32 KB instruction cache holds; the step is faster with the copy shared (README,
    /// "Scale"), although it executes more instructions.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn state_derivative_sc(
        &self,
        x: &Vector12,
        tau: &Vector6,
        current_ned: &Vector3,
        (sph, cph): (f64, f64),
        (sth, cth): (f64, f64),
        (sps, cps): (f64, f64),
        sink: &mut DragSink<'_>,
    ) -> Vector12 {
        let eta = x.fixed_rows::<6>(0).into_owned();
        let nu = x.fixed_rows::<6>(6).into_owned();
        if let Some(fs) = self.free_surface.as_deref()
            && !fs.all_deep_sc(eta[2], (sph, cph), (sth, cth))
            && !fs.immersion(&eta).all_submerged
        {
            let ed = eta_dot(&eta, &nu);
            let nd = self.nu_dot(&eta, &nu, tau, current_ned);
            return Vector12::from_column_slice(&[
                ed[0], ed[1], ed[2], ed[3], ed[4], ed[5], nd[0], nd[1], nd[2], nd[3], nd[4], nd[5],
            ]);
        }
        // eta_dot = [R v; T omega] (Fossen 2021, eqs. 2.18 and 2.41)
        let (u, v, w, p, q, r) = (nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]);
        let xd = cps * cth * u + (-sps * cph + cps * sth * sph) * v + (sps * sph + cps * cph * sth) * w;
        let yd = sps * cth * u + (cps * cph + sph * sth * sps) * v + (-cps * sph + sth * sps * cph) * w;
        let zd = -sth * u + cth * sph * v + cth * cph * w;
        let phid = p + (sph * q + cph * r) * sth / cth;
        let thd = cph * q - sph * r;
        let psid = (sph * q + cph * r) / cth;
        // g(eta) with the same sines and cosines
        let g = self.restoring_terms.force((sph, cph), (sth, cth));
        let passive = if current_ned.iter().all(|c| *c == 0.0) {
            coriolis_force(&self.kernels.m_total, &nu) + self.damping_with(&nu, |i, f| sink.take(i, f)) + g
        } else {
            let r = rzyx_sc((sph, cph), (sth, cth), (sps, cps));
            let (nu_r, omega_x_vc) = relative_velocity(&r, &nu, current_ned);
            let (ma_nu_r, ma_omega_x_vc) = kernel_vec6_pair(&self.kernels.added_mass, &nu_r, &omega_x_vc);
            coriolis_force(&self.kernels.m_rb, &nu)
                + coriolis_force_of(&ma_nu_r, &nu_r)
                + self.damping_with(&nu_r, |i, f| sink.take(i, f))
                + g
                + ma_omega_x_vc
        };
        let nd = self.kernels.m_inv.times(&(tau - passive));
        Vector12::from_column_slice(&[xd, yd, zd, phid, thd, psid, nd[0], nd[1], nd[2], nd[3], nd[4], nd[5]])
    }

    /// The water at each flow part's centre at pose `eta` (body -> NED rotation `r`) and time `t`;
    /// the first `flow_parts.len()` entries are valid.
    #[inline]
    fn sample_parts(&self, r: &Matrix3, eta: &Vector6, water: &impl Water, t: f64) -> [FlowSample; MAX_PARTS] {
        let o = Vector3::new(eta[0], eta[1], eta[2]);
        let n = self.flow_parts.len();
        let mut points = [Vector3::zeros(); MAX_PARTS];
        for (p, fp) in points.iter_mut().zip(&self.flow_parts) {
            *p = o + r * fp.center;
        }
        let mut flows = [FlowSample::default(); MAX_PARTS];
        water.sample_many(&points[..n], t, &mut flows[..n]);
        flows
    }

    /// The passive forces in `water` at time `t` (s) evaluated part by part
    /// ([`crate::model::flow_forces`]), with the immersion under the local wave surface when the
    /// body has a free surface: `(passive, M_A, immersion)`, where `M_A` is `Some` (scaled by each
    /// part's submerged fraction) only when a part is out of the water.
    #[inline]
    fn passive_in_flow(
        &self,
        eta: &Vector6,
        nu: &Vector6,
        water: &impl Water,
        t: f64,
    ) -> (Vector6, Option<Matrix6>, Option<Immersion>) {
        let r = rzyx(eta[3], eta[4], eta[5]);
        let n = self.flow_parts.len();
        let flows = self.sample_parts(&r, eta, water, t);
        let mut fractions = [1.0; MAX_PARTS];
        let mut restoring = None;
        let mut immersion = None;
        if let Some(fs) = self.free_surface.as_deref() {
            let mut elevations = [0.0; MAX_PARTS];
            for (e, f) in elevations.iter_mut().zip(&flows[..n]) {
                *e = f.elevation;
            }
            if !fs.all_deep_in(eta, &elevations[..n]) {
                let im = fs.immersion_in(eta, &elevations[..n]);
                fractions[..n].copy_from_slice(&im.fractions[..n]);
                restoring = Some(im.restoring);
                immersion = Some(im);
            }
        }
        let emerged = fractions[..n].iter().any(|f| *f < 1.0);
        let mut passive = coriolis_force(&self.kernels.m_rb, nu) + restoring.unwrap_or_else(|| self.restoring(eta));
        let mut ma = Matrix6::zeros();
        for (i, (fp, flow)) in self.flow_parts.iter().zip(&flows[..n]).enumerate() {
            let f = fractions[i];
            if f <= 0.0 {
                continue;
            }
            let w = match &self.quadratic {
                QuadraticDrag::Matrix => {
                    fp.wrench(&r, nu, flow, |nu_r| fp.quadratic_damping * nu_r.map(|x| x.abs() * x))
                }
                QuadraticDrag::Parts(parts) => fp.wrench(&r, nu, flow, |nu_r| parts[i].force(nu_r)),
            };
            passive += w * f;
            if emerged {
                ma += fp.added_mass * f;
            }
        }
        (passive, emerged.then_some(ma), immersion)
    }

    /// `nu_dot` in `water` at time `t` (s): [`Self::nu_dot`] with the uniform current when the
    /// water is steady and uniform, else with the flow at each part.
    #[inline]
    pub fn nu_dot_in(&self, eta: &Vector6, nu: &Vector6, tau: &Vector6, water: &impl Water, t: f64) -> Vector6 {
        if let Some(vc) = water.steady_uniform() {
            return self.nu_dot(eta, nu, tau, &vc);
        }
        let (passive, ma, _) = self.passive_in_flow(eta, nu, water, t);
        match ma {
            None => self.kernels.m_inv.times(&(tau - passive)),
            Some(ma) => solve_mass(&self.m_rb, &ma, &(tau - passive)).unwrap_or(Vector6::from_element(f64::NAN)),
        }
    }

    /// All forces except inertia in `water` at time `t` (s) (see [`Self::nu_dot_in`]).
    pub fn passive_forces_in(&self, eta: &Vector6, nu: &Vector6, water: &impl Water, t: f64) -> Vector6 {
        match water.steady_uniform() {
            Some(vc) => self.passive_forces(eta, nu, &vc),
            None => self.passive_in_flow(eta, nu, water, t).0,
        }
    }

    /// The mass matrix and the passive forces in `water` at time `t` in one evaluation of the flow:
    /// `(M(eta), C nu + D nu + g)` with `M` as [`Self::mass_matrix_in`] and the forces as
    /// [`Self::passive_forces_in`].
    pub fn mass_and_passive_in(&self, eta: &Vector6, nu: &Vector6, water: &impl Water, t: f64) -> (Matrix6, Vector6) {
        if let Some(vc) = water.steady_uniform() {
            return (self.mass_matrix_at(eta), self.passive_forces(eta, nu, &vc));
        }
        let (passive, ma, _) = self.passive_in_flow(eta, nu, water, t);
        (ma.map_or(self.kernels.m_total.dense.0, |ma| self.m_rb + ma), passive)
    }

    /// The mass matrix at pose `eta` in `water` at time `t` (the local wave surface decides which
    /// parts are out of the water).
    pub fn mass_matrix_in(&self, eta: &Vector6, water: &impl Water, t: f64) -> Matrix6 {
        if water.steady_uniform().is_some() {
            return self.mass_matrix_at(eta);
        }
        match self.passive_in_flow(eta, &Vector6::zeros(), water, t).1 {
            Some(ma) => self.m_rb + ma,
            None => self.kernels.m_total.dense.0,
        }
    }

    /// The immersion at pose `eta` under the surface of `water` at time `t`, if the model has a free
    /// surface.
    pub fn immersion_in(&self, eta: &Vector6, water: &impl Water, t: f64) -> Option<Immersion> {
        let fs = self.free_surface.as_deref()?;
        if water.steady_uniform().is_some() {
            return Some(fs.immersion(eta));
        }
        let n = self.flow_parts.len();
        let flows = self.sample_parts(&rzyx(eta[3], eta[4], eta[5]), eta, water, t);
        let mut elevations = [0.0; MAX_PARTS];
        for (e, f) in elevations.iter_mut().zip(&flows[..n]) {
            *e = f.elevation;
        }
        Some(fs.immersion_in(eta, &elevations[..n]))
    }

    /// The [`Immersion::clearance`] of [`Self::immersion_in`] alone, bit for bit, with the pose's
    /// attitude `att` (`Attitude::of(eta)`) given: the depth below the local surface of the
    /// highest point of any hull (m, negative: out of the water) and that part's index, if the
    /// model has a free surface. Allocation-free.
    pub fn clearance_in(&self, eta: &Vector6, att: &Attitude, water: &impl Water, t: f64) -> Option<(f64, usize)> {
        let fs = self.free_surface.as_deref()?;
        if water.steady_uniform().is_some() {
            return Some(fs.clearance(eta, &att.rotation));
        }
        let n = self.flow_parts.len();
        let flows = self.sample_parts(&att.rotation, eta, water, t);
        let mut elevations = [0.0; MAX_PARTS];
        for (e, f) in elevations.iter_mut().zip(&flows[..n]) {
            *e = f.elevation;
        }
        Some(fs.clearance_in(eta, &att.rotation, &elevations[..n]))
    }

    /// A lower bound on [`Self::clearance_in`] at pose `eta` with attitude `att` in water whose
    /// surface falls at most `elevation_bound` m below its still level anywhere
    /// ([`FreeSurface::clearance_floor`]), if the model has a free surface.
    pub fn clearance_floor(&self, eta: &Vector6, att: &Attitude, elevation_bound: f64) -> Option<f64> {
        self.free_surface.as_deref().map(|fs| fs.clearance_floor(eta[2], &att.rotation, elevation_bound))
    }

    /// [`Self::state_derivative_in`] at a state whose pose's attitude `att` (`Attitude::of` its
    /// `eta`) is given: bit for bit the same, without its own trigonometry in a steady uniform
    /// current (an unsteady or non-uniform flow takes [`Self::state_derivative_in`]).
    #[inline]
    pub fn state_derivative_in_at(
        &self,
        x: &Vector12,
        tau: &Vector6,
        water: &impl Water,
        t: f64,
        att: &Attitude,
    ) -> Vector12 {
        self.state_derivative_in_at_with(x, tau, water, t, att, &mut DragSink::none())
    }

    /// [`Self::state_derivative_in_at`] handing each part's quadratic drag (its
    /// `PartDrag::force`) at the body's velocity relative to the water to `sink` when it evaluates
    /// them one by one at this state: a body deep under any surface with [`QuadraticDrag::Parts`]
    /// in a steady uniform current. `sink` takes nothing otherwise.
    #[inline]
    pub fn state_derivative_in_at_with(
        &self,
        x: &Vector12,
        tau: &Vector6,
        water: &impl Water,
        t: f64,
        att: &Attitude,
        sink: &mut DragSink<'_>,
    ) -> Vector12 {
        match water.steady_uniform() {
            Some(vc) => self.state_derivative_sc(x, tau, &vc, att.phi, att.theta, att.psi, sink),
            None => self.state_derivative_in(x, tau, water, t),
        }
    }

    /// State derivative in `water` at time `t` (s): [`Self::state_derivative`] for a steady,
    /// uniform current, else `[J(eta) nu; nu_dot_in]`.
    #[inline]
    pub fn state_derivative_in(&self, x: &Vector12, tau: &Vector6, water: &impl Water, t: f64) -> Vector12 {
        if let Some(vc) = water.steady_uniform() {
            return self.state_derivative(x, tau, &vc);
        }
        let eta = x.fixed_rows::<6>(0).into_owned();
        let nu = x.fixed_rows::<6>(6).into_owned();
        let ed = eta_dot(&eta, &nu);
        let nd = self.nu_dot_in(&eta, &nu, tau, water, t);
        Vector12::from_column_slice(&[
            ed[0], ed[1], ed[2], ed[3], ed[4], ed[5], nd[0], nd[1], nd[2], nd[3], nd[4], nd[5],
        ])
    }

    /// Kinetic energy `0.5 nu^T M nu`, J (rigid body plus fluid).
    pub fn kinetic_energy(&self, nu: &Vector6) -> f64 {
        0.5 * nu.dot(&(self.kernels.m_total.dense.0 * nu))
    }
}

/// A body's velocity relative to a constant NED current at one state (m/s, rad/s, body axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelativeVelocity {
    /// `nu_r = nu - [R^T v_c; 0]`.
    pub nu_r: Vector6,
    /// `[omega x R^T v_c; 0]`, m/s^2, the term from `d/dt (R^T v_c)`.
    pub omega_x_vc: Vector6,
}

impl RelativeVelocity {
    /// The relative velocity of a body with velocity `nu` at a pose of attitude `att` in the
    /// current `current_ned` (NED, m/s): bit for bit what the model's passive forces use.
    #[inline]
    pub fn at(att: &Attitude, nu: &Vector6, current_ned: &Vector3) -> Self {
        let (nu_r, omega_x_vc) = relative_velocity(&att.rotation, nu, current_ned);
        Self { nu_r, omega_x_vc }
    }
}

/// `nu_r = nu - [R^T v_c; 0]` and the term `[omega x v_c,body; 0]` from `d/dt (R^T v_c)`, with
/// `r` the body -> NED rotation.
#[inline]
fn relative_velocity(r: &Matrix3, nu: &Vector6, current_ned: &Vector3) -> (Vector6, Vector6) {
    let vc = r.transpose() * current_ned;
    let omega = Vector3::new(nu[3], nu[4], nu[5]);
    let wx = omega.cross(&vc);
    (
        Vector6::new(nu[0] - vc.x, nu[1] - vc.y, nu[2] - vc.z, nu[3], nu[4], nu[5]),
        Vector6::new(wx.x, wx.y, wx.z, 0.0, 0.0, 0.0),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::mat6::{AlignedMatrix6, mat6_vec6_aligned};

    #[test]
    fn the_current_term_keeps_nalgebras_signed_zeros() {
        // `M_A [omega x v_c; 0]` (`omega_x_vc`, last three entries +0) through the SIMD product:
        // signed zeros and non-zero entries in every row, against two velocities with zero sums
        let vals = [0.0, -0.0, 2.5, -1.25e-3];
        let mut m = Matrix6::zeros();
        for k in 0..4usize.pow(6) {
            for (i, x) in m.iter_mut().enumerate() {
                *x = vals[(k / 4usize.pow((i % 6) as u32) + i / 6) % 4];
            }
            for v in [Vector6::new(0.3, -0.0, 0.0, 0.0, 0.0, 0.0), Vector6::new(-0.0, -0.0, -0.0, 0.0, 0.0, 0.0)] {
                let a = crate::base::mat6::mat6_vec6(&m, &v);
                assert_eq!(a.map(f64::to_bits), (m * v).map(f64::to_bits), "{m} {v}");
                let b = mat6_vec6_aligned(&AlignedMatrix6(m), &v);
                assert_eq!(b.map(f64::to_bits), (m * v).map(f64::to_bits), "aligned {m} {v}");
            }
        }
    }

    /// A body shaped like the paper's (two vehicles, one turned 180 deg, on two arms either side of
    /// a sphere, all on the body's x axis, the vehicles' centres of gravity and hydro origins
    /// below it and a surge-pitch coupling of their own) composed with full couplings, and its
    /// parts' own models (as the connection loads take them).
    fn paper_body() -> (BodyModel, Vec<BodyModel>) {
        use crate::model::kinematics::rotation_from_rpy_deg;
        use crate::model::part::{Part, PartKind, Pose};
        use crate::model::shapes::{DragOverrides, Fluid, cuboid, cylinder, sphere};
        let (env, o) = (Fluid { rho: 1025.0, gravity: 9.81 }, DragOverrides::default());
        let posed = |mut p: Part, x: f64, yaw: f64| {
            p.pose = Pose { position: Vector3::new(x, 0.0, 0.0), rotation: rotation_from_rpy_deg([0.0, 0.0, yaw]) };
            p
        };
        let vehicle = |name: &str, x: f64, yaw: f64| {
            let mut v = cuboid(name, PartKind::Vehicle, [1.4, 0.9, 0.8], 180.0, env, o);
            v.cg = Vector3::new(0.02, 0.0, 0.08);
            v.hydro_origin = Vector3::new(0.0, 0.0, -0.15);
            v.drag_stations = vec![(v.hydro_origin, 1.0)];
            for (i, j, x) in [(0, 4, 6.0), (2, 4, -3.0)] {
                v.hydro.added_mass[(i, j)] = x;
                v.hydro.added_mass[(j, i)] = x;
                v.hydro.linear_damping[(i, j)] = 2.0 * x;
            }
            posed(v, x, yaw)
        };
        let parts = vec![
            vehicle("V1", 1.52, 180.0),
            vehicle("V2", -1.52, 0.0),
            posed(cylinder("arm1", PartKind::Manipulator, 0.05, 0.8, 6.0, env, o), 0.55, 0.0),
            posed(cylinder("arm2", PartKind::Manipulator, 0.05, 0.8, 6.0, env, o), -0.55, 0.0),
            posed(sphere("payload", PartKind::Payload, 0.3, 120.0, 0.4, env, o), 0.0, 0.0),
        ];
        let own: Vec<BodyModel> =
            parts.iter().map(|p| crate::model::connection::PartDynamics::from_part(p, false).unwrap().model).collect();
        (crate::model::composition::compose(parts, crate::model::composition::Coupling::Full).unwrap().model, own)
    }

    /// `model` with every kernel dense (the products nalgebra's, bit for bit).
    fn dense(mut model: BodyModel) -> BodyModel {
        let k = &mut model.kernels;
        for m in [&mut k.m_total, &mut k.m_inv, &mut k.m_rb, &mut k.linear_damping, &mut k.added_mass] {
            *m = Matrix6Kernel::dense_only(m.dense.0);
        }
        model
    }

    #[test]
    fn the_paper_body_takes_split_products_and_the_dense_models_derivative() {
        let (body, parts) = paper_body();
        let k = &body.kernels;
        assert!([&k.m_total, &k.m_inv, &k.m_rb, &k.linear_damping, &k.added_mass].iter().all(|m| m.is_split()));
        // every part's own model too (the connection loads' products)
        for p in &parts {
            assert!(p.kernels.m_total.is_split() && p.kernels.m_rb.is_split() && p.kernels.added_mass.is_split());
        }
        let reference = dense(body.clone());
        assert!(!reference.kernels.m_inv.is_split());
        // generic states (every velocity non-zero), thrusts and currents: bit for bit
        let mut rng = crate::base::test_lcg::Lcg::new(0x9E37_79B9_7F4A_7C15_u64);
        let mut draw = move |scale: f64| (rng.unit() - 0.5) * scale;
        for round in 0..2_000 {
            let x = Vector12::from_fn(|i, _| draw(if i < 6 { 2.0 } else { 1.0 }));
            let tau = Vector6::from_fn(|_, _| draw(400.0));
            let current = if round % 4 == 0 { Vector3::zeros() } else { Vector3::new(draw(0.6), draw(0.6), draw(0.2)) };
            let (a, b) = (body.state_derivative(&x, &tau, &current), reference.state_derivative(&x, &tau, &current));
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "round {round}: x {x}, tau {tau}, current {current}");
            // a part's wrench with its drag given, as the connection loads take it
            let (eta, nu) = (x.fixed_rows::<6>(0).into_owned(), x.fixed_rows::<6>(6).into_owned());
            let nu_dot = Vector6::from_fn(|_, _| draw(0.5));
            let att = Attitude::of(&eta);
            let rel = RelativeVelocity::at(&att, &nu, &current);
            let drag = Vector6::from_fn(|_, _| draw(50.0));
            for p in &parts {
                let q = dense(p.clone());
                let (wa, wb) = (
                    p.wrench_with_drag_at(&eta, &nu, &nu_dot, &current, &att, &rel, &drag),
                    q.wrench_with_drag_at(&eta, &nu, &nu_dot, &current, &att, &rel, &drag),
                );
                assert_eq!(wa.map(f64::to_bits), wb.map(f64::to_bits), "round {round}: a part's wrench");
            }
        }
    }
}
