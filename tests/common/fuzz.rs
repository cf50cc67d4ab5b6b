//! The mutation engine of `tests/fuzz_inputs.rs`: a fixed-seed generator, the shipped inputs
//! (scenarios and parameter files) and the mutations applied to them. Include with
//! `#[path = "common/fuzz.rs"] mod fuzz;`.
//!
//! A mutant is a pure function of `(seed, index)`: the same pair gives the same bytes on every
//! machine and whichever thread builds it, so one failing mutant is reproduced alone with
//! `HAUV_FUZZ_SEED=<seed> HAUV_FUZZ_ONLY=<index>`.
//!
//! Strings this engine invents never contain the letter `n` (any case), so an invented string
//! echoed by the program can never read as `nan`, `inf` or `infinity` in the non-finite check.
#![allow(dead_code)]

use std::path::Path;

use toml::Value;

/// splitmix64 (Steele, Lea & Flood 2014, "Fast splittable pseudorandom number generators"): a
/// 64-bit counter passed through a fixed mixing function.
pub struct SplitMix(hauv::model::perturbation::SplitMix64);

impl SplitMix {
    /// The generator of mutant `index` under `seed`.
    pub fn for_mutant(seed: u64, index: u64) -> Self {
        let mut g =
            SplitMix(hauv::model::perturbation::SplitMix64::new(seed ^ index.wrapping_mul(0xD1B5_4A32_D192_ED03)));
        g.next_u64();
        g
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// Uniform in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// True with probability `num / den`.
    pub fn chance(&mut self, num: u64, den: u64) -> bool {
        self.next_u64() % den < num
    }

    /// A uniformly chosen element.
    pub fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[self.below(v.len())]
    }

    /// An index into `weights`, chosen with probability proportional to its weight.
    pub fn weighted(&mut self, weights: &[u32]) -> usize {
        let total: u64 = weights.iter().map(|&w| w as u64).sum();
        let mut x = self.next_u64() % total;
        for (i, &w) in weights.iter().enumerate() {
            if x < w as u64 {
                return i;
            }
            x -= w as u64;
        }
        weights.len() - 1
    }
}

/// One shipped input file.
pub struct Source {
    /// Path relative to the project root (and to a mutant's folder): `scenarios/x.toml`.
    pub rel: String,
    /// The file's text.
    pub text: String,
    /// The parsed file.
    pub tree: toml::Table,
    /// For a scenario: the parameter file it references (`params/x.toml`), if any.
    pub references: Option<String>,
}

impl Source {
    fn new(rel: String, text: String) -> Self {
        let tree: toml::Table = text.parse().unwrap_or_else(|e| panic!("{rel} does not parse: {e}"));
        let references = tree
            .get("body")
            .and_then(|b| b.get("file"))
            .and_then(|f| f.as_str())
            .map(|f| f.trim_start_matches("../").to_string());
        Source { rel, text, tree, references }
    }
}

/// The shipped inputs, and material taken from them to cross-breed mutants.
pub struct Corpus {
    /// `scenarios/*.toml`, as shipped.
    pub scenarios: Vec<Source>,
    /// The same scenarios with `[simulation] duration = 1.0`, for `hauv run` mutants.
    pub short: Vec<Source>,
    /// `params/*.toml`.
    pub params: Vec<Source>,
    /// Every string value of every shipped file (enum words, paths, names).
    pub strings: Vec<String>,
    /// Every value (at every depth) of every shipped file, for transplants.
    pub values: Vec<Value>,
}

fn toml_files(dir: &Path) -> Vec<(String, String)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            let rel =
                format!("{}/{}", dir.file_name().unwrap().to_string_lossy(), p.file_name().unwrap().to_string_lossy());
            (rel, std::fs::read_to_string(&p).unwrap())
        })
        .collect();
    v.sort();
    v
}

/// `text` with the `duration` of its `[simulation]` table set to `1.0` s (comments kept), or
/// `None` if it has no such line.
pub fn shorten(text: &str) -> Option<String> {
    let mut in_sim = false;
    let mut done = false;
    let mut out = String::with_capacity(text.len());
    for line in text.split_inclusive('\n') {
        let t = line.trim_start();
        if t.starts_with('[') {
            in_sim = t.starts_with("[simulation]");
        } else if in_sim && !done && t.starts_with("duration") && t["duration".len()..].trim_start().starts_with('=') {
            out.push_str("duration = 1.0\n");
            done = true;
            continue;
        }
        out.push_str(line);
    }
    done.then_some(out)
}

impl Corpus {
    /// Read `scenarios/` and `params/` under `root`.
    pub fn load(root: &Path) -> Self {
        let scenarios: Vec<Source> =
            toml_files(&root.join("scenarios")).into_iter().map(|(r, t)| Source::new(r, t)).collect();
        let params: Vec<Source> =
            toml_files(&root.join("params")).into_iter().map(|(r, t)| Source::new(r, t)).collect();
        let short = scenarios
            .iter()
            .map(|s| {
                let t = shorten(&s.text).unwrap_or_else(|| panic!("{}: no [simulation] duration line", s.rel));
                Source::new(s.rel.clone(), t)
            })
            .collect();
        let mut strings = Vec::new();
        let mut values = Vec::new();
        for s in scenarios.iter().chain(&params) {
            collect(&Value::Table(s.tree.clone()), &mut strings, &mut values);
        }
        strings.sort();
        strings.dedup();
        Corpus { scenarios, short, params, strings, values }
    }
}

