//! `[environment]` of a scenario file -> the checked [`Environment`]: currents (constant,
//! Gauss-Markov, depth profile, summed), waves and the water depth, every value checked with its
//! file and key.

use crate::base::error::ConfigError;
use crate::base::math::Vector3;
use crate::environment::Environment;
use crate::environment::current::{Current, CurrentComponent, GaussMarkov, GaussMarkovSpec, Profile};
use crate::environment::waves::{SeaSpec, Spectrum, WaveField};
use crate::scenario::check::Checker;
use crate::scenario::file::{CurrentFile, EnvironmentFile, SpectrumKind, WavesFile};

/// Fastest current accepted without a warning, m/s (the strongest ocean currents, Gulf Stream
/// core and tidal races, reach about 2.5 to 5 m/s).
pub const MAX_PLAUSIBLE_CURRENT: f64 = 5.0;

/// Default water depth (seabed below the still surface), m.
pub const DEFAULT_WATER_DEPTH: f64 = 100.0;

/// Default number of wave components.
pub const DEFAULT_WAVE_COMPONENTS: usize = 100;

/// Default JONSWAP peak enhancement (the JONSWAP mean, Hasselmann et al. 1973).
pub const DEFAULT_GAMMA: f64 = 3.3;

/// Highest significant wave height accepted, m (the largest measured are about 19 to 20 m:
/// WMO 2016, North Atlantic buoy record of 19 m Hs).
const MAX_HS: f64 = 20.0;

/// Build the environment of a scenario whose run lasts `duration` s.
pub(crate) fn environment(c: &Checker, raw: &EnvironmentFile, duration: f64) -> Result<Environment, ConfigError> {
    let depth = water_depth(c, raw)?;
    let mut components = Vec::new();
    if let Some(v) = raw.current_ned {
        if raw.current.is_some() {
            return Err(c.error(
                "environment.current_ned",
                "give the current either as current_ned or as [environment.current], not both",
            ));
        }
        let v = vector(c, "environment.current_ned", v)?;
        plausible_speed(c, "environment.current_ned", v.norm());
        components.push(CurrentComponent::Constant(v));
    }
    if let Some(cur) = &raw.current {
        let many = cur.is_many();
        let list: Vec<&CurrentFile> = match cur {
            crate::scenario::file::OneOrMany::One(t) => vec![t],
            crate::scenario::file::OneOrMany::Many(v) => v.iter().collect(),
        };
        for (i, f) in list.into_iter().enumerate() {
            let key = if many { format!("environment.current[{i}]") } else { "environment.current".to_string() };
            components.push(current_component(c, &key, f, depth, duration)?);
        }
    }
    let waves = match &raw.waves {
        Some(w) => Some(waves(c, w, depth)?),
        None => None,
    };
    Environment::new(Current::new(components), waves, depth).map_err(|r| c.error("environment", r))
}

fn water_depth(c: &Checker, raw: &EnvironmentFile) -> Result<f64, ConfigError> {
    let from_waves = raw.waves.as_ref().and_then(|w| w.water_depth);
    let (key, value) = match (raw.water_depth, from_waves) {
        (Some(a), Some(b)) if a != b => {
            return Err(c.error(
                "environment.waves.water_depth",
                format!("{b} m differs from environment.water_depth = {a} m: give the seabed depth once"),
            ));
        }
        (Some(a), _) => ("environment.water_depth", a),
        (None, Some(b)) => ("environment.waves.water_depth", b),
        (None, None) => return Ok(DEFAULT_WATER_DEPTH),
    };
    let d = c.positive(key, value)?;
    if d > 11_000.0 {
        return Err(c.error(key, format!("{d} m is deeper than any ocean (the Challenger Deep is about 10 935 m)")));
    }
    Ok(d)
}

fn vector(c: &Checker, key: &str, v: [f64; 3]) -> Result<Vector3, ConfigError> {
    c.all_finite(key, &v)?;
    Ok(Vector3::new(v[0], v[1], v[2]))
}

