//! Mutation fuzzing of the shipped inputs (issue 11): thousands of mutants of `scenarios/*.toml`
//! and `params/*.toml` (deleted keys, other types, 0, -1, +-1e308, nan, inf, 10^6-element arrays,
//! 10^7-character strings, truncation, garbage bytes, duplicated keys and sections, deep nesting),
//! each written to a fresh folder beside a copy of `params/` (so the scenario's
//! `../params/<file>` still resolves) and run with the release binary: mostly `hauv validate`,
//! and `hauv run --no-plots` on the scenario shortened to 1 s, `hauv body` and
//! `hauv allocation` (with and without `--json`).
//!
//! Every mutant must: not panic (exit 101 or `panicked` on stderr), not die of a signal (abort,
//! segfault, allocation failure), finish within 10 s (it is killed then), exit with a documented
//! status (0 ok, 1 error, 2 a usage error, 3 a requirement failed under `--strict`), on an error
//! print exactly one line on stderr starting with `error: ` (after any `warning: ` lines), and
//! leave no `--out` folder behind,
//! and on success print no non-finite number (`NaN`, `inf`) on stdout or stderr or in
//! `timeseries.csv` / `summary.json`.
//!
//! Environment: `HAUV_FUZZ_COUNT` (mutants, default [`DEFAULT_COUNT`]), `HAUV_FUZZ_SEED` (decimal
//! or `0x` hex, default [`DEFAULT_SEED`]), `HAUV_FUZZ_ONLY` (comma-separated indices: run just
//! those and print what they did), `HAUV_FUZZ_LOG` (a file to get one line per mutant: index,
//! command, exit, verdict, mutation, first stderr line). Failing mutants are saved, with a `repro.txt`, under
//! `fuzz-failures/seed-<seed>/<index>/` in cargo's test scratch folder (`CARGO_TARGET_TMPDIR`,
//! inside `target/`).
//!
//! The children run under a 4 GiB address-space limit (`ulimit -v`): the machine is shared, and
//! an input that makes the program allocate without bound then fails as an abort here instead of
//! exhausting the host.

#[path = "common/fuzz.rs"]
mod fuzz;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use fuzz::{Cmd, Corpus, Mutant, RUN_OUT, baseline, mutant};

/// Mutants per run of the test: about 70 s on 2 shared cores in release (about 60 mutants/s).
const DEFAULT_COUNT: u64 = 4000;
/// The default seed.
const DEFAULT_SEED: u64 = 0x11_F022;
/// A mutant still running after this is killed and reported as a hang.
const TIMEOUT: Duration = Duration::from_secs(10);
/// Address-space limit of a child, KiB.
const MEMORY_LIMIT_KIB: u64 = 4 << 20;
/// Worker threads.
const THREADS: usize = 2;
/// Failing mutants saved per failure class.
const SAVED_PER_CLASS: usize = 3;
/// An error line longer than this is reported (an echoed 10^7-character input is no message).
const MAX_ERROR_LINE: usize = 4096;

/// What a child did.
#[derive(Default)]
struct Outcome {
    code: Option<i32>,
    signal: Option<i32>,
    timed_out: bool,
    stdout: String,
    stderr: String,
    /// `(file name, text)` of the run's `timeseries.csv` and `summary.json`, those present.
    outputs: Vec<(String, String)>,
    /// Whether the run's `--out` folder exists afterwards.
    out_exists: bool,
}

fn env_u64(name: &str) -> Option<u64> {
    let v = std::env::var(name).ok()?;
    let v = v.trim();
    let parsed = match v.strip_prefix("0x") {
        Some(h) => u64::from_str_radix(h, 16),
        None => v.parse(),
    };
    Some(parsed.unwrap_or_else(|e| panic!("{name}={v}: {e}")))
}

