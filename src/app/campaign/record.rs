//! The record of one campaign run (typed) and its `runs.csv` row.
//!
//! Columns: `index`, `grid_point`, every drawn value under its key path
//! ([`crate::app::campaign::CampaignSpec::draw_columns`]), every metric of [`METRICS`], every
//! requirement of [`REQUIREMENTS`] (1 met, 0 failed, empty when it does not apply), `pass`
//! (1/0), `first_failing` (the first failed requirement in that order, `error` for a run that
//! stopped with an error, empty for a pass) and `error` (the message). Numbers are written as
//! the shortest text that reads back to the same `f64`, so a row read back is the record.

use std::borrow::Cow;

use crate::analysis::Metrics;
use crate::analysis::Requirements;
use crate::app::campaign::distribution::DrawValue;

/// The metrics recorded per run, in column order, with their meaning and unit.
pub const METRICS: [(&str, &str); 20] = [
    ("max_error_x", "judged max |e| of x, m"),
    ("max_error_y", "judged max |e| of y, m"),
    ("max_error_z", "judged max |e| of z, m"),
    ("max_error_psi", "judged max |e| of psi, rad"),
    ("band_use_x", "max |e| of x / its band"),
    ("band_use_y", "max |e| of y / its band"),
    ("band_use_z", "max |e| of z / its band"),
    ("band_use_psi", "max |e| of psi / its band"),
    ("rms_error_x", "RMS error of x, m"),
    ("rms_error_y", "RMS error of y, m"),
    ("rms_error_z", "RMS error of z, m"),
    ("rms_error_psi", "RMS error of psi, rad"),
    ("connection_utilisation", "worst |F|/F_r + |M|/M_r over connections, ends and samples"),
    ("max_roll_deg", "max |roll|, deg"),
    ("max_pitch_deg", "max |pitch|, deg"),
    ("surface_clearance_m", "smallest depth of any part's highest point below the surface, m"),
    ("peak_thrust_fraction", "largest thruster peak / its bollard limit"),
    ("saturated_fraction", "largest share of samples any thruster spent saturated"),
    ("thrust_impulse", "sum over thrusters of the integral of |f| dt, N s"),
    (
        "limit_use",
        "largest fraction of a requirement limit used (band use, connection utilisation, attitude / limit); > 1 fails",
    ),
];

/// Index of `limit_use` in [`METRICS`] (the severity the worst runs are ranked by).
pub const LIMIT_USE: usize = 19;

/// The requirements, in column order (the paper's order; `submerged` with a free surface).
pub const REQUIREMENTS: [&str; 4] = ["connection_intact", "tracking_within_tolerance", "attitude_stable", "submerged"];

/// What a completed run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct RunMeasures {
    /// One value per [`METRICS`] entry (`None` when it does not apply, e.g. no rated connection).
    pub metrics: [Option<f64>; METRICS.len()],
    /// One verdict per [`REQUIREMENTS`] entry (`None` when it does not apply).
    pub requirements: [Option<bool>; REQUIREMENTS.len()],
}

impl RunMeasures {
    /// The measures of a closed-loop run from its metrics and requirements.
    pub fn new(m: &Metrics, r: &Requirements) -> Self {
        let mut v = [None; METRICS.len()];
        let t = &r.tracking_within_tolerance;
        let mut limit_use: f64 = 0.0;
        for (k, a) in t.axes.iter().enumerate().take(4) {
            v[k] = Some(a.judged_max_error);
            let use_ = a.judged_max_error / a.tolerance;
            v[4 + k] = Some(use_);
            limit_use = limit_use.max(use_);
        }
        for (k, a) in m.axes.iter().enumerate().take(4) {
            v[8 + k] = Some(a.rms_error);
        }
        let util = r
            .connection_intact
            .connections
            .iter()
            .filter_map(|c| c.utilisation)
            .fold(None, |acc: Option<f64>, u| Some(acc.map_or(u, |a| a.max(u))));
        v[12] = util;
        if let Some(u) = util {
            limit_use = limit_use.max(u);
        }
        let a = &r.attitude_stable;
        v[13] = Some(a.max_abs_roll_deg);
        v[14] = Some(a.max_abs_pitch_deg);
        limit_use = limit_use.max(a.max_abs_roll_deg.max(a.max_abs_pitch_deg) / a.limit_deg);
        v[15] = r.submerged.as_ref().map(|s| s.min_clearance_m);
        v[16] = m.thrusters.iter().map(|t| t.peak_fraction_of_limit).reduce(f64::max);
        v[17] = m.thrusters.iter().map(|t| t.saturated_fraction).reduce(f64::max);
        v[18] = Some(m.control_effort.thrust_impulse);
        v[LIMIT_USE] = Some(limit_use);
        let requirements =
            [Some(r.connection_intact.pass), Some(t.pass), Some(a.pass), r.submerged.as_ref().map(|s| s.pass)];
        Self { metrics: v, requirements }
    }