fn collect(v: &Value, strings: &mut Vec<String>, values: &mut Vec<Value>) {
    values.push(v.clone());
    match v {
        Value::String(s) => strings.push(s.clone()),
        Value::Array(a) => a.iter().for_each(|x| collect(x, strings, values)),
        Value::Table(t) => t.values().for_each(|x| collect(x, strings, values)),
        _ => {}
    }
}

/// The command a mutant is run with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cmd {
    /// `hauv validate S`
    Validate,
    /// `hauv body S [--json]`
    Body { json: bool },
    /// `hauv allocation S [--json]`
    Allocation { json: bool },
    /// `hauv run S --no-plots --out out [--allow-infeasible] [--strict]` on the shortened scenario.
    Run { allow_infeasible: bool, strict: bool },
}

/// The `--out` folder of a run mutant, relative to its folder.
pub const RUN_OUT: &str = "out";

impl Cmd {
    /// The command line (after the program name) for the scenario at `scenario`.
    pub fn args(&self, scenario: &str) -> Vec<String> {
        let mut v: Vec<String> = match self {
            Cmd::Validate => vec!["validate".into(), scenario.into()],
            Cmd::Body { json } => {
                let mut v = vec!["body".to_string(), scenario.into()];
                if *json {
                    v.push("--json".into());
                }
                v
            }
            Cmd::Allocation { json } => {
                let mut v = vec!["allocation".to_string(), scenario.into()];
                if *json {
                    v.push("--json".into());
                }
                v
            }
            Cmd::Run { .. } => {
                vec!["run".into(), scenario.into(), "--no-plots".into(), "--out".into(), RUN_OUT.into()]
            }
        };
        if let Cmd::Run { allow_infeasible, strict } = self {
            if *allow_infeasible {
                v.push("--allow-infeasible".into());
            }
            if *strict {
                v.push("--strict".into());
            }
        }
        v
    }
}

/// One mutant: the files of its folder, what was changed, and the command to run.
pub struct Mutant {
    /// Its index under the seed (`u64::MAX` for a baseline or pinned one).
    pub index: u64,
    /// `mutant <index>`, `baseline` or `pinned: <name>`.
    pub label: String,
    /// What was mutated, e.g. `params/minerva.toml: vehicle_models.minerva.mass.value = nan`.
    pub desc: String,
    /// Files to write, paths relative to the mutant's folder.
    pub files: Vec<(String, Vec<u8>)>,
    /// The scenario to pass on the command line (relative).
    pub scenario: String,
    /// The command.
    pub cmd: Cmd,
}

/// The unchanged inputs for `cmd` on shipped scenario `i` (the baseline the checks must pass).
pub fn baseline(c: &Corpus, i: usize, cmd: Cmd) -> Mutant {
    let scn = if matches!(cmd, Cmd::Run { .. }) { &c.short[i] } else { &c.scenarios[i] };
    let mut files: Vec<(String, Vec<u8>)> =
        c.params.iter().map(|p| (p.rel.clone(), p.text.clone().into_bytes())).collect();
    files.push((scn.rel.clone(), scn.text.clone().into_bytes()));
    Mutant {
        index: u64::MAX,
        label: "baseline".into(),
        desc: format!("{} unchanged", scn.rel),
        files,
        scenario: scn.rel.clone(),
        cmd,
    }
}

/// A fixed mutant, kept because the random ones found its failure (a regression check that does
/// not depend on the generator): `edits` set key paths (`a.b[1].c`) of `file` to TOML values.
pub struct Pin {
    /// Short name.
    pub name: &'static str,
    /// The file edited (`params/...` or the scenario itself).
    pub file: &'static str,
    /// The scenario run.
    pub scenario: &'static str,
    /// `(key path, TOML text of the new value)`.
    pub edits: &'static [(&'static str, &'static str)],
    /// The command.
    pub cmd: Cmd,
}

/// The pinned mutants (see the report of issue 11 for what each found).
pub const PINNED: &[Pin] = &[
    Pin {
        name: "a parameter of the wrong type",
        file: "params/minerva.toml",
        scenario: "scenarios/paper-trajectory.toml",
        edits: &[("vehicle_models.minerva.mass.value", "\"heavy\"")],
        cmd: Cmd::Validate,
    },
    Pin {
        name: "a waypoint of 10^7 s",
        file: "scenarios/paper-trajectory.toml",
        scenario: "scenarios/paper-trajectory.toml",
        edits: &[("trajectory.waypoints[1].duration", "1e7")],
        cmd: Cmd::Validate,
    },
    Pin {
        name: "a step of 1e-7 s under a 30 s mission",
        file: "scenarios/paper-trajectory.toml",
        scenario: "scenarios/paper-trajectory.toml",
        edits: &[("simulation.duration", "1.0"), ("simulation.dt", "1e-7")],
        cmd: Cmd::Validate,
    },
    Pin {
        name: "a run of 10^7 steps",
        file: "scenarios/paper-setpoint.toml",
        scenario: "scenarios/paper-setpoint.toml",
        edits: &[("simulation.duration", "1e5")],
        cmd: Cmd::Run { allow_infeasible: false, strict: false },
    },
    Pin {
        name: "a drag coefficient of 1e12 (the 1-D bang-bang bound never settled)",
        file: "params/minerva.toml",
        scenario: "scenarios/paper-setpoint.toml",
        edits: &[("payload.cd.value", "1e12")],
        cmd: Cmd::Run { allow_infeasible: false, strict: false },
    },
    Pin {
        name: "a run of 1 s under a 2^31 s waypoint (the axes sampled the whole mission)",
        file: "scenarios/paper-trajectory.toml",
        scenario: "scenarios/paper-trajectory.toml",
        edits: &[("trajectory.waypoints[1].duration", "2147483647")],
        cmd: Cmd::Run { allow_infeasible: true, strict: false },
    },
    Pin {
        name: "a requirement failed under --strict",
        file: "scenarios/paper-setpoint.toml",
        scenario: "scenarios/paper-setpoint.toml",
        edits: &[],
        cmd: Cmd::Run { allow_infeasible: false, strict: true },
    },
];

