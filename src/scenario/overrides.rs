//! Command-line overrides of scenario and parameter-file keys: `--set KEY=VALUE`.
//!
//! `KEY` is the dotted key path of the scenario file, exactly as written there
//! (`control.gains.x.kp`, `simulation.dt`, `mission.waypoints[2]`), or `params.` followed by a
//! key path of the scenario's parameter file (`params.vehicle_models.minerva.mass`); `[i]` picks
//! the `i`-th (0-based) entry of an array. `VALUE` is a TOML value (`12000`, `0.05`, `true`,
//! `[0.0, 0.0, 1.0]`, `"text"`); a bare word that is not a TOML value is taken as a string
//! (`--set name=my-run`).
//!
//! Overrides are applied to the parsed file before its keys are checked, so an override is
//! checked exactly like the same value written in the file: a misspelt key is refused as an
//! unknown key, a wrong type as a wrong type. A path that runs through a value that is not a table
//! (or an array index past its end) is refused here, naming the override.

use std::path::Path;

use crate::base::error::ConfigError;

/// Where an error about an override points: the option, not a file.
pub const SET_OPTION: &str = "--set";

/// One component of a key path.
#[derive(Debug, Clone, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

/// Which file an override applies to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// The scenario file.
    Scenario,
    /// The scenario's parameter file (`body.file`), key paths prefixed with `params.`.
    Params,
}

/// One `--set KEY=VALUE`.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The file it applies to.
    pub target: Target,
    /// The key path as given (with the `params.` prefix when it has one).
    pub key: String,
    segments: Vec<Segment>,
    value: toml::Value,
}

/// The overrides of one command, in the order given (a later one wins over an earlier one).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Overrides {
    list: Vec<Override>,
}

impl Overrides {
    /// Parse `KEY=VALUE` arguments.
    pub fn parse<S: AsRef<str>>(args: &[S]) -> Result<Self, ConfigError> {
        let list = args.iter().map(|a| parse_one(a.as_ref())).collect::<Result<Vec<_>, _>>()?;
        Ok(Self { list })
    }

    /// No override at all.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// The overrides as `KEY=VALUE` texts (values in TOML syntax), for provenance.
    pub fn texts(&self) -> Vec<String> {
        self.list.iter().map(|o| format!("{}={}", o.key, o.value)).collect()
    }

    /// Whether any override applies to `target`.
    pub fn touches(&self, target: Target) -> bool {
        self.list.iter().any(|o| o.target == target)
    }

    /// The overrides for `target` that an error about `key` concerns: those that set `key`, a key
    /// inside it, or a table that holds it (by whole path segments); empty when none does.
    pub fn naming(&self, target: Target, key: &str) -> Vec<&Override> {
        let within = |outer: &str, inner: &str| {
            inner == outer || inner.strip_prefix(outer).is_some_and(|r| r.starts_with('.') || r.starts_with('['))
        };
        self.list
            .iter()
            .filter(|o| o.target == target)
            .filter(|o| {
                let k = o.key.strip_prefix("params.").unwrap_or(&o.key);
                !key.is_empty() && (within(k, key) || within(key, k) || k.ends_with(&format!(".{key}")))
            })
            .collect()
    }

    /// Apply the overrides for `target` to `text` (the file `file`), returning the new text. The
    /// text is re-serialised, so its comments and layout are lost; the result is only parsed.
    pub fn apply(&self, target: Target, file: &Path, text: &str) -> Result<String, ConfigError> {
        let table = self.apply_to_table(target, file, text)?;
        toml::to_string(&table).map_err(|e| {
            ConfigError::new(SET_OPTION, "", format!("cannot write the overridden {}: {e}", file.display()))
        })
    }

    /// [`Self::apply`] as the TOML table the new text would parse to (the same values: the text
    /// writes every float in its shortest round-trip form), without writing the text.
    pub fn apply_to_table(&self, target: Target, file: &Path, text: &str) -> Result<toml::Table, ConfigError> {
        let mut table = parsed_table(file, text)?;
        for o in self.list.iter().filter(|o| o.target == target) {
            set(&mut table, o)?;
        }
        Ok(table)
    }
}

