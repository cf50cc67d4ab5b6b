//! The distributions a dispersion draws from, checked when the campaign file is read, and how a
//! draw is made from a run's stream.

use serde::{Deserialize, Serialize};

use crate::base::random::SplitMix64;

/// Most candidates a truncated normal draw tries before it gives up (the file check refuses a
/// truncation that keeps less than [`MIN_NORMAL_MASS`] of the distribution, so a draw needs on
/// average at most 1000 tries and fails with probability below 1e-4 at this limit).
const MAX_NORMAL_TRIES: usize = 10_000;

/// Least probability a truncated normal must keep inside `[min, max]`.
pub const MIN_NORMAL_MASS: f64 = 1e-3;

/// A distribution of one value.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "dist", rename_all = "snake_case")]
pub enum Distribution {
    /// Uniform in `[min, max)`.
    Uniform {
        /// Lower end.
        min: f64,
        /// Upper end (>= min).
        max: f64,
    },
    /// Normal with `mean` and `std`, truncated to `[min, max]` (by rejection: the draw is the
    /// first candidate inside).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (>= 0).
        std: f64,
        /// Lower truncation (default -inf).
        min: f64,
        /// Upper truncation (default +inf).
        max: f64,
    },
    /// `exp(uniform(ln min, ln max))`: uniform in the logarithm (`0 < min <= max`).
    LogUniform {
        /// Lower end (> 0).
        min: f64,
        /// Upper end.
        max: f64,
    },
    /// One of `values`, each with probability `1 / len`.
    Choice {
        /// The values (TOML), at least one.
        values: Vec<toml::Value>,
    },
}

/// One drawn value.
#[derive(Debug, Clone, PartialEq)]
pub enum DrawValue {
    /// A number (uniform, normal, log-uniform, or a numeric choice).
    Number(f64),
    /// An integer (seeds, thruster indices).
    Integer(u64),
    /// No value (the draws of a run whose draw itself failed).
    Missing,
    /// A choice by its index in the list and the value chosen.
    Choice {
        /// Index in the choice list.
        index: usize,
        /// The value.
        value: toml::Value,
    },
}

impl DrawValue {
    /// The value as TOML text (what an override sets).
    pub fn toml_text(&self) -> String {
        match self {
            // `{:?}` is the shortest text that reads back to the same f64 and always has a `.`
            // or an exponent, so TOML reads it as a float
            DrawValue::Number(x) => format!("{x:?}"),
            DrawValue::Integer(i) => i.to_string(),
            DrawValue::Missing => String::new(),
            DrawValue::Choice { value, .. } => value.to_string(),
        }
    }

    /// The value as a number for statistics: the number, the integer, a numeric choice, or the
    /// index of a non-numeric choice.
    pub fn as_f64(&self) -> f64 {
        match self {
            DrawValue::Number(x) => *x,
            DrawValue::Integer(i) => *i as f64,
            DrawValue::Missing => f64::NAN,
            DrawValue::Choice { value, index } => match value {
                toml::Value::Float(f) => *f,
                toml::Value::Integer(i) => *i as f64,
                _ => *index as f64,
            },
        }
    }
}

/// How a drawn column's values are typed in `runs.parquet`, known from the campaign file before
/// any run draws (so every shard of a campaign types its columns alike).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColumnType {
    /// A real number (a continuous distribution, a choice among numbers with a float).
    Number,
    /// An integer (seeds, thruster indices, a choice among integers).
    Integer,
    /// Text (a choice with a word, a boolean or a table among its values).
    Text,
}

impl ColumnType {
    /// The type of a column whose values are among `values`: integers if they all are, numbers
    /// if they are all integers or floats, else text.
    pub fn of_values(values: &[toml::Value]) -> Self {
        use toml::Value::{Float, Integer};
        if values.iter().all(|v| matches!(v, Integer(_))) {
            Self::Integer
        } else if values.iter().all(|v| matches!(v, Integer(_) | Float(_))) {
            Self::Number
        } else {
            Self::Text
        }
    }
}

impl Distribution {
    /// The type of the values it draws.
    pub fn column_type(&self) -> ColumnType {
        match self {
            Self::Uniform { .. } | Self::Normal { .. } | Self::LogUniform { .. } => ColumnType::Number,
            Self::Choice { values } => ColumnType::of_values(values),
        }
    }

