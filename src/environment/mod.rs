//! The water around the body: currents and waves, evaluated at any point and time.
//!
//! Conventions: NED earth frame, `z` down with `z = 0` the still-water surface, SI units. A
//! direction "toward which" a current flows or waves travel is measured from north, clockwise
//! (toward east), in radians inside the code (`_deg` keys in files). The surface elevation
//! `zeta` is positive **up** (a crest), so the water surface lies at `z = -zeta`.
//!
//! Everything here is a pure function of position and time, fixed at construction (random
//! phases and Gauss-Markov paths come from their seeds), so the plant, the free-surface
//! hydrostatics, the controller's estimate and the outputs all see the same water.

pub mod current;
pub mod dispersion;
pub mod fast_math;
pub mod spectrum;
pub mod waves;

use crate::base::math::Vector3;

/// The flow at one point and time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlowSample {
    /// Water velocity, NED, m/s (current plus wave particle velocity).
    pub velocity: Vector3,
    /// Local water acceleration `d u / d t` at the fixed point, NED, m/s^2.
    pub acceleration: Vector3,
    /// Surface elevation above the point's horizontal position, m, positive up.
    pub elevation: f64,
}

/// What the equations of motion ask of the water: the flow at a set of points at one time.
///
/// Implemented by the full environment and by [`SteadyCurrent`]; the model is written against
/// this trait so that its forces are a pure function of the state, the time and the water.
pub trait Water {
    /// The flow at each of `points` (NED, m) at time `t` (s), into `out` (same length).
    /// Allocation-free.
    fn sample_many(&self, points: &[Vector3], t: f64, out: &mut [FlowSample]);

    /// `Some(v)` when the water moves with the same velocity `v` (NED, m/s) everywhere and at all
    /// times, with a calm surface: the equations of motion then take their uniform-current form
    /// (Fossen 2021, eq. 10.138) and skip sampling the flow part by part.
    fn steady_uniform(&self) -> Option<Vector3>;
}

/// A constant, uniform current (NED, m/s) under a calm surface.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SteadyCurrent(pub Vector3);

impl Water for SteadyCurrent {
    #[inline]
    fn sample_many(&self, points: &[Vector3], _t: f64, out: &mut [FlowSample]) {
        for o in out.iter_mut().take(points.len()) {
            *o = FlowSample { velocity: self.0, acceleration: Vector3::zeros(), elevation: 0.0 };
        }
    }

    #[inline]
    fn steady_uniform(&self) -> Option<Vector3> {
        Some(self.0)
    }
}

/// The water of a run: its current (summed components), its waves (or a calm surface) and the
/// depth of the seabed.
#[derive(Debug, Clone)]
pub struct Environment {
    current: current::Current,
    waves: Option<waves::WaveField>,
    water_depth: f64,
    /// [`Water::steady_uniform`], formed once: the fields never change after construction, and
    /// a step asks it several times (the integrator, the first stage, the connection loads).
    steady: Option<Vector3>,
}

impl Environment {
    /// The environment of `current` and `waves` over a seabed `water_depth` m below the still
    /// surface (> 0; the waves' own depth must agree).
    pub fn new(current: current::Current, waves: Option<waves::WaveField>, water_depth: f64) -> Result<Self, String> {
        if !(water_depth.is_finite() && water_depth > 0.0) {
            return Err(format!("water_depth must be positive and finite, got {water_depth} m"));
        }
        if let Some(w) = &waves
            && w.spec().water_depth != water_depth
        {
            return Err(format!(
                "the waves were built for a water depth of {} m, the environment has {water_depth} m",
                w.spec().water_depth
            ));
        }
        Ok(Self::of(current, waves, water_depth))
    }

    fn of(current: current::Current, waves: Option<waves::WaveField>, water_depth: f64) -> Self {
        let steady = if waves.is_some() { None } else { current.steady_uniform() };
        Self { current, waves, water_depth, steady }
    }

    /// Still water (no current, calm surface) over a seabed 100 m down.
    pub fn still() -> Self {
        Self::of(current::Current::still(), None, 100.0)
    }

    /// A constant, uniform current (NED, m/s) under a calm surface, seabed 100 m down.
    pub fn constant(current_ned: Vector3) -> Self {
        Self::of(current::Current::constant(current_ned), None, 100.0)
    }

    /// The current.
    pub fn current(&self) -> &current::Current {
        &self.current
    }

    /// The waves, if the surface is not calm.
    pub fn waves(&self) -> Option<&waves::WaveField> {
        self.waves.as_ref()
    }