fn parse_path(p: &str) -> Vec<Seg> {
    let mut v = Vec::new();
    for part in p.split('.') {
        let (key, rest) = part.split_once('[').map_or((part, ""), |(k, r)| (k, r));
        v.push(Seg::Key(key.to_string()));
        for i in rest.split('[') {
            if let Some(n) = i.strip_suffix(']') {
                v.push(Seg::Idx(n.parse().unwrap_or_else(|e| panic!("{p}: {e}"))));
            }
        }
    }
    v
}

/// The mutant of pin `p` (a run's scenario is the shortened one before the edits).
pub fn pinned(c: &Corpus, p: &Pin) -> Mutant {
    let run = matches!(p.cmd, Cmd::Run { .. });
    let scenarios = if run { &c.short } else { &c.scenarios };
    let find = |rel: &str| {
        scenarios
            .iter()
            .chain(&c.params)
            .find(|s| s.rel == rel)
            .unwrap_or_else(|| panic!("pinned mutant `{}`: no shipped {rel}", p.name))
    };
    let (target, scn) = (find(p.file), find(p.scenario));
    let text = if p.edits.is_empty() {
        target.text.clone()
    } else {
        let mut root = Value::Table(target.tree.clone());
        for (path, value) in p.edits {
            let v: toml::Table = format!("v = {value}").parse().unwrap();
            let slot = get_mut(&mut root, &parse_path(path))
                .unwrap_or_else(|| panic!("pinned mutant `{}`: no {path} in {}", p.name, p.file));
            *slot = v["v"].clone();
        }
        toml::to_string(&root).unwrap()
    };
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    for s in c.params.iter().chain([scn]) {
        if s.rel != target.rel {
            files.push((s.rel.clone(), s.text.clone().into_bytes()));
        }
    }
    files.push((target.rel.clone(), text.into_bytes()));
    let edits: Vec<String> = p.edits.iter().map(|(k, v)| format!("{k} = {v}")).collect();
    Mutant {
        index: u64::MAX,
        label: format!("pinned: {}", p.name),
        desc: format!("{}: {}", p.file, if edits.is_empty() { "unchanged".into() } else { edits.join("; ") }),
        files,
        scenario: scn.rel.clone(),
        cmd: p.cmd,
    }
}

/// Mutant `index` under `seed`.
pub fn mutant(c: &Corpus, seed: u64, index: u64) -> Mutant {
    let mut r = SplitMix::for_mutant(seed, index);
    let cmd = match r.weighted(&[55, 25, 10, 10]) {
        0 => Cmd::Validate,
        1 => Cmd::Run { allow_infeasible: r.chance(1, 2), strict: r.chance(1, 4) },
        2 => Cmd::Body { json: r.chance(1, 2) },
        _ => Cmd::Allocation { json: r.chance(1, 2) },
    };
    let scenarios = if matches!(cmd, Cmd::Run { .. }) { &c.short } else { &c.scenarios };
    // a parameter file is mutated under a scenario that references it
    let mut target_params = None;
    if r.chance(35, 100) {
        let p = r.below(c.params.len());
        let users: Vec<usize> =
            (0..scenarios.len()).filter(|&i| scenarios[i].references.as_deref() == Some(&c.params[p].rel)).collect();
        if !users.is_empty() {
            target_params = Some((p, *r.pick(&users)));
        }
    }
    let (scn, target) = match target_params {
        Some((p, s)) => (&scenarios[s], &c.params[p]),
        None => {
            let s = &scenarios[r.below(scenarios.len())];
            (s, s)
        }
    };
    let (bytes, what) = mutate(&mut r, c, target);
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    for p in &c.params {
        if p.rel != target.rel {
            files.push((p.rel.clone(), p.text.clone().into_bytes()));
        }
    }
    if target.rel != scn.rel {
        files.push((scn.rel.clone(), scn.text.clone().into_bytes()));
    }
    files.push((target.rel.clone(), bytes));
    let desc = if target.rel == scn.rel {
        format!("{}: {what}", target.rel)
    } else {
        format!("{}: {what} (under {})", target.rel, scn.rel)
    };
    Mutant { index, label: format!("mutant {index}"), desc, files, scenario: scn.rel.clone(), cmd }
}