    /// Every requirement that applies is met.
    pub fn pass(&self) -> bool {
        self.requirements.iter().all(|r| r.unwrap_or(true))
    }

    /// The first failed requirement.
    pub fn first_failing(&self) -> Option<&'static str> {
        REQUIREMENTS.iter().zip(&self.requirements).find(|(_, r)| **r == Some(false)).map(|(n, _)| *n)
    }
}

/// One run of a campaign.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    /// Index in the campaign.
    pub index: u64,
    /// Grid point.
    pub grid_point: u64,
    /// Every drawn value, in [`crate::app::campaign::CampaignSpec::draw_columns`] order (the
    /// sweep values first, as choices).
    pub draws: Vec<DrawValue>,
    /// The measures, or the error that stopped the run (a failure).
    pub outcome: std::result::Result<RunMeasures, String>,
}

impl RunRecord {
    /// All requirements met (a run with an error fails).
    pub fn pass(&self) -> bool {
        self.outcome.as_ref().is_ok_and(RunMeasures::pass)
    }

    /// `error`, the first failed requirement, or `None` for a pass.
    pub fn first_failing(&self) -> Option<&'static str> {
        match &self.outcome {
            Ok(m) => m.first_failing(),
            Err(_) => Some("error"),
        }
    }

    /// The `runs.csv` row (with its line end).
    pub fn csv_row(&self) -> String {
        use std::fmt::Write as _;
        // (writing to a `String` cannot fail)
        let mut row = String::with_capacity(24 * (self.draws.len() + METRICS.len()) + 64);
        let _ = write!(row, "{},{}", self.index, self.grid_point);
        for d in &self.draws {
            row.push(',');
            push_draw(&mut row, d);
        }
        let none_m = [None; METRICS.len()];
        let none_r = [None; REQUIREMENTS.len()];
        let (metrics, reqs, error) = match &self.outcome {
            Ok(m) => (&m.metrics[..], &m.requirements[..], ""),
            Err(e) => (&none_m[..], &none_r[..], e.as_str()),
        };
        for m in metrics {
            row.push(',');
            if let Some(x) = m {
                let _ = write!(row, "{x}");
            }
        }
        for r in reqs {
            row.push(',');
            if let Some(p) = r {
                row.push_str(if *p { "1" } else { "0" });
            }
        }
        row.push_str(if self.pass() { ",1," } else { ",0," });
        row.push_str(self.first_failing().unwrap_or(""));
        row.push(',');
        push_csv_field(&mut row, error);
        row.push('\n');
        row
    }
}

/// The `runs.csv` header for `draw_columns` (with its line end).
pub fn csv_header(draw_columns: &[String]) -> String {
    let mut cols: Vec<String> = vec!["index".into(), "grid_point".into()];
    cols.extend(draw_columns.iter().cloned());
    cols.extend(METRICS.iter().map(|(n, _)| n.to_string()));
    cols.extend(REQUIREMENTS.iter().map(|n| format!("req.{n}")));
    cols.extend(["pass".into(), "first_failing".into(), "error".into()]);
    let mut s = cols.iter().map(|c| csv_field(c)).collect::<Vec<_>>().join(",");
    s.push('\n');
    s
}

/// A number as the shortest text that reads back to the same `f64`.
pub fn number(x: f64) -> String {
    format!("{x}")
}

fn draw_text(d: &DrawValue) -> String {
    match d {
        DrawValue::Number(x) => number(*x),
        DrawValue::Integer(i) => i.to_string(),
        DrawValue::Missing => String::new(),
        DrawValue::Choice { value, .. } => match value {
            toml::Value::Float(f) => number(*f),
            toml::Value::Integer(i) => i.to_string(),
            toml::Value::String(s) => s.clone(),
            other => other.to_string(),
        },
    }
}