/// Write the mutant's files into `dir` and run it there.
fn execute(m: &Mutant, dir: &Path) -> Outcome {
    for (rel, bytes) in &m.files {
        let p = dir.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, bytes).unwrap();
    }
    let (so, se) = (dir.join(".stdout"), dir.join(".stderr"));
    let script = format!("ulimit -v {MEMORY_LIMIT_KIB} 2>/dev/null; exec \"$0\" \"$@\"");
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_hauv"))
        .args(m.cmd.args(&m.scenario))
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&so).unwrap())
        .stderr(std::fs::File::create(&se).unwrap())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let mut nap = Duration::from_micros(200);
    let mut o = Outcome::default();
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break Some(st);
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            o.timed_out = true;
            break None;
        }
        std::thread::sleep(nap);
        nap = (nap * 2).min(Duration::from_millis(5));
    };
    if let Some(st) = status {
        use std::os::unix::process::ExitStatusExt;
        o.code = st.code();
        o.signal = st.signal();
    }
    o.stdout = String::from_utf8_lossy(&std::fs::read(&so).unwrap_or_default()).into_owned();
    o.stderr = String::from_utf8_lossy(&std::fs::read(&se).unwrap_or_default()).into_owned();
    let out = dir.join(RUN_OUT);
    o.out_exists = out.exists();
    for f in ["timeseries.csv", "summary.json"] {
        if let Ok(b) = std::fs::read(out.join(f)) {
            o.outputs.push((f.to_string(), String::from_utf8_lossy(&b).into_owned()));
        }
    }
    o
}

/// The first `nan`, `inf` or `infinity` (any case, any sign) standing as a word of `text`, with
/// some context.
fn non_finite(text: &str) -> Option<String> {
    let b = text.as_bytes();
    let word = |c: u8| c.is_ascii_alphanumeric() || c == b'_';
    let mut i = 0;
    while i < b.len() {
        if word(b[i]) {
            let s = i;
            while i < b.len() && word(b[i]) {
                i += 1;
            }
            let w = &text[s..i];
            if ["nan", "inf", "infinity"].iter().any(|x| w.eq_ignore_ascii_case(x)) {
                let (a, z) = (s.saturating_sub(40), (i + 40).min(b.len()));
                let a = (0..=a).rev().find(|&k| text.is_char_boundary(k)).unwrap_or(0);
                let z = (z..=b.len()).find(|&k| text.is_char_boundary(k)).unwrap_or(b.len());
                return Some(format!("`{w}` in ...{}...", text[a..z].replace('\n', "\\n")));
            }
        } else {
            i += 1;
        }
    }
    None
}

/// The first `n` characters of `s` (whole characters).
fn head(s: &str, n: usize) -> String {
    s.chars().take(n).collect()
}

/// Check one outcome: `Err((class, detail))` names what is wrong.
fn check(cmd: Cmd, o: &Outcome) -> Result<(), (String, String)> {
    let fail = |class: &str, detail: String| Err((class.to_string(), detail));
    if o.timed_out {
        return fail("hang", format!("still running after {} s: killed", TIMEOUT.as_secs()));
    }
    if let Some(sig) = o.signal {
        return fail(&format!("killed by signal {sig}"), "abort, segfault or allocation failure".into());
    }
    let code = o.code.unwrap_or(-1);
    if code == 101 || o.stderr.contains("panicked") {
        return fail("panic", format!("exit {code}"));
    }
    let strict = matches!(cmd, Cmd::Run { strict: true, .. });
    let usage = o.stderr.contains("Usage:");
    match code {
        0 | 1 => {}
        2 if usage => {}
        2 => {
            return fail(
                "exit 2 without a usage error",
                "a requirement failure under --strict should be exit 3".into(),
            );
        }
        3 if strict => {}
        3 => return fail("exit 3 without --strict", String::new()),
        c => return fail("exit status outside {0, 1, 2, 3}", format!("exit {c}")),
    }
    let run = matches!(cmd, Cmd::Run { .. });
    if code == 1 || code == 2 {
        // `warning:` lines (implausible values accepted) may come before the one error line
        let lines: Vec<&str> = o.stderr.trim_end().lines().filter(|l| !l.starts_with("warning: ")).collect();
        if code == 1 && (lines.len() != 1 || !lines[0].starts_with("error: ")) {
            return fail("stderr is not exactly one `error: ` line", format!("{} lines", lines.len()));
        }
        if lines.first().is_some_and(|l| l.len() > MAX_ERROR_LINE) {
            return fail("error message longer than 4096 bytes", format!("{} bytes", lines[0].len()));
        }
        if run && o.out_exists {
            return fail("a refused run left its --out folder", String::new());
        }
        return Ok(());
    }
    // a success (0), or a completed run whose requirements failed under --strict (3)
    if run {
        for f in ["timeseries.csv", "summary.json"] {
            if !o.outputs.iter().any(|(n, _)| n == f) {
                return fail(&format!("exit {code} without {f}"), String::new());
            }
        }
    }
    let streams = [("stdout", &o.stdout), ("stderr", &o.stderr)];
    for (name, text) in
        streams.iter().map(|(n, t)| (*n, t.as_str())).chain(o.outputs.iter().map(|(n, t)| (n.as_str(), t.as_str())))
    {
        if let Some(w) = non_finite(text) {
            return fail(&format!("exit {code} with a non-finite number in {name}"), w);
        }
    }
    Ok(())
}

