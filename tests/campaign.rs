//! Campaigns end to end on a short mission (`tests/data/campaign/`): shards merged equal the
//! unsharded run, the thread count changes nothing, a rerun reproduces its record, an
//! interrupted campaign leaves whole rows and `--resume` finishes it identically, and the
//! adaptive stop is deterministic.

use std::path::{Path, PathBuf};
use std::process::Command;

use hauv::app::campaign::record::{RunMeasures, split_csv};

/// A `runs.csv` line's fields, owned.
fn fields(line: &str) -> Vec<String> {
    split_csv(line).into_iter().map(std::borrow::Cow::into_owned).collect()
}
use hauv::app::campaign::{CampaignOptions, CampaignSpec, Shard, run_campaign, run_draws};
use hauv::app::{RunOptions, run_scenario};

const CAMPAIGN: &str = "tests/data/campaign/short.toml";

/// The files that must be identical between equivalent campaign directories.
const RESULTS: [&str; 6] = ["runs.csv", "runs.parquet", "series.csv", "envelope.csv", "campaign.json", "manifest.json"];

fn hauv(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hauv")).args(args).output().unwrap()
}

fn ok(args: &[&str]) {
    let out = hauv(args);
    assert!(out.status.success(), "hauv {args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn same(a: &Path, b: &Path) {
    let bytes = |p: &Path| std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    for f in RESULTS {
        assert!(bytes(&a.join(f)) == bytes(&b.join(f)), "{f} differs between {} and {}", a.display(), b.display());
    }
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn shards_merged_equal_the_unsharded_run_and_threads_change_nothing() {
    let t = tempfile::tempdir().unwrap();
    let one = t.path().join("one");
    let two = t.path().join("two");
    ok(&["campaign", CAMPAIGN, "--out", s(&one), "--threads", "1", "-q"]);
    ok(&["campaign", CAMPAIGN, "--out", s(&two), "--threads", "2", "-q"]);
    same(&one, &two);
    let shards: Vec<PathBuf> = (0..3).map(|k| t.path().join(format!("shard-{k}"))).collect();
    for (k, d) in shards.iter().enumerate() {
        ok(&["campaign", CAMPAIGN, "--shard", &format!("{k}/3"), "--out", s(d), "--threads", "2", "-q"]);
    }
    let merged = t.path().join("merged");
    // in another order than the shard order: the merge sorts them
    ok(&["campaign", "merge", s(&shards[2]), s(&shards[0]), s(&shards[1]), "--out", s(&merged), "-q"]);
    same(&one, &merged);
    // the campaign is not trivial: some runs pass, some fail, every column is filled
    let runs = read(&one.join("runs.csv"));
    let lines: Vec<&str> = runs.lines().collect();
    assert_eq!(lines.len(), 25);
    let passes = lines[1..].iter().filter(|l| fields(l).iter().rev().nth(2).is_some_and(|p| p == "1")).count();
    assert!(passes > 0 && passes < 24, "{passes} of 24 pass");
    // the report: self-contained, with the verdict, the figures and the rerun commands
    let html = read(&one.join("report.html"));
    assert!(html.contains("95% interval") && html.contains("<svg") && !html.contains("<script"));
    assert!(html.contains(&format!("hauv campaign rerun {} --run", one.display())));
    assert_eq!(read(&merged.join("report.html")).matches("<svg").count(), html.matches("<svg").count());
    // a shard missing, or given twice, is refused
    let out = hauv(&["campaign", "merge", s(&shards[0]), s(&shards[1]), "--out", s(&t.path().join("m2"))]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("shards 2/3 are missing"));
    let out =
        hauv(&["campaign", "merge", s(&shards[0]), s(&shards[0]), s(&shards[1]), "--out", s(&t.path().join("m3"))]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("given twice"));
}

#[test]
fn runs_parquet_holds_every_cell_of_runs_csv_typed() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("c");
    ok(&["campaign", CAMPAIGN, "--out", s(&dir), "--threads", "2", "-q", "--no-report"]);
    let runs = read(&dir.join("runs.csv"));
    let header = fields(runs.lines().next().unwrap());
    let rows: Vec<Vec<String>> = runs.lines().skip(1).map(fields).collect();
    let file = std::fs::File::open(dir.join("runs.parquet")).unwrap();
    let reader = SerializedFileReader::new(file).unwrap();
    let meta = reader.metadata().file_metadata();
    assert_eq!(meta.num_rows(), 24);
    let names: Vec<&str> = meta.schema_descr().columns().iter().map(|c| c.name()).collect();
    assert_eq!(names, header.iter().map(String::as_str).collect::<Vec<_>>(), "the columns, in runs.csv's order");
    // every column's type and whether it may be null
    use parquet::basic::Type as P;
    let first_metric = header.iter().position(|h| h == "max_error_x").unwrap();
    let first_req = header.iter().position(|h| h.starts_with("req.")).unwrap();
    for (k, c) in meta.schema_descr().columns().iter().enumerate() {
        let name = c.name();
        let want = match name {
            "index" | "grid_point" => (P::INT64, false),
            "allocation.method" | "first_failing" | "error" => (P::BYTE_ARRAY, true),
            "pass" => (P::BOOLEAN, false),
            _ if k >= first_req => (P::BOOLEAN, true),
            // the drawn numbers and the metrics
            _ if k >= 2 && k < first_req => (P::DOUBLE, true),
            _ => panic!("unexpected column {name}"),
        };
        assert_eq!((c.physical_type(), c.self_type().is_optional()), want, "column {name}");
    }
    let mut kinds = std::collections::HashSet::new();
    for (k, row) in reader.get_row_iter(None).unwrap().enumerate() {
        let row = row.unwrap();
        let fields: Vec<&Field> = row.get_column_iter().map(|(_, f)| f).collect();
        assert_eq!(fields.len(), header.len());
        for ((field, cell), name) in fields.iter().zip(&rows[k]).zip(&header) {
            let at = format!("row {k}, column {name}: {field:?} against `{cell}`");
            assert_eq!(cell.is_empty(), matches!(field, Field::Null), "{at}: an empty cell is null, and only it");
            match field {
                Field::Null => assert!(cell.is_empty(), "{at}"),
                Field::Bool(b) => assert_eq!(cell, if *b { "1" } else { "0" }, "{at}"),
                Field::Long(i) => assert_eq!(cell, &i.to_string(), "{at}"),
                // the same f64, bit for bit
                Field::Double(x) => assert_eq!(x.to_bits(), cell.parse::<f64>().unwrap().to_bits(), "{at}"),
                Field::Str(v) => assert_eq!(v, cell, "{at}"),
                other => panic!("{at}: unexpected {other:?}"),
            }
            kinds.insert(std::mem::discriminant(*field));
        }
        // the typed columns: counts, the chosen method as text, metrics as numbers, flags
        assert!(matches!(fields[0], Field::Long(i) if *i == k as i64));
        let method = header.iter().position(|h| h == "allocation.method").unwrap();
        assert!(matches!(fields[method], Field::Str(_)), "{:?}", fields[method]);
        let pass = header.iter().position(|h| h == "pass").unwrap();
        assert!(matches!(fields[pass], Field::Bool(_)));
    }
    assert_eq!(kinds.len(), 5, "nulls, flags, counts, numbers and text all occur");
    assert!(first_metric > 2);
    // a complete directory without the table (an earlier version's) gets it on --resume
    let table = std::fs::read(dir.join("runs.parquet")).unwrap();
    std::fs::remove_file(dir.join("runs.parquet")).unwrap();
    ok(&["campaign", CAMPAIGN, "--out", s(&dir), "--resume", "-q", "--no-report"]);
    assert!(std::fs::read(dir.join("runs.parquet")).unwrap() == table, "the same table, byte for byte");
}

#[test]
fn a_rerun_reproduces_its_record_exactly() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("c");
    let spec = CampaignSpec::load(Path::new(CAMPAIGN)).unwrap();
    let out =
        run_campaign(&spec, &CampaignOptions { threads: 2, shard: None, out: dir.clone(), resume: false }, &mut |_| {})
            .unwrap();
    assert_eq!(out.stats.runs, 24);
    let runs = read(&dir.join("runs.csv"));
    let rows: Vec<Vec<String>> = runs.lines().skip(1).map(fields).collect();
    let header = fields(runs.lines().next().unwrap());
    let first_metric = header.iter().position(|h| h == "max_error_x").unwrap();
    for i in [0u64, 5, 23] {
        // the full run (feasibility, summary, every recorder) gives the campaign's metrics
        let (draws, s) = run_draws(&spec, i).unwrap();
        let summary =
            run_scenario(&s, &RunOptions { perturbation: None, allow_infeasible: true }, &mut hauv::record::NoRecorder)
                .unwrap();
        let cl = summary.closed_loop.unwrap();
        let record = hauv::app::campaign::RunRecord {
            index: i,
            grid_point: 0,
            draws,
            outcome: Ok(RunMeasures::new(&cl.metrics, &cl.requirements)),
        };
        let again = fields(record.csv_row().trim_end());
        assert_eq!(again, rows[i as usize], "run {i}");
        assert!(again[first_metric].parse::<f64>().unwrap() > 0.0);
    }
    // and the command writes the run's directory and checks the same
    let rerun = t.path().join("run-5");
    let o = hauv(&["campaign", "rerun", s(&dir), "--run", "5", "--out", s(&rerun), "--no-plots"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("identical to its row in runs.csv"));
    assert!(rerun.join("timeseries.csv").exists() && rerun.join("summary.json").exists());
    let o = hauv(&["campaign", "rerun", s(&dir), "--run", "24", "--out", s(&t.path().join("x"))]);
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn an_interrupted_campaign_keeps_whole_rows_and_resume_finishes_it_identically() {
    let t = tempfile::tempdir().unwrap();
    // a longer campaign of the same file: 1000 runs on one thread take several seconds, well
    // past the first checkpoint (written after 1 s), however fast the machine
    let text = read(Path::new(CAMPAIGN)).replace("runs = 24", "runs = 1000");
    let file = Path::new("tests/data/campaign").join(format!("long-{}.toml", std::process::id()));
    std::fs::write(&file, text).unwrap();
    let _cleanup = RemoveOnDrop(file.clone());
    let full = t.path().join("full");
    ok(&["campaign", s(&file), "--out", s(&full), "--threads", "2", "-q"]);
    let cut = t.path().join("cut");
    let mut child = Command::new(env!("CARGO_BIN_EXE_hauv"))
        .args(["campaign", s(&file), "--out", s(&cut), "--threads", "1", "-q"])
        .spawn()
        .unwrap();
    // wait for a checkpoint with some rows, then kill it (SIGKILL: no chance to tidy up)
    let start = std::time::Instant::now();
    loop {
        let rows = std::fs::read_to_string(cut.join("checkpoint.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["rows"].as_u64())
            .unwrap_or(0);
        if rows > 0 {
            break;
        }
        assert!(start.elapsed().as_secs() < 50, "no checkpoint");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!cut.join("runs.csv").exists(), "the campaign finished before it was killed");
    let part = read(&cut.join("runs.csv.part"));
    let width = fields(part.lines().next().unwrap()).len();
    assert!(part.ends_with('\n'), "a partial row");
    for (k, l) in part.lines().enumerate() {
        assert_eq!(fields(l).len(), width, "row {k}");
    }
    let whole = part.lines().count() - 1;
    assert!(whole < 1000, "{whole} rows");
    // a row cut in the middle (as after a crash in a write) is dropped by --resume
    std::fs::write(
        cut.join("runs.csv.part"),
        format!("{part}{}", &read(&full.join("runs.csv")).lines().nth(whole + 1).unwrap()[..20]),
    )
    .unwrap();
    ok(&["campaign", s(&file), "--out", s(&cut), "--threads", "2", "--resume", "-q"]);
    same(&full, &cut);
    // resuming a complete campaign changes nothing
    ok(&["campaign", s(&file), "--out", s(&cut), "--resume", "-q"]);
    same(&full, &cut);
    // without --resume, a used directory is refused
    let o = hauv(&["campaign", s(&file), "--out", s(&cut)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
}

struct RemoveOnDrop(PathBuf);
impl Drop for RemoveOnDrop {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

#[test]
fn the_adaptive_stop_ends_at_the_same_run_for_any_thread_count() {
    let t = tempfile::tempdir().unwrap();
    let mut text = read(Path::new(CAMPAIGN)).replace("runs = 24", "runs = 400");
    // a wide target: the two-sided interval of 24 of 24 or so is narrower than 0.45
    text.push_str("\n[stop]\nwidth = 0.45\nmin_runs = 12\nevery = 6\n");
    let file = Path::new("tests/data/campaign").join(format!("stop-{}.toml", std::process::id()));
    std::fs::write(&file, text).unwrap();
    let _cleanup = RemoveOnDrop(file.clone());
    let spec = CampaignSpec::load(&file).unwrap();
    let mut runs = Vec::new();
    for threads in [1, 2] {
        let dir = t.path().join(format!("t{threads}"));
        let out = run_campaign(
            &spec,
            &CampaignOptions { threads, shard: None, out: dir.clone(), resume: false },
            &mut |_| {},
        )
        .unwrap();
        assert!(out.stats.stopped_early);
        assert!(out.stats.all_requirements.width() < 0.45);
        // it stopped at the first check that met the target: the one before did not
        let n = out.stats.runs;
        assert!(n % 6 == 0 && (12..400).contains(&n), "{n}");
        runs.push(read(&dir.join("runs.csv")));
    }
    assert_eq!(runs[0], runs[1]);
    // a stop rule is for one process: refused with a shard
    let e = run_campaign(
        &spec,
        &CampaignOptions {
            threads: 1,
            shard: Some(Shard { index: 0, count: 2 }),
            out: t.path().join("s"),
            resume: false,
        },
        &mut |_| {},
    )
    .unwrap_err();
    assert!(e.to_string().contains("--shard"), "{e}");
}

#[test]
fn zero_failures_in_299_runs_bound_the_failure_probability_at_one_percent() {
    use hauv::analysis::binomial::ProportionInterval;
    let ci = ProportionInterval::clopper_pearson(299, 299, 0.95);
    // the one-sided 95% bound (success-run theorem): 1 - 0.05^(1/299) = 0.00997
    let upper_fail = 1.0 - ci.one_sided_lower;
    assert!((upper_fail - (1.0 - 0.05f64.powf(1.0 / 299.0))).abs() < 1e-12);
    assert!((upper_fail - 0.01).abs() < 5e-5, "{upper_fail}");
    // two-sided: 1 - (alpha/2)^(1/n)
    assert!((1.0 - ci.lower - (1.0 - 0.025f64.powf(1.0 / 299.0))).abs() < 1e-12);
}

#[test]
fn a_sweep_runs_the_same_draws_at_every_grid_point_and_draws_act_like_set() {
    let t = tempfile::tempdir().unwrap();
    let text = format!(
        "{}\n[[sweep]]\nkey = \"control.gains.z.kp\"\nvalues = [8000.0, 14000.0]\n[families.thruster_failure]\ntime = [2.0, 8.0]\n[families.seeds]\nnavigation = true\n",
        read(Path::new(CAMPAIGN)).replace("runs = 24", "runs = 5")
    );
    let file = Path::new("tests/data/campaign").join(format!("sweep-{}.toml", std::process::id()));
    std::fs::write(&file, text).unwrap();
    let _cleanup = RemoveOnDrop(file.clone());
    let spec = CampaignSpec::load(&file).unwrap();
    assert_eq!((spec.grid_points(), spec.total_runs()), (2, 10));
    let dir = t.path().join("c");
    let out =
        run_campaign(&spec, &CampaignOptions { threads: 2, shard: None, out: dir.clone(), resume: false }, &mut |_| {})
            .unwrap();
    assert_eq!(out.stats.grid.len(), 2);
    assert_eq!(out.stats.grid[1].values["control.gains.z.kp"], "14000");
    let runs = read(&dir.join("runs.csv"));
    let header = fields(runs.lines().next().unwrap());
    let rows: Vec<Vec<String>> = runs.lines().skip(1).map(fields).collect();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    let (kp_z, kp_x, failure, first_metric) =
        (col("control.gains.z.kp"), col("control.gains.x.kp"), col("thruster_failure.time"), col("max_error_x"));
    for m in 0..5 {
        let (a, b) = (&rows[m], &rows[5 + m]);
        assert_eq!((a[1].as_str(), b[1].as_str()), ("0", "1"));
        assert_eq!((a[kp_z].as_str(), b[kp_z].as_str()), ("8000", "14000"));
        // common random numbers: every draw the same at both grid points
        assert_eq!(a[kp_z + 1..first_metric], b[kp_z + 1..first_metric], "run {m}");
        let t_fail: f64 = a[failure].parse().unwrap();
        assert!((2.0..8.0).contains(&t_fail));
    }
    // a drawn key reaches the scenario exactly like --set KEY=VALUE
    let (_, s) = run_draws(&spec, 7).unwrap();
    let kp: f64 = rows[7][kp_x].parse().unwrap();
    assert_eq!(s.closed_loop().unwrap().gains.x.kp, kp);
    assert_eq!(s.closed_loop().unwrap().gains.z.kp, 14000.0);
    let by_set = hauv::scenario::load_with(
        &spec.scenario_path,
        &hauv::scenario::Overrides::parse(&[format!("control.gains.x.kp={kp:?}")]).unwrap(),
    )
    .unwrap();
    assert_eq!(by_set.closed_loop().unwrap().gains.x.kp, kp);
    assert_eq!(s.allocation.failures.len(), 1);
    assert!(s.plant_parts.is_some(), "the plant families change the plant's parts");
}
