//! `hauv trajectory WAYPOINTS.json [--dt DT] [--out FILE.csv] [--force]`: the minimum-snap
//! trajectory through waypoints, sampled to CSV, with a feasibility summary.
//!
//! Input JSON keys:
//! - `times` (s): N strictly increasing waypoint times, N >= 2;
//! - `values`: N numbers (one axis) or N lists of d numbers (d axes);
//! - `rest_at` (optional, s): waypoint times where the trajectory stops (v = a = j = 0);
//! - `names` (optional): d axis names (default `q0, q1, ...`);
//! - `query_times` (optional, s): the exact output times, each within `[times[0], times[N-1]]`;
//!   otherwise every DT from the first time, plus the last time.
//!
//! At a stop time the piece that starts there is used (right-continuous). CSV columns: `t`, then
//! per axis `<name>, <name>_v, <name>_a, <name>_j, <name>_s` (value and its first four time
//! derivatives).

use std::cell::RefCell;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::de::{DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};

use crate::base::error::{ConfigError, Error};
use crate::guidance::GuidanceError;
use crate::guidance::peaks;
use crate::guidance::spline::MAX_DERIV;
use crate::guidance::trajectory::Trajectory;

/// Arguments of `hauv trajectory`.
#[derive(Debug, Clone, clap::Args)]
#[command(
    after_help = "Example:\n  echo '{\"times\": [0, 10, 20, 30], \"values\": [[0, 0], [0, 2], [4, 2], [4, 0]], \"rest_at\": [10, 20], \"names\": [\"x\", \"z\"]}' > mission.json\n  hauv trajectory mission.json --dt 0.01 --out mission.csv"
)]
pub struct TrajectoryArgs {
    /// Waypoints JSON file (keys `times`, `values`, optional `rest_at`, `names`, `query_times`).
    pub waypoints: PathBuf,
    /// Output step in seconds when the file has no `query_times` (a negative value is refused
    /// with its reason, not taken for a flag).
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    pub dt: f64,
    /// Write the CSV to this file (atomically) instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Allow overwriting an existing --out file.
    #[arg(long)]
    pub force: bool,
    /// Largest waypoint file read, MiB (only regular files are read).
    #[arg(long, default_value_t = 256)]
    pub max_input_mb: u64,
}

/// Parsed contents of a waypoints file, column by column (no per-row allocation).
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// Waypoint times, s.
    pub times: Vec<f64>,
    /// One column per axis, each with one value per row of `values` (units of the axis).
    pub columns: Vec<Vec<f64>>,
    /// Number of rows of `values` (entries of the JSON list).
    pub rows: usize,
    /// Stop times, s.
    pub rest_at: Vec<f64>,
    /// Axis names as given (possibly empty).
    pub names: Vec<String>,
    /// Output times, s, when given.
    pub query_times: Option<Vec<f64>>,
}

/// Largest number of output rows accepted from `--dt` (protects against `--dt 1e-12`).
const MAX_ROWS: f64 = 1e8;

/// Derivative orders written per axis: value, v, a, j, s.
const CSV_ORDERS: usize = 5;

fn cfg(file: &Path, key: impl Into<String>, reason: impl Into<String>) -> Error {
    Error::Config(ConfigError::new(file, key, reason))
}

/// What went wrong inside the typed deserializer, said in the file's terms. serde's error can
/// only carry a message; the visitors leave the key and the reason here instead, and the
/// message of the serde error they return is not shown.
#[derive(Debug, Default)]
struct Problem {
    /// `(key, reason)` of the first problem.
    found: RefCell<Option<(String, String)>>,
    /// The JSON value met where a number or a string was expected, in words (set by the leaf
    /// visitors, taken by the list that knows the index).
    got: RefCell<Option<String>>,
}

impl Problem {
    fn fail<E: serde::de::Error>(&self, key: String, reason: String) -> E {
        let mut f = self.found.borrow_mut();
        if f.is_none() {
            *f = Some((key, reason));
        }
        E::custom("see the recorded problem")
    }

    fn got<E: serde::de::Error>(&self, what: String) -> E {
        *self.got.borrow_mut() = Some(what);
        E::custom("unexpected type")
    }
}

/// Words for a JSON value met where another kind was expected (`got ...` in messages).
fn shown_str(v: &str) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "a string".into())
}