/// `text` with every digit replaced by `#` and every quoted span (backticks, double quotes) by
/// `_`, so messages that differ only in the values they quote compare equal.
fn normalize(text: &str) -> String {
    let mut out = String::new();
    let mut quote: Option<char> = None;
    for c in text.chars() {
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None if c == '`' || c == '"' => {
                quote = Some(c);
                out.push('_');
            }
            None if c.is_ascii_digit() => out.push('#'),
            None => out.push(c),
        }
    }
    out
}

/// A failure of one mutant.
struct Failure {
    index: u64,
    label: String,
    desc: String,
    command: String,
    class: String,
    detail: String,
    code: String,
    stderr: String,
    saved: Option<PathBuf>,
}

impl Failure {
    /// The class and a digit-free signature of the message: mutants failing the same way group.
    fn group(&self) -> String {
        let first = self.stderr.lines().next().unwrap_or("");
        // drop `error: <file>[:line]: ` and every digit
        let body = first.strip_prefix("error: ").map(|r| r.split_once(": ").map_or(r, |x| x.1)).unwrap_or(first);
        let sig = if let Some(at) = self.stderr.find("panicked at ") {
            head(&self.stderr[at..], 120)
        } else {
            // up to the first quoted value (a quoted input may itself hold quotes)
            let cut = body.find(['`', '"']).map_or(body, |q| &body[..q + 1]);
            let mut sig = head(&normalize(cut), 90);
            if self.class.starts_with("stderr is not") {
                if let Some(last) = self.stderr.trim_end().lines().nth(1) {
                    sig.push_str(&format!(" ... then `{}`", head(&normalize(last), 40)));
                }
            }
            sig
        };
        format!("{} | {}", self.class, sig)
    }

    fn show(&self) -> String {
        format!(
            "{}: {}\n    mutation: {}\n    command:  hauv {}\n    exit:     {}{}\n    stderr:   {}{}",
            self.label,
            self.class,
            self.desc,
            self.command,
            self.code,
            if self.detail.is_empty() { String::new() } else { format!(" ({})", self.detail) },
            head(&self.stderr, 200).replace('\n', "\\n"),
            self.saved.as_ref().map(|p| format!("\n    saved:    {}", p.display())).unwrap_or_default(),
        )
    }
}

struct Shared {
    seed: u64,
    saved: Mutex<BTreeMap<String, usize>>,
    failures: Mutex<Vec<Failure>>,
    /// `(command word, exit)` -> count.
    tally: Mutex<BTreeMap<(String, String), u64>>,
    /// `HAUV_FUZZ_LOG`: a file getting one tab-separated line per mutant.
    log: Option<Mutex<std::fs::File>>,
}