fn plausible_speed(c: &Checker, key: &str, speed: f64) {
    if speed > MAX_PLAUSIBLE_CURRENT {
        c.warn(
            key,
            format!(
                "a current of {speed:.3} m/s is faster than any ocean current (about {MAX_PLAUSIBLE_CURRENT} m/s at most): cm/s written as m/s?"
            ),
        );
    }
}

/// A horizontal velocity of `speed` (m/s) toward `direction_deg` (from north, clockwise).
fn toward(speed: f64, direction: f64) -> Vector3 {
    Vector3::new(speed * direction.cos(), speed * direction.sin(), 0.0)
}

fn current_component(
    c: &Checker,
    key: &str,
    f: &CurrentFile,
    depth: f64,
    duration: f64,
) -> Result<CurrentComponent, ConfigError> {
    let k = |field: &str| format!("{key}.{field}");
    match f {
        CurrentFile::Constant { velocity_ned, speed, direction_deg } => {
            let v = match (velocity_ned, speed) {
                (Some(v), None) if direction_deg.is_none() => vector(c, &k("velocity_ned"), *v)?,
                (None, Some(s)) => {
                    let s = c.non_negative(&k("speed"), *s)?;
                    let dir = c.degrees(&k("direction_deg"), direction_deg.unwrap_or(0.0))?.to_radians();
                    toward(s, dir)
                }
                _ => {
                    return Err(c.error(
                        key,
                        "a constant current needs either velocity_ned = [n, e, d] or speed (with direction_deg), not both",
                    ));
                }
            };
            plausible_speed(c, key, v.norm());
            Ok(CurrentComponent::Constant(v))
        }
        CurrentFile::GaussMarkov {
            speed,
            direction_deg,
            sigma,
            mu,
            direction_sigma_deg,
            direction_mu,
            speed_min,
            speed_max,
            seed,
        } => {
            let speed = c.non_negative(&k("speed"), *speed)?;
            plausible_speed(c, &k("speed"), speed);
            let direction = c.degrees(&k("direction_deg"), *direction_deg)?.to_radians();
            let sigma = c.non_negative(&k("sigma"), *sigma)?;
            let mu = c.positive(&k("mu"), *mu)?;
            let direction_sigma = c.non_negative(&k("direction_sigma_deg"), direction_sigma_deg.unwrap_or(0.0))?;
            let direction_mu = c.positive(&k("direction_mu"), direction_mu.unwrap_or(mu))?;
            // default bounds: at rest at least, and four stationary standard deviations above the mean
            let std = sigma / (2.0 * mu).sqrt();
            let speed_min = c.non_negative(&k("speed_min"), speed_min.unwrap_or(0.0))?;
            let given_max = speed_max.is_some();
            let speed_max = c.non_negative(&k("speed_max"), speed_max.unwrap_or(speed + 4.0 * std))?;
            if speed_min > speed || speed > speed_max {
                return Err(c.error(
                    key,
                    format!("need speed_min <= speed <= speed_max, got {speed_min} <= {speed} <= {speed_max} m/s"),
                ));
            }
            if given_max {
                plausible_speed(c, &k("speed_max"), speed_max);
            } else if speed_max > MAX_PLAUSIBLE_CURRENT {
                c.warn(
                    &k("sigma"),
                    format!(
                        "the stationary spread sigma / sqrt(2 mu) = {std:.3} m/s lets the current reach {speed_max:.2} m/s (4 standard deviations above the mean), faster than any ocean current: give speed_max, or a smaller sigma or larger mu"
                    ),
                );
            }
            let spec = GaussMarkovSpec {
                speed,
                direction,
                sigma,
                mu,
                direction_sigma: direction_sigma.to_radians(),
                direction_mu,
                speed_min,
                speed_max,
                seed: seed.unwrap_or(0),
                // one knot beyond the end: the last step's stages reach t = duration
                horizon: duration + 1.0,
            };
            let gm = GaussMarkov::new(&spec).map_err(|r| c.error(key, r))?;
            if let Some(w) = gm.warn() {
                c.warn(key, w);
            }
            Ok(CurrentComponent::GaussMarkov(gm))
        }
        CurrentFile::Profile { speed, direction_deg, exponent, depths, velocities_ned } => {
            match (speed, depths, velocities_ned) {
                (Some(s), None, None) => {
                    let s = c.non_negative(&k("speed"), *s)?;
                    plausible_speed(c, &k("speed"), s);
                    let dir = c.degrees(&k("direction_deg"), direction_deg.unwrap_or(0.0))?.to_radians();
                    let n = c.positive(&k("exponent"), exponent.unwrap_or(7.0))?;
                    let p = Profile::power_law(s, dir, depth, n).map_err(|r| c.error(key, r))?;
                    Ok(CurrentComponent::Profile(p))
                }
                (None, Some(d), Some(v)) if direction_deg.is_none() && exponent.is_none() => {
                    c.all_finite(&k("depths"), d)?;
                    for (i, row) in v.iter().enumerate() {
                        c.all_finite(&format!("{key}.velocities_ned[{i}]"), row)?;
                        plausible_speed(c, &format!("{key}.velocities_ned[{i}]"), vector(c, key, *row)?.norm());
                    }
                    let rows: Vec<Vector3> = v.iter().map(|r| Vector3::new(r[0], r[1], r[2])).collect();
                    let p = Profile::table(d, &rows).map_err(|r| c.error(key, r))?;
                    Ok(CurrentComponent::Profile(p))
                }
                _ => Err(c.error(
                    key,
                    "a profile current needs either speed (with direction_deg, exponent: the power law V0 (1 - z/h)^(1/n)) or depths and velocities_ned (a table), not both",
                )),
            }
        }
    }
}