/// Implements the visitor methods of the listed JSON kinds, each failing with `$body`, where
/// `$s` is the visitor and `$got` the value met, in words.
macro_rules! refuse {
    (|$s:ident, $got:ident| $body:expr; $($kind:ident)*) => { $( refuse!(@one $kind |$s, $got| $body); )* };
    (@one number |$s:ident, $got:ident| $body:expr) => {
        fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Self::Value, E> {
            let ($s, $got) = (self, v.to_string());
            Err($body)
        }
        fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Self::Value, E> {
            let ($s, $got) = (self, v.to_string());
            Err($body)
        }
        fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Self::Value, E> {
            let ($s, $got) = (self, v.to_string());
            Err($body)
        }
    };
    (@one string |$s:ident, $got:ident| $body:expr) => {
        fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
            let ($s, $got) = (self, shown_str(v));
            Err($body)
        }
    };
    (@one other |$s:ident, $got:ident| $body:expr) => {
        fn visit_bool<E: serde::de::Error>(self, v: bool) -> Result<Self::Value, E> {
            let ($s, $got) = (self, v.to_string());
            Err($body)
        }
        fn visit_unit<E: serde::de::Error>(self) -> Result<Self::Value, E> {
            let ($s, $got) = (self, String::from("null"));
            Err($body)
        }
    };
    (@one object |$s:ident, $got:ident| $body:expr) => {
        fn visit_map<A: MapAccess<'de>>(self, _: A) -> Result<Self::Value, A::Error> {
            let ($s, $got) = (self, String::from("an object"));
            Err($body)
        }
    };
    (@one list |$s:ident, $got:ident| $body:expr) => {
        fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<Self::Value, A::Error> {
            let ($s, $got) = (self, String::from("a list"));
            Err($body)
        }
    };
}

/// One JSON number (integer or not) as `f64`, as `serde_json::Value::as_f64` converts it.
struct Number<'p>(&'p Problem);

impl<'de> Visitor<'de> for Number<'_> {
    type Value = f64;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a number")
    }
    fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<f64, E> {
        Ok(v as f64)
    }
    fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<f64, E> {
        Ok(v as f64)
    }
    fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<f64, E> {
        Ok(v)
    }
    refuse!(|s, got| s.0.got(got); string other object list);
}

impl<'de> DeserializeSeed<'de> for Number<'_> {
    type Value = f64;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<f64, D::Error> {
        d.deserialize_any(self)
    }
}

/// One JSON string.
struct Text<'p>(&'p Problem);

impl<'de> Visitor<'de> for Text<'_> {
    type Value = String;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a string")
    }
    fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<String, E> {
        Ok(v.to_owned())
    }
    refuse!(|s, got| s.0.got(got); number other object list);
}

impl<'de> DeserializeSeed<'de> for Text<'_> {
    type Value = String;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<String, D::Error> {
        d.deserialize_any(self)
    }
}

/// Reads the elements of a JSON list one by one with `seed(i)`; an element of the wrong kind is
/// the recorded problem `key[i]: must be <what>, got <value>`.
fn each<'de, A, S, T>(
    seq: &mut A,
    problem: &Problem,
    key: &str,
    what: &str,
    mut seed: impl FnMut(usize) -> S,
    mut take: impl FnMut(T),
) -> Result<usize, A::Error>
where
    A: SeqAccess<'de>,
    S: DeserializeSeed<'de, Value = T>,
{
    let mut i = 0;
    loop {
        match seq.next_element_seed(seed(i)) {
            Ok(Some(v)) => take(v),
            Ok(None) => return Ok(i),
            Err(e) => {
                return Err(match problem.got.borrow_mut().take() {
                    Some(got) => problem.fail(format!("{key}[{i}]"), format!("must be {what}, got {got}")),
                    None => e,
                });
            }
        }
        i += 1;
    }
}

/// A JSON list of numbers (`key` names it in messages).
struct Numbers<'p> {
    problem: &'p Problem,
    key: &'static str,
}

impl<'de> Visitor<'de> for Numbers<'_> {
    type Value = Vec<f64>;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a list of numbers")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<f64>, A::Error> {
        let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0));
        each(&mut seq, self.problem, self.key, "a number", |_| Number(self.problem), |x| out.push(x))?;
        Ok(out)
    }
    refuse!(|s, _got| s.problem.fail(s.key.into(), "must be a list of numbers".into()); number string other object);
}

impl<'de> DeserializeSeed<'de> for Numbers<'_> {
    type Value = Vec<f64>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Vec<f64>, D::Error> {
        d.deserialize_any(self)
    }
}

/// A JSON list of strings (`names`).
struct Names<'p>(&'p Problem);