thread_local! {
    /// The last text [`parsed_table`] parsed on this thread, with its table.
    static LAST_TABLE: std::cell::RefCell<Option<(String, toml::Table)>> = const { std::cell::RefCell::new(None) };
}

/// `text` (the file `file`) parsed as a TOML table: a copy of the last parse on this thread when
/// the text is the same (a campaign applies each run's overrides to the same scenario text;
/// parsing is a pure function of the text, and errors are never remembered).
fn parsed_table(file: &Path, text: &str) -> Result<toml::Table, ConfigError> {
    let hit = LAST_TABLE.with_borrow(|last| last.as_ref().filter(|(t, _)| t == text).map(|(_, table)| table.clone()));
    if let Some(table) = hit {
        return Ok(table);
    }
    let table: toml::Table = toml::from_str(text).map_err(|e| crate::scenario::check::toml_error(file, text, &e))?;
    LAST_TABLE.set(Some((text.to_string(), table.clone())));
    Ok(table)
}

/// Most characters of one `--set` argument.
const MAX_OVERRIDE_LEN: usize = 100_000;

fn parse_one(arg: &str) -> Result<Override, ConfigError> {
    let err = |key: &str, reason: String| ConfigError::new(SET_OPTION, key, reason);
    if arg.len() > MAX_OVERRIDE_LEN {
        return Err(err("", format!("an override of {} characters (at most {MAX_OVERRIDE_LEN})", arg.len())));
    }
    let Some((key, value)) = arg.split_once('=') else {
        return Err(err("", format!("`{}` is not KEY=VALUE", crate::base::message::shorten(arg))));
    };
    let key = key.trim();
    let (target, path) = match key.strip_prefix("params.") {
        Some(rest) => (Target::Params, rest),
        None => (Target::Scenario, key),
    };
    let segments = parse_path(path).map_err(|r| err(key, r))?;
    let value = parse_value(value.trim()).map_err(|r| err(key, r))?;
    Ok(Override { target, key: key.to_string(), segments, value })
}

fn parse_path(path: &str) -> Result<Vec<Segment>, String> {
    if path.is_empty() {
        return Err("the key path is empty".into());
    }
    let mut out = Vec::new();
    let mut rest = path;
    loop {
        // one key: bare (letters, digits, `_`, `-`) or quoted ("V1.lat", for names with a dot)
        let (name, after) = if let Some(q) = rest.strip_prefix('"') {
            let close = q.find('"').ok_or_else(|| format!("`{rest}`: a quoted key without its closing `\"`"))?;
            (&q[..close], &q[close + 1..])
        } else {
            let end = rest.find(['.', '[']).unwrap_or(rest.len());
            let name = &rest[..end];
            if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
                return Err(format!(
                    "`{name}` is not a key (letters, digits, `_` and `-`, or a quoted \"key\", then optional [index])"
                ));
            }
            (name, &rest[end..])
        };
        if name.is_empty() {
            return Err(format!("`{path}`: an empty key"));
        }
        out.push(Segment::Key(name.to_string()));
        rest = after;
        while let Some(r) = rest.strip_prefix('[') {
            let close = r.find(']').ok_or_else(|| format!("`{path}`: `[` without `]`"))?;
            let idx = r[..close]
                .parse::<usize>()
                .map_err(|_| format!("`{path}`: `{}` is not an index (0, 1, ...)", &r[..close]))?;
            out.push(Segment::Index(idx));
            rest = &r[close + 1..];
        }
        if rest.is_empty() {
            return Ok(out);
        }
        rest =
            rest.strip_prefix('.').ok_or_else(|| format!("`{path}`: unexpected `{rest}` after a key or an index"))?;
        if rest.is_empty() {
            return Err(format!("`{path}`: a path cannot end with `.`"));
        }
    }
}