fn waves(c: &Checker, w: &WavesFile, depth: f64) -> Result<WaveField, ConfigError> {
    let hs = c.positive("environment.waves.hs", w.hs)?;
    if hs > MAX_HS {
        return Err(c.error(
            "environment.waves.hs",
            format!("{hs} m is higher than any measured sea (Hs about {MAX_HS} m at most)"),
        ));
    }
    let tp = c.positive("environment.waves.tp", w.tp)?;
    if !(1.0..=30.0).contains(&tp) {
        return Err(c.error("environment.waves.tp", format!("{tp} s is outside the 1 to 30 s of wind seas and swell")));
    }
    let spectrum = match w.spectrum {
        SpectrumKind::Jonswap => {
            Spectrum::Jonswap { hs, tp, gamma: c.finite("environment.waves.gamma", w.gamma.unwrap_or(DEFAULT_GAMMA))? }
        }
        SpectrumKind::PiersonMoskowitz => {
            if w.gamma.is_some() {
                return Err(
                    c.error("environment.waves.gamma", "a Pierson-Moskowitz sea has no gamma (it is JONSWAP's)")
                );
            }
            Spectrum::PiersonMoskowitz { hs, tp }
        }
        SpectrumKind::Regular => {
            for (set, name) in [
                (w.gamma.is_some(), "gamma"),
                (w.components.is_some(), "components"),
                (w.spreading != 0.0, "spreading"),
            ] {
                if set {
                    return Err(c.error(
                        &format!("environment.waves.{name}"),
                        "a regular wave is one component (hs is its height, tp its period)",
                    ));
                }
            }
            Spectrum::Regular { height: hs, period: tp }
        }
    };
    let direction = c.degrees("environment.waves.direction_deg", w.direction_deg)?.to_radians();
    let spreading = c.non_negative("environment.waves.spreading", w.spreading)?;
    let spec = SeaSpec {
        spectrum,
        direction,
        spreading,
        components: w.components.unwrap_or(DEFAULT_WAVE_COMPONENTS),
        seed: w.seed.unwrap_or(1),
        water_depth: depth,
    };
    let field = WaveField::new(&spec).map_err(|r| c.error("environment.waves", r))?;
    breaking(c, &spec.spectrum, depth);
    Ok(field)
}

/// Largest part size against the peak wavelength for which Morison's lumped forces hold
/// (DNV-RP-C205 sec. 6.1: diffraction matters beyond `D / lambda = 0.2`).
pub const MORISON_LIMIT: f64 = 0.2;