    /// Check the parameters: `None` when usable, else what is wrong and the key at fault
    /// (relative to the dispersion's table).
    pub fn problem(&self) -> Option<(&'static str, String)> {
        let finite = |k: &'static str, v: f64| (!v.is_finite()).then(|| (k, format!("must be finite, got {v}")));
        match *self {
            Distribution::Uniform { min, max } => finite("min", min)
                .or_else(|| finite("max", max))
                .or_else(|| (min > max).then(|| ("min", format!("min = {min} is above max = {max}")))),
            Distribution::LogUniform { min, max } => finite("min", min)
                .or_else(|| finite("max", max))
                .or_else(|| (min <= 0.0).then(|| ("min", format!("a log-uniform needs min > 0, got {min}"))))
                .or_else(|| (min > max).then(|| ("min", format!("min = {min} is above max = {max}")))),
            Distribution::Normal { mean, std, min, max } => finite("mean", mean)
                .or_else(|| finite("std", std))
                .or_else(|| (std < 0.0).then(|| ("std", format!("a standard deviation cannot be negative, got {std}"))))
                .or_else(|| (min.is_nan() || max.is_nan()).then(|| ("min", "min and max must be numbers".to_string())))
                .or_else(|| (min > max).then(|| ("min", format!("min = {min} is above max = {max}"))))
                .or_else(|| {
                    let mass = if std == 0.0 {
                        if (min..=max).contains(&mean) { 1.0 } else { 0.0 }
                    } else {
                        normal_cdf((max - mean) / std) - normal_cdf((min - mean) / std)
                    };
                    (mass < MIN_NORMAL_MASS).then(|| {
                        (
                            "min",
                            format!(
                                "the truncation [{min}, {max}] keeps {mass:.1e} of the normal (mean {mean}, std {std}); at least {MIN_NORMAL_MASS} is needed"
                            ),
                        )
                    })
                }),
            Distribution::Choice { ref values } => values.is_empty().then(|| ("values", "a choice needs at least one value".into())),
        }
    }

    /// A value that the distribution can give, for checking that a key accepts it: the middle
    /// of a range (the mean of a normal, clamped into its truncation), the first choice.
    pub fn probe(&self) -> DrawValue {
        match self {
            Distribution::Uniform { min, max } => DrawValue::Number(0.5 * (min + max)),
            Distribution::LogUniform { min, max } => DrawValue::Number((min * max).sqrt()),
            Distribution::Normal { mean, min, max, .. } => DrawValue::Number(mean.clamp(*min, *max)),
            Distribution::Choice { values } => DrawValue::Choice { index: 0, value: values[0].clone() },
        }
    }

    /// Draw one value from `g`.
    pub fn draw(&self, g: &mut SplitMix64) -> Result<DrawValue, String> {
        Ok(match self {
            Distribution::Uniform { min, max } => DrawValue::Number(g.range(*min, *max)),
            Distribution::LogUniform { min, max } => {
                DrawValue::Number(g.range(min.ln(), max.ln()).exp().clamp(*min, *max))
            }
            Distribution::Normal { mean, std, min, max } => {
                let mut found = None;
                for _ in 0..MAX_NORMAL_TRIES {
                    let x = mean + std * g.normal();
                    if (*min..=*max).contains(&x) {
                        found = Some(x);
                        break;
                    }
                }
                DrawValue::Number(found.ok_or_else(|| {
                    format!(
                        "no normal draw (mean {mean}, std {std}) fell in [{min}, {max}] in {MAX_NORMAL_TRIES} tries"
                    )
                })?)
            }
            Distribution::Choice { values } => {
                let index = ((g.uniform() * values.len() as f64) as usize).min(values.len() - 1);
                DrawValue::Choice { index, value: values[index].clone() }
            }
        })
    }
}

/// The standard normal CDF `Phi(x) = erfc(-x / sqrt 2) / 2`, with the complementary error function
/// of Numerical Recipes (Chebyshev fit, fractional error below 1.2e-7): enough to check how much
/// of a normal a truncation keeps.
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98 + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_cdf_matches_tabulated_values() {
        // Phi(1) = 0.841345, Phi(1.96) = 0.975002, Phi(-3) = 0.0013499
        assert!((normal_cdf(1.0) - 0.841_344_7).abs() < 2e-7);
        assert!((normal_cdf(1.96) - 0.975_002_1).abs() < 2e-7);
        assert!((normal_cdf(-3.0) - 0.001_349_9).abs() < 2e-7);
    }

    #[test]
    fn draws_stay_in_range_and_impossible_distributions_are_named() {
        let mut g = SplitMix64::new(5);
        let n = Distribution::Normal { mean: 1.0, std: 0.5, min: 0.5, max: 1.2 };
        let l = Distribution::LogUniform { min: 0.1, max: 10.0 };
        let (mut below1, mut count) = (0, 0);
        for _ in 0..10_000 {
            let DrawValue::Number(x) = n.draw(&mut g).unwrap() else { panic!() };
            assert!((0.5..=1.2).contains(&x));
            let DrawValue::Number(y) = l.draw(&mut g).unwrap() else { panic!() };
            assert!((0.1..=10.0).contains(&y));
            below1 += usize::from(y < 1.0);
            count += 1;
        }
        // log-uniform on [0.1, 10]: half of the draws below 1 (std error 0.005)
        assert!((below1 as f64 / count as f64 - 0.5).abs() < 0.02);
        assert_eq!(Distribution::Uniform { min: 2.0, max: 1.0 }.problem().map(|p| p.0), Some("min"));
        assert_eq!(
            Distribution::Normal { mean: 0.0, std: -1.0, min: -1.0, max: 1.0 }.problem().map(|p| p.0),
            Some("std")
        );
        assert!(Distribution::Normal { mean: 0.0, std: 1.0, min: 10.0, max: 11.0 }.problem().is_some());
        assert!(Distribution::LogUniform { min: 0.0, max: 1.0 }.problem().is_some());
        assert!(Distribution::Choice { values: vec![] }.problem().is_some());
        assert!(Distribution::Uniform { min: 1.0, max: 1.0 }.problem().is_none());
    }
}