fn parse_value(text: &str) -> Result<toml::Value, String> {
    if text.is_empty() {
        return Err("the value is empty".into());
    }
    match toml::from_str::<toml::Table>(&format!("v = {text}")) {
        Ok(mut t) => t.remove("v").ok_or_else(|| "the value is empty".into()),
        // a bare word that is no TOML value is a string (`--set name=my-run`); anything with TOML
        // punctuation that does not parse is a mistake, not a string
        Err(e) if text.chars().any(|c| "[]{}\"'=,".contains(c)) => {
            Err(format!("`{}` is not a TOML value: {}", crate::base::message::shorten(text), e.message()))
        }
        Err(_) => Ok(toml::Value::String(text.to_string())),
    }
}

fn set(table: &mut toml::Table, o: &Override) -> Result<(), ConfigError> {
    let mut root = toml::Value::Table(std::mem::take(table));
    let result = set_value(&mut root, &o.segments, "", o);
    if let toml::Value::Table(t) = root {
        *table = t;
    }
    result
}

/// Set `o.value` at `segs` below `at` (reached through `walked`).
fn set_value(at: &mut toml::Value, segs: &[Segment], walked: &str, o: &Override) -> Result<(), ConfigError> {
    let err = |reason: String| ConfigError::new(SET_OPTION, o.key.clone(), reason);
    let Some((seg, rest)) = segs.split_first() else {
        // a parameter record `{ value = ..., unit, status, source }` keeps its unit and source:
        // only the value changes, and a note says so
        if let toml::Value::Table(record) = at
            && record.contains_key("value")
            && !o.value.is_table()
        {
            let was = record.get("value").map(|v| v.to_string()).unwrap_or_default();
            record.insert("value".into(), o.value.clone());
            record.insert("note".into(), toml::Value::String(format!("set by --set (the file has {was})")));
            return Ok(());
        }
        *at = o.value.clone();
        return Ok(());
    };
    match (seg, at) {
        (Segment::Key(k), toml::Value::Table(t)) => {
            let here = join(walked, k);
            if !t.contains_key(k) {
                if matches!(rest.first(), Some(Segment::Index(_))) {
                    return Err(err(format!("`{here}` is not in the file: there is no array to index")));
                }
                t.insert(k.clone(), toml::Value::Table(toml::Table::new()));
            }
            match t.get_mut(k) {
                Some(v) => set_value(v, rest, &here, o),
                None => Err(err(format!("`{here}` could not be created"))),
            }
        }
        (Segment::Index(j), toml::Value::Array(a)) => {
            let len = a.len();
            match a.get_mut(*j) {
                Some(v) => set_value(v, rest, &format!("{walked}[{j}]"), o),
                None => Err(err(format!("index {j} past the end of `{walked}` ({len} entries)"))),
            }
        }
        (Segment::Key(k), other) => {
            Err(err(format!("`{walked}` is {}, not a table: it has no key `{k}`", a_type(other))))
        }
        (Segment::Index(j), other) => {
            Err(err(format!("`{walked}` is {}, not an array: it has no entry [{j}]", a_type(other))))
        }
    }
}

/// `a float`, `an integer`, `an array`, ...
fn a_type(v: &toml::Value) -> String {
    let t = v.type_str();
    if t.starts_with(['a', 'e', 'i', 'o', 'u']) { format!("an {t}") } else { format!("a {t}") }
}