    /// Depth of the seabed below the still surface, m.
    pub fn water_depth(&self) -> f64 {
        self.water_depth
    }

    /// The current (without the waves' particle velocity) at `p` (NED, m) and time `t`, m/s.
    pub fn current_at(&self, p: &Vector3, t: f64) -> Vector3 {
        self.current.velocity(p, t)
    }

    /// The mean current at `p` (NED, m), m/s: constants and profiles as they are, a Gauss-Markov
    /// component at its mean speed and direction.
    pub fn mean_current_at(&self, p: &Vector3) -> Vector3 {
        use current::CurrentComponent;
        self.current.components().iter().fold(Vector3::zeros(), |acc, c| {
            acc + match c {
                CurrentComponent::Constant(v) => *v,
                CurrentComponent::GaussMarkov(g) => {
                    let s = g.spec();
                    Vector3::new(s.speed * s.direction.cos(), s.speed * s.direction.sin(), 0.0)
                }
                CurrentComponent::Profile(p_) => p_.velocity_at_depth(p.z),
            }
        })
    }

    /// The surface elevation above `(x, y)` (m, NED) at time `t`, m, positive up (0 when calm).
    pub fn elevation_at(&self, x: f64, y: f64, t: f64) -> f64 {
        self.waves.as_ref().map_or(0.0, |w| w.elevation(x, y, t))
    }

    /// A bound on the surface's height above or below `z = 0` anywhere at any time, m: 0 for a
    /// calm surface, else the sum of the wave components' amplitudes with a relative margin of
    /// 1e-9 for the round-off of [`Self::elevation_at`] (its cosines are within 1e-14 of 1 in
    /// magnitude). A point deeper than this is under water whatever the waves do.
    pub fn elevation_bound(&self) -> f64 {
        self.waves
            .as_ref()
            .map_or(0.0, |w| w.components().iter().map(|c| c.amplitude.abs()).sum::<f64>() * (1.0 + 1e-9))
    }

    /// One line for reports and summaries: the current model and the sea state.
    pub fn describe(&self) -> String {
        let sea = match &self.waves {
            None => "calm surface".to_string(),
            Some(w) => w.describe(),
        };
        format!("current: {}; waves: {sea}; water depth {} m", self.current.describe(), self.water_depth)
    }
}

impl Water for Environment {
    #[inline]
    fn sample_many(&self, points: &[Vector3], t: f64, out: &mut [FlowSample]) {
        // constants and Gauss-Markov components are the same everywhere: sampled once per call
        let (mut uv, mut ua) = (Vector3::zeros(), Vector3::zeros());
        let mut profiles = false;
        for c in self.current.components() {
            match c {
                current::CurrentComponent::Profile(_) => profiles = true,
                c => {
                    let (v, a) = c.sample(&Vector3::zeros(), t);
                    uv += v;
                    ua += a;
                }
            }
        }
        for (p, o) in points.iter().zip(out.iter_mut()) {
            let (mut velocity, mut acceleration) = (uv, ua);
            if profiles {
                for c in self.current.components() {
                    if let current::CurrentComponent::Profile(_) = c {
                        let (v, a) = c.sample(p, t);
                        velocity += v;
                        acceleration += a;
                    }
                }
            }
            *o = FlowSample { velocity, acceleration, elevation: 0.0 };
        }
        if let Some(w) = &self.waves {
            let n = points.len().min(out.len());
            let mut k = [waves::WaveKinematics::default(); MAX_POINTS];
            for (chunk, outs) in points[..n].chunks(MAX_POINTS).zip(out[..n].chunks_mut(MAX_POINTS)) {
                let k = &mut k[..chunk.len()];
                // same lengths by construction; were they not, NaN makes the checked step report it
                if w.kinematics_many(chunk, t, k).is_err() {
                    k.fill(waves::WaveKinematics {
                        velocity: Vector3::repeat(f64::NAN),
                        acceleration: Vector3::repeat(f64::NAN),
                        elevation: f64::NAN,
                    });
                }
                for (o, wk) in outs.iter_mut().zip(k.iter()) {
                    o.velocity += wk.velocity;
                    o.acceleration += wk.acceleration;
                    o.elevation = wk.elevation;
                }
            }
        }
    }

    #[inline]
    fn steady_uniform(&self) -> Option<Vector3> {
        self.steady
    }
}

/// Points sampled per batch of wave kinematics.
const MAX_POINTS: usize = 64;