impl<'de> Visitor<'de> for Names<'_> {
    type Value = Vec<String>;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a list of strings")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<String>, A::Error> {
        let mut out = Vec::new();
        each(&mut seq, self.0, "names", "a string", |_| Text(self.0), |x| out.push(x))?;
        Ok(out)
    }
    refuse!(|s, _got| s.0.fail("names".into(), "must be a list of strings".into()); number string other object);
}

impl<'de> DeserializeSeed<'de> for Names<'_> {
    type Value = Vec<String>;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Vec<String>, D::Error> {
        d.deserialize_any(self)
    }
}

/// How the entries of `values` look, decided by the first one.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape {
    /// No entry read yet.
    Unknown,
    /// Numbers: one axis.
    Scalar,
    /// Lists of d numbers: d axes.
    List,
}

/// One entry of `values`, appended to the columns (created by the first entry). A list whose
/// length differs from the first one's is refused as [`GuidanceError::RaggedValues`] says.
struct Row<'a> {
    problem: &'a Problem,
    columns: &'a mut Vec<Vec<f64>>,
    shape: Shape,
    row: usize,
    capacity: usize,
}

impl Row<'_> {
    fn number<E: serde::de::Error>(self, x: f64) -> Result<Shape, E> {
        match self.shape {
            Shape::Unknown => {
                let mut c = Vec::with_capacity(self.capacity);
                c.push(x);
                self.columns.push(c);
            }
            Shape::Scalar => self.columns[0].push(x),
            Shape::List => return Err(self.problem.got(x.to_string())),
        }
        Ok(Shape::Scalar)
    }
}

impl<'de> Visitor<'de> for Row<'_> {
    type Value = Shape;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a number or a list of numbers")
    }
    fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Shape, E> {
        self.number(v as f64)
    }
    fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Shape, E> {
        self.number(v as f64)
    }
    fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Shape, E> {
        self.number(v)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Shape, A::Error> {
        if self.shape == Shape::Scalar {
            return Err(self.problem.got("a list".into()));
        }
        let key = format!("values[{}]", self.row);
        let first = self.shape == Shape::Unknown;
        let expected = self.columns.len();
        let (problem, columns, capacity) = (self.problem, self.columns, self.capacity);
        let mut j = 0;
        let found = each(
            &mut seq,
            problem,
            &key,
            "a number",
            |_| Number(problem),
            |x| {
                if first {
                    let mut c = Vec::with_capacity(capacity);
                    c.push(x);
                    columns.push(c);
                } else if let Some(c) = columns.get_mut(j) {
                    c.push(x);
                }
                j += 1;
            },
        )?;
        if !first && found != expected {
            let e = GuidanceError::RaggedValues { index: self.row, expected, found };
            return Err(problem.fail(key, e.to_string()));
        }
        Ok(Shape::List)
    }
    refuse!(|s, got| s.problem.got(got); string other object);
}

impl<'de> DeserializeSeed<'de> for Row<'_> {
    type Value = Shape;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Shape, D::Error> {
        d.deserialize_any(self)
    }
}

/// The `values` list: N numbers (one axis) or N lists of d numbers (d axes), decided by the
/// first entry, read straight into one column per axis. Gives the columns and the number of
/// entries.
struct Values<'p>(&'p Problem);

impl<'de> Visitor<'de> for Values<'_> {
    type Value = (Vec<Vec<f64>>, usize);
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a list")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let problem = self.0;
        let capacity = seq.size_hint().unwrap_or(0).max(1);
        let mut columns = Vec::new();
        let mut shape = Shape::Unknown;
        let mut row = 0;
        loop {
            let seed = Row { problem, columns: &mut columns, shape, row, capacity };
            match seq.next_element_seed(seed) {
                Ok(Some(s)) => shape = s,
                Ok(None) => return Ok((columns, row)),
                Err(e) => {
                    let Some(got) = problem.got.borrow_mut().take() else { return Err(e) };
                    let reason = match shape {
                        Shape::Scalar => format!("must be a number like values[0], got {got}"),
                        Shape::Unknown | Shape::List => "must be a list of numbers".to_string(),
                    };
                    return Err(problem.fail(format!("values[{row}]"), reason));
                }
            }
            row += 1;
        }
    }
    refuse!(|s, _got| s.0.fail("values".into(), "must be a list".into()); number string other object);
}

impl<'de> DeserializeSeed<'de> for Values<'_> {
    type Value = (Vec<Vec<f64>>, usize);
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

/// The top-level object.
struct Top<'p>(&'p Problem);

/// Keys of a waypoints file.
const KEYS: [&str; 5] = ["times", "values", "rest_at", "names", "query_times"];