/// A drawn value's field, appended to `row`: [`draw_text`] as [`csv_field`] writes it (a number
/// or an integer needs no quoting, and is written in place).
fn push_draw(row: &mut String, d: &DrawValue) {
    use std::fmt::Write as _;
    match d {
        DrawValue::Number(x) | DrawValue::Choice { value: toml::Value::Float(x), .. } => {
            let _ = write!(row, "{x}");
        }
        DrawValue::Integer(i) => {
            let _ = write!(row, "{i}");
        }
        DrawValue::Choice { value: toml::Value::Integer(i), .. } => {
            let _ = write!(row, "{i}");
        }
        other => push_csv_field(row, &draw_text(other)),
    }
}

/// [`csv_field`]`(s)` appended to `row` (in place when `s` needs neither quotes nor a line
/// break replaced).
fn push_csv_field(row: &mut String, s: &str) {
    if s.contains([',', '"', '\n', '\r']) {
        row.push_str(&csv_field(s));
    } else {
        row.push_str(s);
    }
}

/// One CSV field, quoted (RFC 4180) when it holds a comma, a quote or a line break; any line
/// break inside is replaced by a space, so a row is always one line.
pub fn csv_field(s: &str) -> String {
    let s = s.replace(['\n', '\r'], " ");
    if s.contains([',', '"']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s }
}