fn save(shared: &Shared, m: &Mutant, f: &Failure) -> Option<PathBuf> {
    {
        let mut s = shared.saved.lock().unwrap();
        let n = s.entry(f.group()).or_insert(0);
        if *n >= SAVED_PER_CLASS {
            return None;
        }
        *n += 1;
    }
    let name = if m.index == u64::MAX {
        let tag: String = format!("{} {} {}", m.label, m.scenario, f.command.split(' ').next().unwrap_or(""))
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        tag
    } else {
        m.index.to_string()
    };
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fuzz-failures/seed-{:x}/{name}", shared.seed));
    let _ = std::fs::remove_dir_all(&dir);
    for (rel, bytes) in &m.files {
        let p = dir.join(rel);
        std::fs::create_dir_all(p.parent()?).ok()?;
        std::fs::write(&p, bytes).ok()?;
    }
    let repro = format!(
        "{}\n\nrun in this folder: hauv {}\n{}",
        f.show(),
        f.command,
        if m.index == u64::MAX {
            String::new()
        } else {
            format!(
                "reproduce: HAUV_FUZZ_SEED=0x{:x} HAUV_FUZZ_ONLY={} cargo test --release --test fuzz_inputs\n",
                shared.seed, m.index
            )
        }
    );
    std::fs::write(dir.join("repro.txt"), repro).ok()?;
    Some(dir)
}