impl<'de> Visitor<'de> for Top<'_> {
    type Value = Input;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON object")
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Input, A::Error> {
        let p = self.0;
        let mut times = None;
        let mut values = None;
        let mut rest_at = None;
        let mut names = None;
        let mut query_times = None;
        while let Some(k) = map.next_key::<std::borrow::Cow<'de, str>>()? {
            let seen = match k.as_ref() {
                "times" => times.replace(map.next_value_seed(Numbers { problem: p, key: "times" })?).is_some(),
                "values" => values.replace(map.next_value_seed(Values(p))?).is_some(),
                "rest_at" => rest_at.replace(map.next_value_seed(Numbers { problem: p, key: "rest_at" })?).is_some(),
                "names" => names.replace(map.next_value_seed(Names(p))?).is_some(),
                "query_times" => {
                    query_times.replace(map.next_value_seed(Numbers { problem: p, key: "query_times" })?).is_some()
                }
                other => {
                    return Err(p.fail(other.to_owned(), format!("unknown key (expected {})", KEYS.join(", "))));
                }
            };
            if seen {
                return Err(p.fail(k.into_owned(), "is given twice".into()));
            }
        }
        let times = times.ok_or_else(|| p.fail("times".into(), "missing".into()))?;
        let (columns, rows) = values.ok_or_else(|| p.fail("values".into(), "missing".into()))?;
        Ok(Input {
            times,
            columns,
            rows,
            rest_at: rest_at.unwrap_or_default(),
            names: names.unwrap_or_default(),
            query_times,
        })
    }
    refuse!(|s, _got| s.0.fail(String::new(), "top level must be a JSON object".into()); number string other list);
}

/// Parses the JSON text of a waypoints file straight into typed vectors (serde visitors, no
/// intermediate `serde_json::Value`). A problem names its
/// key (`times[3]`, `values[2][1]`, ...) and the line where the reader stopped; invalid JSON
/// says its line.
pub fn parse(file: &Path, text: &str) -> Result<Input, Error> {
    let problem = Problem::default();
    let mut de = serde_json::Deserializer::from_str(text);
    let parsed = de.deserialize_any(Top(&problem)).and_then(|input| de.end().map(|_| input));
    let input = match parsed {
        Ok(input) => input,
        Err(e) => {
            let line = e.line();
            return Err(match problem.found.into_inner() {
                Some((key, reason)) => cfg(file, key, reason),
                None => cfg(file, "", format!("invalid JSON: {e} (NaN and Infinity are not valid JSON numbers)")),
            }
            .map_line(line));
        }
    };
    check_names(file, &input.names)?;
    if input.query_times.as_ref().is_some_and(Vec::is_empty) {
        return Err(cfg(file, "query_times", "is empty (omit the key to sample on the --dt grid)"));
    }
    Ok(input)
}

/// Longest axis name accepted, characters.
const MAX_NAME_CHARS: usize = 64;

/// CSV column suffixes written per axis (value, v, a, j, s).
const COLUMN_SUFFIXES: [&str; CSV_ORDERS] = ["", "_v", "_a", "_j", "_s"];

/// Axis names become CSV column names: each must be 1..=64 printable characters without a
/// comma, quote or whitespace other than a plain space, and no two generated columns (nor `t`)
/// may coincide.
fn check_names(file: &Path, names: &[String]) -> Result<(), Error> {
    let mut columns: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    for (i, n) in names.iter().enumerate() {
        let key = format!("names[{i}]");
        let shown = crate::base::message::shorten(&n.escape_debug().to_string());
        if n.is_empty() || n.chars().count() > MAX_NAME_CHARS {
            return Err(cfg(
                file,
                key,
                format!("must have 1 to {MAX_NAME_CHARS} characters, got {}", n.chars().count()),
            ));
        }
        if let Some(c) = n
            .chars()
            .find(|&c| c == ',' || c == '"' || c == '\'' || (c.is_control()) || (c.is_whitespace() && c != ' '))
        {
            return Err(cfg(
                file,
                key,
                format!("`{shown}` contains {c:?}; a CSV column name may not hold a comma, quote, tab or line break"),
            ));
        }
        if n.trim() != n {
            return Err(cfg(file, key, format!("`{shown}` has leading or trailing spaces")));
        }
        for suffix in COLUMN_SUFFIXES {
            let col = format!("{n}{suffix}");
            if col == "t" {
                return Err(cfg(file, key, "`t` is the time column; choose another axis name"));
            }
            if let Some(j) = columns.insert(col.clone(), i) {
                return Err(cfg(
                    file,
                    key,
                    format!(
                        "gives the column `{}`, which names[{j}] already gives",
                        crate::base::message::shorten(&col)
                    ),
                ));
            }
        }
    }
    Ok(())
}