/// A generated string of `len` characters, never containing `n` or `N` (see the module doc).
fn garbage_string(r: &mut SplitMix, len: usize) -> String {
    const ALPHABET: &[u8] =
        b"abcdefghijklmopqrstuvwxyzABCDEFGHIJKLMOPQRSTUVWXYZ0123456789 _-.,;:/\\'\"#=[]{}()<>$%&*?!|~`^@+";
    let mut s: String = (0..len).map(|_| *r.pick(ALPHABET) as char).collect();
    if r.chance(1, 4) && len > 0 {
        // a few characters outside ASCII, a control character and an escape-needing one
        const ODD: [&str; 9] = ["\u{0}", "\u{7}", "\t", "\r", "\u{fffd}", "\u{202e}", "é", "\u{1F600}", "\u{7f}"];
        let extra = r.pick(&ODD);
        s.push_str(extra);
    }
    s
}

/// A shortened rendering of a value for a mutant's description.
fn show(v: &Value) -> String {
    match v {
        Value::Array(a) if a.len() > 8 => {
            format!("[array of {} x {}]", a.len(), a.first().map(show).unwrap_or_default())
        }
        Value::Float(f) if f.is_finite() && (f.abs() >= 1e6 || (*f != 0.0 && f.abs() < 1e-4)) => format!("{f:e}"),
        Value::String(s) if s.chars().count() > 60 => {
            format!("\"{}...\" ({} chars)", s.chars().take(30).collect::<String>().escape_debug(), s.chars().count())
        }
        _ => {
            let t = v.to_string();
            if t.chars().count() > 100 {
                format!("{}... ({} chars)", t.chars().take(100).collect::<String>(), t.len())
            } else {
                t
            }
        }
    }
}

#[derive(Clone, Debug)]
enum Seg {
    Key(String),
    Idx(usize),
}