fn join(a: &str, b: &str) -> String {
    if a.is_empty() { b.to_string() } else { format!("{a}.{b}") }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn apply(text: &str, args: &[&str]) -> Result<toml::Table, ConfigError> {
        let o = Overrides::parse(args)?;
        let t = o.apply(Target::Scenario, Path::new("s.toml"), text)?;
        Ok(toml::from_str(&t).unwrap())
    }

    #[test]
    fn sets_nested_keys_array_entries_and_creates_tables() {
        let t = apply(
            "[control.gains.x]\nkp = 1.0\n[mission]\nwaypoints = [[0.0, 1.0], [2.0, 3.0]]\n",
            &["control.gains.x.kp=12000", "mission.waypoints[1][0]=5.5", "control.new.flag=true", "name=my-run"],
        )
        .unwrap();
        assert_eq!(t["control"]["gains"]["x"]["kp"].as_integer(), Some(12000));
        assert_eq!(t["mission"]["waypoints"][1][0].as_float(), Some(5.5));
        assert_eq!(t["mission"]["waypoints"][0][1].as_float(), Some(1.0));
        assert_eq!(t["control"]["new"]["flag"].as_bool(), Some(true));
        assert_eq!(t["name"].as_str(), Some("my-run"));
    }

    #[test]
    fn refuses_bad_paths_naming_the_override() {
        let text = "[simulation]\ndt = 0.05\nlist = [1.0]\n";
        for (arg, want) in [
            ("simulation.dt.x=1", "is a float, not a table"),
            ("simulation.list[3]=1", "index 3 past the end of `simulation.list` (1 entries)"),
            ("simulation.list.a=1", "is an array, not a table"),
            ("simulation.missing[0]=1", "no array to index"),
            ("noequals", "is not KEY=VALUE"),
            ("a..b=1", "an empty key"),
            ("a[x]=1", "is not an index"),
            ("a=[1,", "is not a TOML value"),
            ("a=", "the value is empty"),
        ] {
            let e = apply(text, &[arg]).unwrap_err();
            assert_eq!(e.file, Path::new(SET_OPTION), "{arg}");
            assert!(e.to_string().contains(want), "{arg}: {e}");
        }
    }

    #[test]
    fn quoted_keys_reach_names_with_dots() {
        let t = apply("[allocation.weights]\n\"V1.lat\" = 1.0\n", &["allocation.weights.\"V1.lat\"=2.5"]).unwrap();
        assert_eq!(t["allocation"]["weights"]["V1.lat"].as_float(), Some(2.5));
        assert!(apply("", &["a.\"open=1"]).is_err());
    }

    #[test]
    fn a_parameter_record_keeps_its_unit_and_source_and_notes_the_override() {
        let text = "[m]\nmass = { value = 460.0, unit = \"kg\", source = \"S1\" }\n";
        let t = apply(text, &["m.mass=470"]).unwrap();
        assert_eq!(t["m"]["mass"]["value"].as_integer(), Some(470));
        assert_eq!(t["m"]["mass"]["unit"].as_str(), Some("kg"));
        assert_eq!(t["m"]["mass"]["source"].as_str(), Some("S1"));
        assert_eq!(t["m"]["mass"]["note"].as_str(), Some("set by --set (the file has 460.0)"));
    }

    #[test]
    fn errors_name_every_override_they_concern() {
        let o = Overrides::parse(&["control.gains.z.kd=-1", "control.gains.z.kp=5", "simulation.dt=0.1"]).unwrap();
        let keys = |k: &str| o.naming(Target::Scenario, k).iter().map(|o| o.key.clone()).collect::<Vec<_>>();
        assert_eq!(keys("control.gains.z"), ["control.gains.z.kd", "control.gains.z.kp"]);
        assert_eq!(keys("control.gains.z.kp"), ["control.gains.z.kp"]);
        assert_eq!(keys("kp"), ["control.gains.z.kp"]);
        assert!(keys("control.gains.zz").is_empty());
        assert_eq!(keys("simulation.dt"), ["simulation.dt"]);
    }

    #[test]
    fn params_prefix_targets_the_parameter_file() {
        let o = Overrides::parse(&["params.vehicle_models.m.mass=3", "simulation.dt=0.1"]).unwrap();
        assert!(o.touches(Target::Params) && o.touches(Target::Scenario));
        let p = o.apply(Target::Params, Path::new("p.toml"), "[vehicle_models.m]\nmass = 1.0\n").unwrap();
        assert!(p.contains("mass = 3"), "{p}");
        assert!(!p.contains("dt"), "{p}");
        assert_eq!(o.texts(), vec!["params.vehicle_models.m.mass=3", "simulation.dt=0.1"]);
    }
}