/// Warnings about the water against the body and its mission: a part too large for Morison's
/// forces against the peak wavelength, and a start or waypoint at or below the seabed.
pub(crate) fn check_against_body(
    c: &Checker,
    env: &Environment,
    parts: &[crate::model::part::Part],
    initial: &crate::base::math::Vector12,
    mission: Option<&crate::guidance::mission::Mission>,
) {
    if let Some(w) = env.waves() {
        // DNV-RP-C205 sec. 6.1: the criterion is on the wave that carries the energy, the peak
        let wp = w.spec().spectrum.peak_frequency();
        let lambda = std::f64::consts::TAU / crate::environment::dispersion::wave_number(wp, env.water_depth());
        if let Some((p, d)) = parts
            .iter()
            .filter_map(|p| p.hull.as_ref().map(|h| (p, 2.0 * h.shape().bounding_radius())))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            && d > MORISON_LIMIT * lambda
        {
            c.warn(
                "environment.waves",
                format!(
                    "part `{}` is {d:.2} m across, more than {MORISON_LIMIT} of the peak wavelength {lambda:.2} m: its wave forces are taken as Morison's (no diffraction), which loses accuracy there",
                    p.name
                ),
            );
        }
    }
    // the mission's deepest point, sampled (400 samples: a warning, not a bound to the millimetre)
    // (in time order with the sequential sampler's positions: bit for bit `Mission::sample`'s)
    let deepest = mission.map_or(initial[2], |m| {
        let mut at = m.sampler();
        (0..=400).map(|k| at.position(m.start_time() + m.duration() * k as f64 / 400.0)[2]).fold(initial[2], f64::max)
    });
    if deepest >= env.water_depth() {
        c.warn(
            "environment.water_depth",
            format!(
                "the body's origin goes down to {deepest} m, at or below the seabed {} m down: the current profile is zero and the waves' kinematics are held at the seabed there",
                env.water_depth()
            ),
        );
    }
}

/// Warnings for a sea that breaks, where linear wave theory does not hold: steepness (an irregular
/// sea's `S_p = 2 pi Hs / (g Tp^2)` above 1/15 for `Tp <= 8 s`, 1/25 for `Tp >= 15 s`, linear in
/// between, DNV-RP-C205 sec. 3.5.5; a regular wave's `H / lambda` above 1/7, Michell 1893) and
/// depth (a wave higher than 0.78 times the water depth, McCowan 1894).
fn breaking(c: &Checker, spectrum: &Spectrum, depth: f64) {
    let g = crate::base::math::STANDARD_GRAVITY;
    match *spectrum {
        Spectrum::Regular { height, period } => {
            let k = crate::environment::dispersion::wave_number(std::f64::consts::TAU / period, depth);
            let steep = height * k / std::f64::consts::TAU;
            if steep > 1.0 / 7.0 {
                c.warn(
                    "environment.waves.hs",
                    format!("H / lambda = {steep:.3} exceeds 1/7: such a wave breaks (Michell's limit), and linear wave theory does not hold"),
                );
            }
        }
        Spectrum::Jonswap { hs, tp, .. } | Spectrum::PiersonMoskowitz { hs, tp } => {
            let sp = std::f64::consts::TAU * hs / (g * tp * tp);
            let limit = if tp <= 8.0 {
                1.0 / 15.0
            } else if tp >= 15.0 {
                1.0 / 25.0
            } else {
                1.0 / 15.0 + (tp - 8.0) / 7.0 * (1.0 / 25.0 - 1.0 / 15.0)
            };
            if sp > limit {
                c.warn(
                    "environment.waves.hs",
                    format!(
                        "the steepness 2 pi Hs / (g Tp^2) = {sp:.4} exceeds DNV-RP-C205's limit {limit:.4} at Tp = {tp} s: such a sea breaks, and linear wave theory does not hold"
                    ),
                );
            }
        }
    }
    let height = match *spectrum {
        Spectrum::Regular { height, .. } => height,
        Spectrum::Jonswap { hs, .. } | Spectrum::PiersonMoskowitz { hs, .. } => hs,
    };
    if height > 0.78 * depth {
        c.warn(
            "environment.waves.hs",
            format!("{height} m waves in {depth} m of water break on the depth (McCowan: H > 0.78 h), and linear wave theory does not hold"),
        );
    }
}