fn path_name(p: &[Seg]) -> String {
    let mut s = String::new();
    for seg in p {
        match seg {
            Seg::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Seg::Idx(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

fn all_paths(v: &Value, prefix: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                prefix.push(Seg::Key(k.clone()));
                out.push(prefix.clone());
                all_paths(x, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                prefix.push(Seg::Idx(i));
                out.push(prefix.clone());
                all_paths(x, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn get<'a>(mut v: &'a Value, path: &[Seg]) -> Option<&'a Value> {
    for seg in path {
        v = match (seg, v) {
            (Seg::Key(k), Value::Table(t)) => t.get(k)?,
            (Seg::Idx(i), Value::Array(a)) => a.get(*i)?,
            _ => return None,
        };
    }
    Some(v)
}

fn get_mut<'a>(mut v: &'a mut Value, path: &[Seg]) -> Option<&'a mut Value> {
    for seg in path {
        v = match (seg, v) {
            (Seg::Key(k), Value::Table(t)) => t.get_mut(k)?,
            (Seg::Idx(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(v)
}

/// Numbers a file might not expect, as TOML values.
fn special_number(r: &mut SplitMix) -> Value {
    let f = [
        0.0,
        -0.0,
        -1.0,
        1.0,
        1e308,
        -1e308,
        f64::MAX,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MIN_POSITIVE,
        5e-324,
        -5e-324,
        1e-300,
        1e-12,
        -1e-12,
        1e12,
        -1e12,
        1e20,
        1e5,
        1e6,
        1e9,
        0.5,
        2.0f64.powi(53) + 2.0,
    ];
    let i = [0i64, -1, 1, 2, i64::MAX, i64::MIN, i32::MAX as i64, -(i32::MAX as i64), 1 << 53, 10_000_000_000];
    if r.chance(2, 3) { Value::Float(*r.pick(&f)) } else { Value::Integer(*r.pick(&i)) }
}

/// A value of some other type than most keys expect.
fn wrong_type(r: &mut SplitMix, c: &Corpus) -> Value {
    match r.below(11) {
        0 => Value::String(String::new()),
        1 => {
            let len = 1 + r.below(12);
            Value::String(garbage_string(r, len))
        }
        2 => Value::Boolean(r.chance(1, 2)),
        3 => Value::Array(vec![]),
        4 => Value::Array(vec![Value::Integer(1), Value::String("x".into())]),
        5 => Value::Table(toml::Table::new()),
        6 => Value::Datetime("1979-05-27T07:32:00Z".parse().unwrap()),
        7 => Value::String(r.pick(&c.strings).clone()),
        8 => Value::String("12.5".into()),
        9 => {
            let mut t = toml::Table::new();
            t.insert("value".into(), special_number(r));
            t.insert("unit".into(), Value::String("m".into()));
            Value::Table(t)
        }
        _ => Value::Array(vec![Value::Array(vec![Value::Float(1.0)])]),
    }
}

/// A string a key holding a path, a name or an enum word might not expect.
fn odd_string(r: &mut SplitMix, c: &Corpus) -> (Value, String) {
    let s: String = match r.below(10) {
        0 => String::new(),
        1 => {
            let len = 1 + r.below(40);
            garbage_string(r, len)
        }
        2 => garbage_string(r, 1000),
        3 => {
            // one huge string now and then (well inside the 16 MiB limit)
            if r.chance(1, 6) { "x".repeat(10_000_000) } else { "y".repeat(100_000) }
        }
        4 | 5 => r.pick(&c.strings).clone(),
        6 => r
            .pick(&[
                "/dev/zero",
                "/dev/null",
                "/dev/stdin",
                "/",
                ".",
                "..",
                "../params",
                "../params/missing.toml",
                "../scenarios",
                "/proc/self/status",
                "../params/minerva.toml\u{0}",
                "../params/../params/minerva.toml",
            ])
            .to_string(),
        7 => {
            // a scenario in place of a parameter file, or the reverse
            let all: Vec<&str> = c.scenarios.iter().chain(&c.params).map(|s| s.rel.as_str()).collect();
            format!("../{}", r.pick(&all))
        }
        8 => " ".repeat(1 + r.below(3)),
        _ => {
            let w = r.pick(&c.strings).clone();
            match r.below(3) {
                0 => w.to_uppercase(),
                1 => format!("{w} "),
                _ => w.chars().rev().collect(),
            }
        }
    };
    let v = Value::String(s);
    let d = show(&v);
    (v, d)
}

/// A structural mutation of the parsed file, re-serialized (comments are lost). `None` when the
/// chosen operator does not apply to the chosen spot.
fn mutate_tree(r: &mut SplitMix, c: &Corpus, tree: &toml::Table) -> Option<(toml::Table, String)> {
    let mut root = Value::Table(tree.clone());
    let mut paths = Vec::new();
    all_paths(&root, &mut Vec::new(), &mut paths);
    if paths.is_empty() {
        return None;
    }
    // half of the time a leaf number: that is where most physics lives
    let numbers: Vec<&Vec<Seg>> =
        paths.iter().filter(|p| matches!(get(&root, p), Some(Value::Float(_) | Value::Integer(_)))).collect();
    let path: Vec<Seg> =
        if r.chance(1, 2) && !numbers.is_empty() { (*r.pick(&numbers)).clone() } else { r.pick(&paths).clone() };
    let name = path_name(&path);
    let op = r.weighted(&[14, 22, 12, 12, 9, 11, 9, 7, 4]);
    let what: String;
    match op {
        0 => {
            // delete the key (or array element)
            let (last, parent) = path.split_last()?;
            match (last, get_mut(&mut root, parent)?) {
                (Seg::Key(k), Value::Table(t)) => {
                    t.remove(k)?;
                }
                (Seg::Idx(i), Value::Array(a)) => {
                    a.remove(*i);
                }
                _ => return None,
            }
            what = format!("{name} deleted");
        }
        1 => {
            let v = special_number(r);
            what = format!("{name} = {} (special number)", show(&v));
            *get_mut(&mut root, &path)? = v;
        }
        2 => {
            let v = wrong_type(r, c);
            what = format!("{name} = {} (another type)", show(&v));
            *get_mut(&mut root, &path)? = v;
        }
        3 => {
            // perturb a number
            let slot = get_mut(&mut root, &path)?;
            let x = match slot {
                Value::Float(f) => *f,
                Value::Integer(i) => *i as f64,
                _ => return None,
            };
            let (y, how) = match r.below(9) {
                0 => (-x, "negated"),
                1 => (x * 1e6, "x 1e6"),
                2 => (x * 1e-6, "x 1e-6"),
                3 => (x + 1.0, "+ 1"),
                4 => (x - 1.0, "- 1"),
                5 => (x * 1e300, "x 1e300"),
                6 => (f64::from_bits(x.to_bits().wrapping_add(1)), "next float"),
                7 => (x * 0.999, "x 0.999"),
                _ => (x * 10.0, "x 10"),
            };
            *slot = Value::Float(y);
            what = format!("{name}: {x} {how} -> {y:e}");
        }
        4 => {
            let (v, d) = odd_string(r, c);
            *get_mut(&mut root, &path)? = v;
            what = format!("{name} = {d}");
        }
        5 => {
            // array operations (on the chosen array, or the one holding the chosen spot)
            let apath: Vec<Seg> = if matches!(get_mut(&mut root, &path), Some(Value::Array(_))) {
                path.clone()
            } else {
                path[..path.len().saturating_sub(1)].to_vec()
            };
            let aname = path_name(&apath);
            let Some(Value::Array(a)) = get_mut(&mut root, &apath) else { return None };
            match r.below(8) {
                0 if !a.is_empty() => {
                    a.pop();
                    what = format!("{aname}: last element dropped ({} left)", a.len());
                }
                1 if !a.is_empty() => {
                    let last = a.last().cloned()?;
                    a.push(last);
                    what = format!("{aname}: last element repeated ({} now)", a.len());
                }
                2 => {
                    a.clear();
                    what = format!("{aname} = [] (emptied)");
                }
                3 if !a.is_empty() => {
                    // huge: 10^6 copies of a number, or many copies of a table
                    let first = a[0].clone();
                    let n = if matches!(first, Value::Table(_)) { *r.pick(&[100, 1_000, 10_000]) } else { 1_000_000 };
                    *a = vec![first; n];
                    what = format!("{aname}: {n} copies of its first element");
                }
                4 if !a.is_empty() => {
                    a.reverse();
                    what = format!("{aname} reversed");
                }
                5 => {
                    let v = special_number(r);
                    a.push(v.clone());
                    what = format!("{aname}: {} appended", show(&v));
                }
                6 if !a.is_empty() => {
                    let i = r.below(a.len());
                    let v = wrong_type(r, c);
                    what = format!("{aname}[{i}] = {} (another type)", show(&v));
                    a[i] = v;
                }
                _ => {
                    let inner = std::mem::take(a);
                    *a = vec![Value::Array(inner)];
                    what = format!("{aname} nested one level deeper");
                }
            }
        }
        6 => {
            // table operations (on the chosen table, or the one holding the chosen spot)
            let tpath: Vec<Seg> = if matches!(get_mut(&mut root, &path), Some(Value::Table(_))) {
                path.clone()
            } else {
                path[..path.len().saturating_sub(1)].to_vec()
            };
            let tname = path_name(&tpath);
            let tname = if tname.is_empty() { "(top level)".to_string() } else { tname };
            let donor = r.pick(&c.values).clone();
            let Some(Value::Table(t)) = get_mut(&mut root, &tpath) else { return None };
            match r.below(4) {
                0 => {
                    let len = 1 + r.below(10);
                    let k = garbage_string(r, len);
                    let v = special_number(r);
                    what = format!("{tname}: unknown key {k:?} = {} added", show(&v));
                    t.insert(k, v);
                }
                1 => {
                    // a key of another table, transplanted
                    let Value::Table(d) = donor else { return None };
                    let (k, v) = d.iter().nth(r.below(d.len().max(1)))?;
                    what = format!("{tname}: key {k} = {} transplanted from elsewhere", show(v));
                    t.insert(k.clone(), v.clone());
                }
                2 => {
                    t.clear();
                    what = format!("{tname} emptied");
                }
                _ => {
                    // every value of the table set to the same special number
                    let v = special_number(r);
                    for (_, x) in t.iter_mut() {
                        *x = v.clone();
                    }
                    what = format!("{tname}: every key = {}", show(&v));
                }
            }
        }
        7 => {
            // a value transplanted from anywhere in the shipped files
            let v = r.pick(&c.values).clone();
            what = format!("{name} = {} (transplanted)", show(&v));
            *get_mut(&mut root, &path)? = v;
        }
        _ => {
            // nested arrays
            let depth = *r.pick(&[20, 100, 400]);
            let mut v = Value::Float(1.0);
            for _ in 0..depth {
                v = Value::Array(vec![v]);
            }
            what = format!("{name} = a {depth}-deep nested array");
            *get_mut(&mut root, &path)? = v;
        }
    }
    let Value::Table(t) = root else { return None };
    Some((t, what))
}

/// Raw TOML value texts, many of them invalid.
const RAW_VALUES: &[&str] = &[
    "nan",
    "+nan",
    "-nan",
    "inf",
    "+inf",
    "-inf",
    "1e309",
    "-1e309",
    "1e-400",
    "0",
    "-0",
    "-0.0",
    "-1",
    "1e308",
    "-1e308",
    "4.9e-324",
    "9223372036854775807",
    "-9223372036854775808",
    "9223372036854775808",
    "99999999999999999999999999",
    "0x7FFFFFFFFFFFFFFF",
    "0o777",
    "0b101",
    "1_000.5",
    "1__0",
    ".5",
    "5.",
    "1e",
    "true",
    "\"\"",
    "\"x\"",
    "[]",
    "{}",
    "[1, \"a\"]",
    "[1, 2,]",
    "1979-05-27T07:32:00Z",
    "07:32:00",
    "'''",
    "\"unterminated",
    "[",
    "{",
    "",
    "=",
    "\"\\uD800\"",
    "\"\\u0000\"",
    "1.0 1.0",
    "{ value = nan, unit = \"m\" }",
    "{ value = [], unit = \"m\" }",
    "{ value = 1.0 }",
];

/// Numeric-literal texts, to replace one number inside a line.
const RAW_NUMBERS: &[&str] = &[
    "nan",
    "-nan",
    "inf",
    "-inf",
    "1e309",
    "-1e309",
    "1e-400",
    "0",
    "-0.0",
    "-1",
    "1e308",
    "-1e308",
    "4.9e-324",
    "1e15",
    "-1e15",
    "9223372036854775808",
    "1__0",
    "0x10",
    ".5",
    "5.",
    "1e",
    "+",
    "-",
    "01",
    "1.0.0",
    "\"1.0\"",
];

fn huge_array_text(n: usize) -> String {
    let mut s = String::with_capacity(n * 5 + 2);
    s.push('[');
    for i in 0..n {
        if i > 0 {
            s.push_str(", ");
        }
        s.push_str("1.0");
    }
    s.push(']');
    s
}

fn nested_text(kind: usize, depth: usize) -> String {
    match kind {
        0 => format!("{}1{}", "[".repeat(depth), "]".repeat(depth)),
        _ => format!("{}1{}", "{ a = ".repeat(depth), " }".repeat(depth)),
    }
}

/// Byte offsets of the starts of the lines of `t` (and its end).
fn line_starts(t: &[u8]) -> Vec<usize> {
    let mut v = vec![0];
    v.extend(t.iter().enumerate().filter(|(_, b)| **b == b'\n').map(|(i, _)| i + 1));
    if *v.last().unwrap() != t.len() {
        v.push(t.len());
    }
    v
}

/// `(line index, byte range of its value)` of every `key = value` line (a line that is neither a
/// comment nor a table header and contains `=`).
fn value_lines(text: &str) -> Vec<(usize, std::ops::Range<usize>)> {
    let mut out = Vec::new();
    let mut off = 0;
    for (i, line) in text.split_inclusive('\n').enumerate() {
        let t = line.trim_start();
        if !t.starts_with('#') && !t.starts_with('[') {
            if let Some(eq) = line.find('=') {
                let end = line.trim_end_matches(['\n', '\r']).len();
                out.push((i, off + eq + 1..off + end));
            }
        }
        off += line.len();
    }
    out
}

/// Byte ranges of numeric literals in `text` (a digit run, with sign, dot, exponent, `_`),
/// outside strings and comments (a number written into a description is text, and echoing it is
/// no fault).
pub fn number_tokens(text: &str) -> Vec<std::ops::Range<usize>> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        // skip comments and strings (basic, literal, and their multi-line forms)
        if b[i] == b'#' {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        if b[i] == b'"' || b[i] == b'\'' {
            let q = b[i];
            let triple = b.len() >= i + 3 && b[i + 1] == q && b[i + 2] == q;
            i += if triple { 3 } else { 1 };
            while i < b.len() {
                if q == b'"' && b[i] == b'\\' {
                    i += 2;
                    continue;
                }
                if b[i] == q && (!triple || (b.len() >= i + 3 && b[i + 1] == q && b[i + 2] == q)) {
                    i += if triple { 3 } else { 1 };
                    break;
                }
                if !triple && b[i] == b'\n' {
                    break;
                }
                i += 1;
            }
            continue;
        }
        let starts = b[i].is_ascii_digit()
            || ((b[i] == b'-' || b[i] == b'+') && b.get(i + 1).is_some_and(|c| c.is_ascii_digit()));
        let prev_ok = i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_' || b[i - 1] == b'.');
        if starts && prev_ok {
            let s = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_digit()
                    || b[i] == b'.'
                    || b[i] == b'_'
                    || b[i] == b'e'
                    || b[i] == b'E'
                    || ((b[i] == b'-' || b[i] == b'+') && (b[i - 1] == b'e' || b[i - 1] == b'E')))
            {
                i += 1;
            }
            out.push(s..i);
        } else {
            i += 1;
        }
    }
    out
}

/// The 1-based line holding byte `at` of `t`.
fn line_no(t: &[u8], at: usize) -> usize {
    t[..at.min(t.len())].iter().filter(|b| **b == b'\n').count() + 1
}

fn excerpt(t: &str) -> String {
    let t = t.trim();
    if t.chars().count() > 50 { format!("{}...", t.chars().take(50).collect::<String>()) } else { t.to_string() }
}

/// A mutation of the file's text (comments and layout kept).
fn mutate_text(r: &mut SplitMix, src: &Source) -> (Vec<u8>, String) {
    let text = &src.text;
    let bytes = text.as_bytes();
    let starts = line_starts(bytes);
    let nlines = starts.len() - 1;
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let op = r.weighted(&[8, 4, 8, 6, 8, 6, 3, 16, 16, 4, 4, 3, 4, 1]);
    match op {
        0 => {
            let at = r.below(bytes.len());
            (bytes[..at].to_vec(), format!("truncated at byte {at} of {} (line {})", bytes.len(), line_no(bytes, at)))
        }
        1 => {
            let l = r.below(nlines);
            (bytes[..starts[l]].to_vec(), format!("truncated after line {l}"))
        }
        2 => {
            let mut b = bytes.to_vec();
            let k = 1 + r.below(8);
            let at = r.below(b.len());
            let mut put = Vec::new();
            for j in 0..k {
                if at + j < b.len() {
                    let x = (r.next_u64() & 0xff) as u8;
                    b[at + j] = x;
                    put.push(x);
                }
            }
            (b, format!("bytes {put:02x?} written over byte {at} (line {})", line_no(bytes, at)))
        }
        3 => {
            let mut b = bytes.to_vec();
            let at = r.below(b.len() + 1);
            let put: Vec<u8> = (0..1 + r.below(16)).map(|_| (r.next_u64() & 0xff) as u8).collect();
            b.splice(at..at, put.iter().copied());
            (b, format!("bytes {put:02x?} inserted at byte {at} (line {})", line_no(bytes, at)))
        }
        4 => {
            // a duplicated line: a duplicated key, header or array-of-tables header
            let l = r.below(nlines);
            let mut v: Vec<&str> = lines.clone();
            v.insert(l, lines[l]);
            (v.concat().into_bytes(), format!("line {} `{}` duplicated", l + 1, excerpt(lines[l])))
        }
        5 => {
            let l = r.below(nlines);
            let mut v: Vec<&str> = lines.clone();
            v.remove(l);
            (v.concat().into_bytes(), format!("line {} `{}` deleted", l + 1, excerpt(lines[l])))
        }
        6 => {
            let (a, b) = (r.below(nlines), r.below(nlines));
            let mut v: Vec<&str> = lines.clone();
            v.swap(a, b);
            let mut t = v.concat();
            if !t.ends_with('\n') {
                t.push('\n');
            }
            (t.into_bytes(), format!("lines {} and {} swapped", a + 1, b + 1))
        }
        7 => {
            // the value of a `key = value` line replaced by a raw text
            let vl = value_lines(text);
            let (l, range) = r.pick(&vl).clone();
            let raw = *r.pick(RAW_VALUES);
            let mut t = String::with_capacity(text.len());
            t.push_str(&text[..range.start]);
            t.push(' ');
            t.push_str(raw);
            t.push_str(&text[range.end..]);
            (t.into_bytes(), format!("line {} `{}`: value -> `{raw}`", l + 1, excerpt(lines[l])))
        }
        8 => {
            // one number inside a line replaced by a raw numeric text
            let toks = number_tokens(text);
            if toks.is_empty() {
                return (bytes[..bytes.len() / 2].to_vec(), "truncated to half (no number to replace)".into());
            }
            let range = r.pick(&toks).clone();
            let raw = *r.pick(RAW_NUMBERS);
            let l = line_no(bytes, range.start);
            let t = format!("{}{raw}{}", &text[..range.start], &text[range.end..]);
            (t.into_bytes(), format!("line {l} `{}`: number `{}` -> `{raw}`", excerpt(lines[l - 1]), &text[range]))
        }
        9 => {
            // deep nesting: as a value, as a dotted key, as a table header
            let depth = *r.pick(&[64, 1000, 100_000]);
            match r.below(4) {
                k @ (0 | 1) => {
                    let vl = value_lines(text);
                    let (l, range) = r.pick(&vl).clone();
                    let t = format!("{} {}{}", &text[..range.start], nested_text(k, depth), &text[range.end..]);
                    let kind = if k == 0 { "arrays" } else { "inline tables" };
                    (
                        t.into_bytes(),
                        format!("line {} `{}`: value -> {depth}-deep nested {kind}", l + 1, excerpt(lines[l])),
                    )
                }
                2 => {
                    let key = vec!["a"; depth].join(".");
                    (format!("{key} = 1\n{text}").into_bytes(), format!("a {depth}-part dotted key prepended"))
                }
                _ => {
                    let key = vec!["a"; depth].join(".");
                    (format!("{text}\n[{key}]\nb = 1\n").into_bytes(), format!("a {depth}-part table header appended"))
                }
            }
        }
        10 => match r.below(5) {
            0 => ([b"\xef\xbb\xbf", bytes].concat(), "a UTF-8 byte-order mark prepended".into()),
            1 => (text.replace('\n', "\r\n").into_bytes(), "CRLF line ends".into()),
            2 => (text.replace('\n', "\r").into_bytes(), "lone CR line ends".into()),
            3 => {
                let at = starts[r.below(nlines)];
                let mut b = bytes.to_vec();
                b.insert(at, 0);
                (b, format!("a NUL byte at byte {at} (line {})", line_no(bytes, at)))
            }
            _ => ([b"\xff\xfe", bytes].concat(), "a UTF-16 byte-order mark prepended".into()),
        },
        11 => {
            // huge texts
            match r.below(4) {
                0 => {
                    let vl = value_lines(text);
                    let (l, range) = r.pick(&vl).clone();
                    let t = format!("{} {}{}", &text[..range.start], huge_array_text(1_000_000), &text[range.end..]);
                    (t.into_bytes(), format!("line {} `{}`: value -> a 10^6-element array", l + 1, excerpt(lines[l])))
                }
                1 => {
                    let vl = value_lines(text);
                    let (l, range) = r.pick(&vl).clone();
                    let t = format!("{} \"{}\"{}", &text[..range.start], "z".repeat(10_000_000), &text[range.end..]);
                    (t.into_bytes(), format!("line {} `{}`: value -> a 10^7-char string", l + 1, excerpt(lines[l])))
                }
                2 => {
                    let t = format!("{text}\n#{}\n", "c".repeat(17 << 20));
                    (t.into_bytes(), "a 17 MiB comment appended (file over the 16 MiB limit)".into())
                }
                _ => {
                    let mut t = String::from(text.as_str());
                    t.push_str("\n[zz]\n");
                    for i in 0..100_000 {
                        t.push_str(&format!("k{i} = {i}\n"));
                    }
                    (t.into_bytes(), "a table [zz] of 10^5 keys appended".into())
                }
            }
        }
        12 => {
            // a whole section ([header] up to the next header) duplicated
            let headers: Vec<usize> = (0..nlines).filter(|&l| lines[l].trim_start().starts_with('[')).collect();
            if headers.is_empty() {
                return ([bytes, bytes].concat(), "the whole file twice".into());
            }
            let h = r.below(headers.len());
            let (a, b) = (headers[h], headers.get(h + 1).copied().unwrap_or(nlines));
            let mut v: Vec<&str> = lines[..b].to_vec();
            v.extend_from_slice(&lines[a..b]);
            v.extend_from_slice(&lines[b..]);
            (v.concat().into_bytes(), format!("section `{}` (lines {}-{}) duplicated", excerpt(lines[a]), a + 1, b))
        }
        _ => match r.below(3) {
            0 => (Vec::new(), "emptied".into()),
            1 => (b" \n\n\t\n".to_vec(), "whitespace only".into()),
            _ => ([bytes, bytes].concat(), "the whole file twice".into()),
        },
    }
}

/// Mutate `src`: a structural change of its parsed tree (60%) or a change of its text.
/// A quarter of the structural mutants stack two or three changes, to reach inputs that are
/// individually plausible but odd together.
pub fn mutate(r: &mut SplitMix, c: &Corpus, src: &Source) -> (Vec<u8>, String) {
    if r.chance(3, 5) {
        let changes = if r.chance(1, 4) { 2 + r.below(2) } else { 1 };
        let mut tree = src.tree.clone();
        let mut whats = Vec::new();
        for _ in 0..8 * changes {
            if let Some((t, what)) = mutate_tree(r, c, &tree) {
                tree = t;
                whats.push(what);
                if whats.len() == changes {
                    break;
                }
            }
        }
        if !whats.is_empty() {
            if let Ok(text) = toml::to_string(&tree) {
                return (text.into_bytes(), format!("{} [re-serialized]", whats.join("; ")));
            }
        }
    }
    mutate_text(r, src)
}