trait MapLine {
    fn map_line(self, line: usize) -> Self;
}

impl MapLine for Error {
    fn map_line(self, line: usize) -> Self {
        match self {
            Error::Config(c) => Error::Config(c.at_line(Some(line))),
            e => e,
        }
    }
}

/// Maps a guidance error to a config error naming the JSON key; `names` (the file's, possibly
/// empty) name the axis of a value too large to represent.
fn guidance_err(file: &Path, names: &[String], e: GuidanceError) -> Error {
    if let GuidanceError::TooLarge { axis: Some(a), .. } = &e {
        let name = names.get(*a).cloned().unwrap_or_else(|| format!("q{a}"));
        let mut unnamed = e.clone();
        if let GuidanceError::TooLarge { axis, .. } = &mut unnamed {
            *axis = None;
        }
        return cfg(file, "values", format!("axis `{name}`, {unnamed}"));
    }
    let key = match &e {
        GuidanceError::TooFewWaypoints { .. } => "times".to_string(),
        GuidanceError::TimesNotIncreasing { index, .. } => format!("times[{index}]"),
        GuidanceError::NonFinite { what, index, .. } => format!("{what}[{index}]"),
        GuidanceError::LengthMismatch { .. } => "values".to_string(),
        GuidanceError::RaggedValues { index, .. } => format!("values[{index}]"),
        GuidanceError::RestNotWaypoint { index, .. } => format!("rest_at[{index}]"),
        GuidanceError::QueryOutOfRange { index, .. } => format!("query_times[{index}]"),
        GuidanceError::TooLarge { .. } => "values".to_string(),
        _ => String::new(),
    };
    cfg(file, key, e.to_string())
}

/// Output times: the file's `query_times` (validated) or the `dt` grid plus the last time.
pub fn output_times(file: &Path, input: &Input, traj: &Trajectory, dt: f64) -> Result<Vec<f64>, Error> {
    let (t0, t1) = (traj.start(), traj.end());
    if let Some(q) = &input.query_times {
        check_query_times(file, &input.names, traj, q)?;
        return Ok(q.clone());
    }
    if !dt.is_finite() || dt <= 0.0 {
        return Err(Error::Refused(format!("--dt must be a positive number of seconds, got {dt}")));
    }
    let steps = ((t1 - t0) / dt).floor();
    if steps > MAX_ROWS {
        return Err(Error::Refused(format!(
            "--dt {dt} s over {} s would give {steps:.0} rows (limit {MAX_ROWS:.0}); use a larger --dt",
            t1 - t0
        )));
    }
    let n = steps as usize;
    let mut out: Vec<f64> = (0..=n).map(|k| t0 + k as f64 * dt).filter(|&t| t <= t1).collect();
    // The end time is always the last row; a grid point within 1e-9 of the span (or of dt,
    // whichever is smaller) of it is that row already.
    if out.last().is_none_or(|&t| t1 - t > 1e-9 * dt.min(t1 - t0)) {
        out.push(t1);
    }
    Ok(out)
}

/// Checks query times `q` (s) against `traj`'s span as `query_times` of the file `file` (axis
/// names `names`, for the message): the first that is not finite or lies outside is refused with
/// its index.
pub fn check_query_times(file: &Path, names: &[String], traj: &Trajectory, q: &[f64]) -> Result<(), Error> {
    let (t0, t1) = (traj.start(), traj.end());
    for (i, &t) in q.iter().enumerate() {
        crate::guidance::spline::check_query(i, t, t0, t1).map_err(|e| guidance_err(file, names, e))?;
    }
    Ok(())
}

/// The trajectory of a parsed file, and its axis names (the file's, or `q0, q1, ...`).
pub fn build(file: &Path, input: &Input) -> Result<(Trajectory, Vec<String>), Error> {
    build_from(file, &input.names, &input.times, &input.columns, input.rows, &input.rest_at)
}