fn run_one(shared: &Shared, m: &Mutant, verbose: bool) {
    let scratch = tempfile::Builder::new().prefix("hauv-fuzz-").tempdir().unwrap();
    let o = execute(m, scratch.path());
    let code = match (o.timed_out, o.signal, o.code) {
        (true, _, _) => "killed at 10 s".to_string(),
        (_, Some(s), _) => format!("signal {s}"),
        (_, _, Some(c)) => c.to_string(),
        _ => "?".into(),
    };
    let word = m.cmd.args("")[0].clone();
    *shared.tally.lock().unwrap().entry((word, code.clone())).or_insert(0) += 1;
    let verdict = check(m.cmd, &o);
    if let Some(log) = &shared.log {
        use std::io::Write;
        let line = format!(
            "{}\t{}\t{code}\t{}\t{}\t{}\n",
            m.index,
            m.cmd.args(&m.scenario).join(" "),
            verdict.as_ref().err().map_or("ok", |e| e.0.as_str()),
            m.desc.replace(['\t', '\n'], " "),
            head(o.stderr.lines().next().unwrap_or(""), 300)
        );
        let _ = log.lock().unwrap().write_all(line.as_bytes());
    }
    if verbose {
        eprintln!(
            "mutant {}: {}\n  hauv {}\n  exit {code}\n  stdout: {}\n  stderr: {}\n  verdict: {:?}",
            m.index,
            m.desc,
            m.cmd.args(&m.scenario).join(" "),
            head(&o.stdout, 400),
            head(&o.stderr, 1000),
            verdict
        );
    }
    if let Err((class, detail)) = verdict {
        let mut f = Failure {
            index: m.index,
            label: m.label.clone(),
            desc: m.desc.clone(),
            command: m.cmd.args(&m.scenario).join(" "),
            class,
            detail,
            code,
            stderr: o.stderr.clone(),
            saved: None,
        };
        f.saved = save(shared, m, &f);
        shared.failures.lock().unwrap().push(f);
    }
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn mutants_of_the_shipped_inputs_fail_cleanly() {
    let seed = env_u64("HAUV_FUZZ_SEED").unwrap_or(DEFAULT_SEED);
    let count = env_u64("HAUV_FUZZ_COUNT").unwrap_or(DEFAULT_COUNT);
    let corpus = Corpus::load(&root());
    let shared = Shared {
        seed,
        saved: Mutex::new(BTreeMap::new()),
        failures: Mutex::new(Vec::new()),
        tally: Mutex::new(BTreeMap::new()),
        log: std::env::var_os("HAUV_FUZZ_LOG").map(|p| Mutex::new(std::fs::File::create(p).unwrap())),
    };
    let t0 = Instant::now();
    if let Ok(only) = std::env::var("HAUV_FUZZ_ONLY") {
        for i in only.split(',').map(|s| s.trim().parse::<u64>().expect("HAUV_FUZZ_ONLY: indices")) {
            run_one(&shared, &mutant(&corpus, seed, i), true);
        }
    } else {
        // the unchanged inputs first: the checks must pass on them, and a shortened scenario that
        // validates must run (else every run mutant would be refused for the wrong reason)
        let cmds = [
            Cmd::Validate,
            Cmd::Body { json: false },
            Cmd::Body { json: true },
            Cmd::Allocation { json: false },
            Cmd::Allocation { json: true },
            Cmd::Run { allow_infeasible: false, strict: false },
        ];
        for i in 0..corpus.scenarios.len() {
            for cmd in cmds {
                run_one(&shared, &baseline(&corpus, i, cmd), false);
            }
        }
        let short_ok = corpus.scenarios.len()
            - shared.failures.lock().unwrap().iter().filter(|f| f.command.starts_with("run ")).count();
        assert!(short_ok > 0, "no shortened scenario runs cleanly");
        // then the pinned mutants, then the random ones
        let pins = Mutex::new(fuzz::PINNED.iter().collect::<Vec<_>>());
        let next = AtomicU64::new(0);
        std::thread::scope(|s| {
            for _ in 0..THREADS {
                s.spawn(|| {
                    loop {
                        let pin = pins.lock().unwrap().pop();
                        if let Some(p) = pin {
                            run_one(&shared, &fuzz::pinned(&corpus, p), false);
                            continue;
                        }
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        if i >= count {
                            break;
                        }
                        run_one(&shared, &mutant(&corpus, seed, i), false);
                    }
                });
            }
        });
    }
    let secs = t0.elapsed().as_secs_f64();
    let tally = shared.tally.into_inner().unwrap();
    let mut stats = String::new();
    for ((w, c), n) in &tally {
        stats.push_str(&format!("  {w:<10} exit {c:<14} {n}\n"));
    }
    eprintln!("fuzz: seed 0x{seed:x}, {count} mutants in {secs:.1} s\n{stats}");
    let mut failures = shared.failures.into_inner().unwrap();
    failures.sort_by_key(|f| f.index);
    if failures.is_empty() {
        return;
    }
    let mut groups: BTreeMap<String, Vec<&Failure>> = BTreeMap::new();
    for f in &failures {
        groups.entry(f.group()).or_default().push(f);
    }
    let mut msg = format!(
        "{} of {count} mutants (seed 0x{seed:x}) failed, in {} classes; the first of each:\n",
        failures.len(),
        groups.len()
    );
    for (g, fs) in &groups {
        let some: Vec<String> = fs.iter().take(12).map(|f| f.index.to_string()).collect();
        msg.push_str(&format!("\n[{} x] {g}\n{}\n    mutants:  {}\n", fs.len(), fs[0].show(), some.join(",")));
    }
    panic!("{msg}");
}

fn outcome(code: i32, stdout: &str, stderr: &str) -> Outcome {
    Outcome { code: Some(code), stdout: stdout.into(), stderr: stderr.into(), ..Outcome::default() }
}

#[test]
fn the_checks_catch_what_they_should() {
    let v = Cmd::Validate;
    let run = Cmd::Run { allow_infeasible: false, strict: false };
    let strict = Cmd::Run { allow_infeasible: false, strict: true };
    let class = |cmd, o: &Outcome| check(cmd, o).err().map(|e| e.0);
    // clean outcomes pass
    assert_eq!(class(v, &outcome(0, "thrusters: information only, 12.5 N\n", "")), None);
    assert_eq!(class(v, &outcome(1, "", "error: s.toml: key `dt`: must be positive\n")), None);
    assert_eq!(class(v, &outcome(2, "", "error: bad flag\n\nUsage: hauv validate\n")), None);
    // each fault is caught
    assert_eq!(class(v, &outcome(101, "", "thread 'main' panicked at src/x.rs:1:1\n")).unwrap(), "panic");
    assert_eq!(class(v, &outcome(1, "", "thread 'main' panicked at src/x.rs:1:1\nerror: x\n")).unwrap(), "panic");
    assert_eq!(class(v, &Outcome { signal: Some(6), ..Outcome::default() }).unwrap(), "killed by signal 6");
    assert_eq!(class(v, &Outcome { timed_out: true, ..Outcome::default() }).unwrap(), "hang");
    assert_eq!(class(v, &outcome(4, "", "error: x\n")).unwrap(), "exit status outside {0, 1, 2, 3}");
    assert_eq!(class(v, &outcome(2, "", "")).unwrap(), "exit 2 without a usage error");
    assert_eq!(class(v, &outcome(3, "", "")).unwrap(), "exit 3 without --strict");
    assert_eq!(class(v, &outcome(1, "", "warning: x\nerror: y\n")), None, "warnings may precede the error");
    assert!(class(v, &outcome(1, "", "error: x\nerror: y\n")).unwrap().contains("one `error: ` line"));
    assert!(class(v, &outcome(1, "", "warning: x\n")).unwrap().contains("one `error: ` line"));
    assert!(class(v, &outcome(1, "", "oops\n")).unwrap().contains("one `error: ` line"));
    assert!(class(v, &outcome(1, "", "")).unwrap().contains("one `error: ` line"));
    assert!(class(v, &outcome(1, "", &format!("error: {}\n", "x".repeat(5000)))).unwrap().contains("longer"));
    assert!(class(v, &outcome(0, "mass: NaN kg\n", "")).unwrap().contains("non-finite number in stdout"));
    assert!(class(v, &outcome(0, "range [-inf, inf]\n", "")).unwrap().contains("non-finite"));
    let mut o = outcome(1, "", "error: x\n");
    o.out_exists = true;
    assert_eq!(class(run, &o).unwrap(), "a refused run left its --out folder");
    let ok_files =
        vec![("timeseries.csv".to_string(), "t,x\n0,1\n".to_string()), ("summary.json".to_string(), "{}".to_string())];
    let mut o = outcome(0, "", "wrote out\n");
    o.outputs = ok_files.clone();
    assert_eq!(class(run, &o), None);
    let mut o = outcome(3, "", "requirements: NOT all met\n");
    o.outputs = ok_files.clone();
    assert_eq!(class(strict, &o), None);
    o.outputs[0].1 = "t,x\n0,NaN\n".into();
    assert!(class(strict, &o).unwrap().contains("non-finite number in timeseries.csv"));
    let mut o = outcome(0, "", "");
    o.outputs = ok_files[1..].to_vec();
    assert_eq!(class(run, &o).unwrap(), "exit 0 without timeseries.csv");
}

#[test]
fn mutants_are_reproducible_and_varied() {
    let corpus = Corpus::load(&root());
    assert!(corpus.scenarios.len() >= 2 && !corpus.params.is_empty());
    let mut descs = std::collections::BTreeSet::new();
    let mut changed = 0;
    let n = 300;
    for i in 0..n {
        let a = mutant(&corpus, 7, i);
        let b = mutant(&corpus, 7, i);
        assert_eq!(a.desc, b.desc);
        assert!(a.files == b.files, "mutant {i} differs between two builds");
        let base = corpus.scenarios.iter().chain(&corpus.short).chain(&corpus.params);
        let target = a.files.last().unwrap();
        if !base.into_iter().any(|s| s.rel == target.0 && s.text.as_bytes() == target.1.as_slice()) {
            changed += 1;
        }
        descs.insert(a.desc);
    }
    assert!(changed == n, "{} of {n} mutants equal a shipped file", n - changed);
    assert!(descs.len() > n as usize * 9 / 10, "only {} distinct mutants of {n}", descs.len());
    assert!(mutant(&corpus, 7, 0).files != mutant(&corpus, 8, 0).files, "the seed changes the mutants");
}

#[test]
fn numbers_inside_strings_and_comments_are_not_mutated() {
    let t = "a = 1 # 2\nb = \"3 \\\" 4\"\nc = [5, -6e-3] # 7\nd = '8'\ne = \"\"\"\n9\n\"\"\"\nf = 10\n";
    let toks: Vec<&str> = fuzz::number_tokens(t).into_iter().map(|r| &t[r]).collect();
    assert_eq!(toks, ["1", "5", "-6e-3", "10"]);
}