/// Split one CSV line (without its line end) into fields (RFC 4180 quoting). A field without
/// quotes borrows from the line (a campaign's `runs.csv` has none but the error's and the text
/// draws'), a quoted one is unquoted into its own string.
pub fn split_csv(line: &str) -> Vec<Cow<'_, str>> {
    let mut out = Vec::new();
    let mut rest = line;
    loop {
        if let Some(quoted) = rest.strip_prefix('"') {
            // a quoted field: up to the quote not doubled, then a comma or the end
            let mut cur = String::new();
            let mut chars = quoted.char_indices().peekable();
            let mut end = quoted.len();
            while let Some((i, c)) = chars.next() {
                match c {
                    '"' if chars.peek().is_some_and(|&(_, n)| n == '"') => {
                        cur.push('"');
                        chars.next();
                    }
                    '"' => {
                        end = i + 1;
                        break;
                    }
                    c => cur.push(c),
                }
            }
            // what follows the closing quote up to the next comma belongs to the field (as the
            // character-by-character reading had it)
            let after = &quoted[end..];
            let (tail, next) = match after.find(',') {
                Some(k) => (&after[..k], Some(&after[k + 1..])),
                None => (after, None),
            };
            cur.push_str(tail);
            out.push(Cow::Owned(cur));
            match next {
                Some(n) => rest = n,
                None => return out,
            }
        } else {
            match rest.find(',') {
                Some(k) => {
                    out.push(Cow::Borrowed(&rest[..k]));
                    rest = &rest[k + 1..];
                }
                None => {
                    out.push(Cow::Borrowed(rest));
                    return out;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The row as `csv_row` composed it before it wrote in place: each field's text, then
    /// [`csv_field`] of it.
    fn csv_row_by_fields(r: &RunRecord) -> String {
        let mut row = format!("{},{}", r.index, r.grid_point);
        for d in &r.draws {
            row.push(',');
            row.push_str(&csv_field(&draw_text(d)));
        }
        let (metrics, reqs, error) = match &r.outcome {
            Ok(m) => (m.metrics.to_vec(), m.requirements.to_vec(), String::new()),
            Err(e) => (vec![None; METRICS.len()], vec![None; REQUIREMENTS.len()], e.clone()),
        };
        for m in metrics {
            row.push(',');
            if let Some(x) = m {
                row.push_str(&number(x));
            }
        }
        for q in reqs {
            row.push(',');
            if let Some(p) = q {
                row.push_str(if p { "1" } else { "0" });
            }
        }
        row.push_str(if r.pass() { ",1," } else { ",0," });
        row.push_str(r.first_failing().unwrap_or(""));
        row.push(',');
        row.push_str(&csv_field(&error));
        row.push('\n');
        row
    }

    #[test]
    fn a_row_written_in_place_is_the_row_of_its_fields_texts() {
        let choice = |index: usize, value: toml::Value| DrawValue::Choice { index, value };
        let draws = vec![
            DrawValue::Number(0.1),
            DrawValue::Number(-1.5e-300),
            DrawValue::Number(f64::NAN),
            DrawValue::Number(f64::NEG_INFINITY),
            DrawValue::Number(-0.0),
            DrawValue::Integer(u64::MAX),
            DrawValue::Missing,
            choice(0, toml::Value::Float(2.5e20)),
            choice(1, toml::Value::Integer(-7)),
            choice(2, toml::Value::String("plain".into())),
            choice(3, toml::Value::String("a, \"quoted\"\nline\r".into())),
            choice(4, toml::Value::Boolean(true)),
            choice(5, toml::Value::Array(vec![toml::Value::Integer(1), toml::Value::Float(0.5)])),
        ];
        let mut metrics = [None; METRICS.len()];
        for (k, m) in metrics.iter_mut().enumerate().skip(1) {
            *m = Some([0.1, 1e-7, -3.0, 1e22, f64::INFINITY][k % 5] * (k as f64));
        }
        let mut requirements = [None; REQUIREMENTS.len()];
        requirements[0] = Some(true);
        requirements[REQUIREMENTS.len() - 1] = Some(false);
        let ok = RunRecord {
            index: 17,
            grid_point: 3,
            draws: draws.clone(),
            outcome: Ok(RunMeasures { metrics, requirements }),
        };
        let errors = ["", "diverged, at t = 3 s", "a \"quote\"\nand a line"];
        let mut records = vec![ok];
        records.extend(errors.iter().map(|e| RunRecord {
            index: 0,
            grid_point: 0,
            draws: draws.clone(),
            outcome: Err(e.to_string()),
        }));
        for r in &records {
            assert_eq!(r.csv_row(), csv_row_by_fields(r));
            assert_eq!(r.csv_row().lines().count(), 1);
        }
    }

    /// The character-by-character reading `split_csv` replaced (RFC 4180 quoting: a quote opens
    /// a quoted field only at its start, a doubled quote inside is one quote).
    fn split_csv_by_chars(line: &str) -> Vec<String> {
        let mut out = Vec::new();
        let mut cur = String::new();
        let mut quoted = false;
        let mut chars = line.chars().peekable();
        while let Some(c) = chars.next() {
            match (c, quoted) {
                ('"', true) if chars.peek() == Some(&'"') => {
                    cur.push('"');
                    chars.next();
                }
                ('"', true) => quoted = false,
                ('"', false) if cur.is_empty() => quoted = true,
                (',', false) => out.push(std::mem::take(&mut cur)),
                (c, _) => cur.push(c),
            }
        }
        out.push(cur);
        out
    }

    #[test]
    fn split_csv_reads_every_short_line_as_the_character_reading_does() {
        // every line of up to 8 characters over `a`, `,`, `"` and `é` (two bytes in UTF-8)
        let alphabet = ['a', ',', '"', '\u{e9}'];
        let mut n = 0;
        for len in 0..=8u32 {
            for k in 0..alphabet.len().pow(len) {
                let line: String = (0..len).map(|i| alphabet[k / alphabet.len().pow(i) % alphabet.len()]).collect();
                assert_eq!(split_csv(&line), split_csv_by_chars(&line), "{line:?}");
                n += 1;
            }
        }
        assert_eq!(n, (0..=8).map(|l| 4usize.pow(l)).sum::<usize>());
    }

    #[test]
    fn csv_fields_round_trip() {
        for s in ["plain", "a,b", "say \"hi\"", "allocation.weights.\"V1.lat\"", ""] {
            let line = [csv_field(s), csv_field("x")].join(",");
            assert_eq!(split_csv(&line), vec![s.to_string(), "x".to_string()], "{s}");
        }
        for x in [0.1, 1.0 / 3.0, 1e-300, 12000.0, -2.5e17] {
            assert_eq!(number(x).parse::<f64>().unwrap(), x);
        }
    }

    #[test]
    fn an_error_row_fails_and_says_so() {
        let r = RunRecord {
            index: 4,
            grid_point: 0,
            draws: vec![DrawValue::Number(0.5)],
            outcome: Err("diverged, at t = 3 s".into()),
        };
        let row = r.csv_row();
        let f = split_csv(row.trim_end());
        assert_eq!(f.len(), 2 + 1 + METRICS.len() + REQUIREMENTS.len() + 3);
        assert_eq!(&f[f.len() - 3..], ["0", "error", "diverged, at t = 3 s"]);
    }
}