/// [`build`] on borrowed data (e.g. numpy arrays): waypoint `times` (s), one column per axis of
/// `rows` values each, stops `rest_at` (s), axis `names` (possibly empty); the errors of `build`.
pub fn build_from<C: AsRef<[f64]>>(
    file: &Path,
    names: &[String],
    times: &[f64],
    columns: &[C],
    rows: usize,
    rest_at: &[f64],
) -> Result<(Trajectory, Vec<String>), Error> {
    let err = |e| guidance_err(file, names, e);
    crate::guidance::spline::check_times(times).map_err(err)?;
    if rows != times.len() {
        return Err(err(GuidanceError::LengthMismatch { times: times.len(), values: rows }));
    }
    let traj = Trajectory::from_columns(times, columns, rest_at).map_err(err)?;
    let d = traj.dims();
    let names: Vec<String> = if names.is_empty() {
        (0..d).map(|i| format!("q{i}")).collect()
    } else if names.len() != d {
        return Err(cfg(file, "names", format!("has {} names but values have {d} axes", names.len())));
    } else {
        names.to_vec()
    };
    Ok((traj, names))
}

/// Writes the CSV to `w`: the header, then one row per time of `times` (s), streamed: the rows
/// are formatted into one reused buffer, handed to `w` every [`CSV_CHUNK`] bytes (no whole-file
/// string). Numbers are in shortest round-trip form, exactly as `format!("{v}")` prints them
/// ([`number::push`]).
pub fn write_csv(w: &mut impl Write, names: &[String], traj: &Trajectory, times: &[f64]) -> std::io::Result<()> {
    let mut buf = Vec::with_capacity(CSV_CHUNK + 4096);
    buf.push(b't');
    for n in names {
        for suffix in COLUMN_SUFFIXES {
            buf.push(b',');
            buf.extend_from_slice(n.as_bytes());
            buf.extend_from_slice(suffix.as_bytes());
        }
    }
    buf.push(b'\n');
    let mut sampler = traj.sampler();
    let mut d = vec![[0.0; MAX_DERIV + 1]; traj.dims()];
    for &t in times {
        sampler.eval_into(t, &mut d);
        number::push(&mut buf, t);
        for axis in &d {
            for &v in &axis[..CSV_ORDERS] {
                buf.push(b',');
                number::push(&mut buf, v);
            }
        }
        buf.push(b'\n');
        if buf.len() >= CSV_CHUNK {
            w.write_all(&buf)?;
            buf.clear();
        }
    }
    w.write_all(&buf)?;
    w.flush()
}

/// Bytes of CSV text formatted before they are handed to the writer.
pub const CSV_CHUNK: usize = 1 << 18;

/// Shortest round-trip decimal text of an `f64`, byte for byte what `format!("{v}")` gives
/// (plain decimal notation, no exponent, `-0` for negative zero), about 4 times faster.
///
/// The digits come from the Schubfach-based formatter behind `serde_json` (the `zmij` crate,
/// reached through `serde_json::ser::Formatter::write_f64`), which prints the same shortest
/// digits as the standard library except on an exact tie between two shortest candidates:
/// it rounds the tie to even, the standard library away from zero (e.g.
/// 0.75202178955078125 prints as `...812` against `...813`). A tie needs a value whose exact
/// decimal expansion has at most 18 significant digits, so such values ([`number::tie_possible`])
/// and non-finite ones go through `format!`; the unit tests compare both on random bit patterns
/// of every binary exponent.
pub mod number {
    use serde_json::ser::{CompactFormatter, Formatter};

    /// Appends the text of `v` to `out` (see the module doc).
    #[inline]
    pub fn push(out: &mut Vec<u8>, v: f64) {
        if !v.is_finite() || tie_possible(v) {
            std_push(out, v);
            return;
        }
        let start = out.len();
        if CompactFormatter.write_f64(out, v).is_err() {
            out.truncate(start);
            std_push(out, v);
            return;
        }
        let s = &out[start..];
        // an exponent (`e+16`, `e-7`, `e-324`) sits in the last 5 bytes
        let exponent = s[s.len().saturating_sub(5)..].contains(&b'e');
        // common case: plain notation with a fractional part, identical to the standard form
        if !exponent && !s.ends_with(b".0") {
            return;
        }
        let mut tmp = [0u8; 40];
        let n = s.len().min(tmp.len());
        tmp[..n].copy_from_slice(&s[..n]);
        out.truncate(start);
        replain(out, &tmp[..n]);
    }

    /// The standard library's text of `v`.
    fn std_push(out: &mut Vec<u8>, v: f64) {
        use std::io::Write as _;
        // writing into a Vec cannot fail
        let _ = write!(out, "{v}");
    }

    /// Rewrites `s` (`-1.5e-7`, `1e+16`, `500.0`, ...) in plain notation into `out`.
    fn replain(out: &mut Vec<u8>, s: &[u8]) {
        let (negative, s) = match s.split_first() {
            Some((b'-', rest)) => (true, rest),
            _ => (false, s),
        };
        let (mantissa, exp) = match s.iter().position(|&c| c == b'e') {
            Some(p) => {
                let e = std::str::from_utf8(&s[p + 1..]).ok().and_then(|e| e.parse::<i32>().ok()).unwrap_or(0);
                (&s[..p], e)
            }
            None => (s, 0),
        };
        // digits without the point; `point` = digits before the decimal point
        let mut digits = [0u8; 40];
        let mut nd = 0;
        let mut point = mantissa.len() as i32;
        for (i, &c) in mantissa.iter().enumerate() {
            if c == b'.' {
                point = i as i32;
            } else if nd < digits.len() {
                digits[nd] = c;
                nd += 1;
            }
        }
        point += exp;
        let mut start = 0;
        while start + 1 < nd && digits[start] == b'0' {
            start += 1;
            point -= 1;
        }
        let mut end = nd;
        while end > start + 1 && digits[end - 1] == b'0' {
            end -= 1;
        }
        let d = &digits[start..end];
        if negative {
            out.push(b'-');
        }
        if d == b"0" {
            out.push(b'0');
            return;
        }
        let len = d.len() as i32;
        if point <= 0 {
            out.extend_from_slice(b"0.");
            out.resize(out.len() + (-point) as usize, b'0');
            out.extend_from_slice(d);
        } else if point >= len {
            out.extend_from_slice(d);
            out.resize(out.len() + (point - len) as usize, b'0');
        } else {
            out.extend_from_slice(&d[..point as usize]);
            out.push(b'.');
            out.extend_from_slice(&d[point as usize..]);
        }
    }

    /// Whether the exact decimal expansion of `v` may have at most 18 significant digits (then
    /// the two formatters may round a tie differently). `v = m 2^e` with `m` odd: an integer
    /// below 2^53 prints exactly (no tie); a larger one may tie. Otherwise the expansion has
    /// `digits(m 5^-e) > (bits(m) - 1) log10 2 + (-e) log10 5` digits; when that bound exceeds
    /// 18.1 no tie is possible.
    #[inline]
    pub fn tie_possible(v: f64) -> bool {
        let bits = v.to_bits();
        let biased = ((bits >> 52) & 0x7ff) as i64;
        let frac = bits & ((1u64 << 52) - 1);
        let (m, e) = if biased == 0 { (frac, -1074) } else { (frac | (1u64 << 52), biased - 1075) };
        if m == 0 {
            return false;
        }
        let tz = m.trailing_zeros();
        let e_odd = e + i64::from(tz);
        if e_odd >= 0 {
            return v.abs() >= 9_007_199_254_740_992.0;
        }
        let bits_odd = i64::from(64 - (m >> tz).leading_zeros());
        // in 1e-5 digits: log10 2 = 0.30103, log10 5 = 0.69897
        (bits_odd - 1) * 30_103 + (-e_odd) * 69_897 <= 1_810_000
    }
}

/// Runs `hauv trajectory`.
pub fn execute(args: &TrajectoryArgs) -> Result<(), Error> {
    let file = &args.waypoints;
    if let Some(out) = &args.out
        && let Ok(m) = std::fs::symlink_metadata(out)
    {
        if !m.file_type().is_file() {
            return Err(Error::Refused(format!(
                "--out {}: exists and is not a regular file (a symlink, folder or device is never replaced)",
                out.display()
            )));
        }
        if !args.force {
            return Err(Error::Refused(format!("{} exists; pass --force to overwrite it", out.display())));
        }
    }
    let limit = args.max_input_mb.saturating_mul(1 << 20);
    let text = crate::base::error::read_input(file, limit).map_err(|r| {
        Error::Config(crate::base::error::ConfigError::new(file, "", format!("cannot read the file: {r}")))
    })?;
    let input = parse(file, &text)?;
    drop(text);
    let (traj, names) = build(file, &input)?;
    let times = output_times(file, &input, &traj, args.dt)?;
    // exact peaks of every piece (real roots of the next derivative), not a sampled grid
    let peaks = peaks::peaks(&traj).map_err(|e| guidance_err(file, &names, e))?;
    // Every number written must be finite: refuse before any output rather than print NaN.
    traj.check_samples(&times, CSV_ORDERS - 1).map_err(|e| guidance_err(file, &names, e))?;
    let mut summary = String::from("feasibility summary (peak absolute values):\n");
    for p in &peaks {
        summary.push_str(&format!(
            "  {}: |v| {:.6e} at t = {:.4} s, |a| {:.6e} at t = {:.4} s, |j| {:.6e} at t = {:.4} s\n",
            names[p.axis], p.vel.value, p.vel.time, p.acc.value, p.acc.time, p.jerk.value, p.jerk.time
        ));
    }
    match &args.out {
        None => {
            let stdout = std::io::stdout();
            let mut w = std::io::BufWriter::new(stdout.lock());
            match write_csv(&mut w, &names, &traj, &times).and_then(|_| std::io::Write::flush(&mut w)) {
                // the reader went away (e.g. `| head`): not an error of ours
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(()),
                r => r.map_err(|e| Error::io("<stdout>", e))?,
            }
            crate::cli::write_stderr(&summary);
        }
        Some(out) => {
            // a fresh random temporary beside the destination (O_EXCL), renamed into place; it is
            // removed on error (drop) and on SIGINT/SIGTERM
            crate::output::files::cleanup_on_signals()?;
            let dir = match out.parent() {
                Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                _ => PathBuf::from("."),
            };
            let mut b = tempfile::Builder::new();
            #[cfg(unix)]
            b.permissions(crate::output::files::result_permissions());
            let tmp = b.prefix(".hauv-trajectory-").suffix(".tmp").tempfile_in(&dir).map_err(|e| Error::io(out, e))?;
            let tmp_path = tmp.path().to_path_buf();
            crate::output::files::register(&tmp_path);
            // written through the plain file: the temporary's own writer adds its name to errors
            let mut w = std::io::BufWriter::new(tmp.as_file());
            write_csv(&mut w, &names, &traj, &times)
                .and_then(|_| std::io::Write::flush(&mut w))
                .map_err(|e| Error::io(out, e))?;
            drop(w);
            let persisted = tmp.persist(out).map_err(|e| Error::io(out, e.error));
            crate::output::files::unregister(&tmp_path);
            persisted?;
            crate::cli::write_stdout(&format!("{summary}wrote {} rows to {}\n", times.len(), out.display()));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::number;

    fn fast(v: f64) -> String {
        let mut b = Vec::new();
        number::push(&mut b, v);
        String::from_utf8(b).unwrap()
    }

    /// Random bit patterns of every binary exponent (full and few-bit mantissas, where ties
    /// live), special values and the values of a CSV: byte for byte `format!("{v}")`.
    #[test]
    fn numbers_print_as_the_standard_library_does() {
        let mut state: u64 = 0x2545_F491_4F6C_DD1D;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut fast_path = 0usize;
        for biased in 0u64..2047 {
            for k in 0..64 {
                let r = next();
                let mut mant = r & ((1u64 << 52) - 1);
                if k % 2 == 0 {
                    mant &= !((1u64 << (r % 52)) - 1);
                }
                for sign in [0, 1u64 << 63] {
                    let v = f64::from_bits(sign | (biased << 52) | mant);
                    assert_eq!(fast(v), format!("{v}"), "bits {:#x}", v.to_bits());
                    fast_path += usize::from(!number::tie_possible(v));
                }
            }
        }
        for v in [0.0, -0.0, 1.0, -1.0, 0.1, 1e15, 1e16, 1e-5, 1e-7, 5e-324, f64::MAX, f64::MIN_POSITIVE, 0.4375] {
            assert_eq!(fast(v), format!("{v}"));
        }
        // the fast path is taken for most values (not everything through format!)
        assert!(fast_path > 2047 * 64, "{fast_path}");
        for k in 0..200_000u64 {
            let v = (next() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let t = k as f64 * 0.01;
            for x in [v, v * 1e3, v * 1e9, v * 1e-6, t] {
                assert_eq!(fast(x), format!("{x}"));
            }
        }
    }

    /// The tie guard is needed: without it the two formatters differ (the test above could not
    /// fail otherwise).
    #[test]
    fn a_tie_is_caught_by_the_guard() {
        // 0.75202178955078125 exactly: the midpoint of two 16-digit decimals
        let v: f64 = "0.75202178955078125".parse().unwrap();
        assert!(number::tie_possible(v));
        let mut buf = [0u8; 40];
        let mut w: &mut [u8] = &mut buf;
        serde_json::ser::Formatter::write_f64(&mut serde_json::ser::CompactFormatter, &mut w, v).unwrap();
        let n = 40 - w.len();
        assert_ne!(&buf[..n], format!("{v}").as_bytes(), "the tie rounds differently");
        assert_eq!(fast(v), format!("{v}"));
        assert!(!number::tie_possible(0.1) && !number::tie_possible(-6012873065.102926));
    }
}
