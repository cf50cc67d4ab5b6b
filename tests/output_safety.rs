//! Safety of outputs: planted symlinks and devices are never written through or replaced, a
//! `--force` run replaces the old run whole, and an interrupted run leaves no trace.

#[path = "common/cli.rs"]
mod cli;
use cli::{hauv, tmp};

use std::path::Path;

fn scenario() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper-trajectory.toml").to_string()
}

/// Every entry of `dir` (names), sorted.
fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

#[test]
fn force_replaces_the_old_run_whole() {
    let d = tmp("force");
    let (code, _, err) = hauv(&["run", &scenario(), "--out", "r", "-q"], &d);
    assert_eq!(code, 0, "{err}");
    std::fs::write(d.join("r/stale-from-an-older-version.txt"), "old").unwrap();
    let (code, _, err) = hauv(&["run", &scenario(), "--out", "r", "--force", "-q", "--no-plots"], &d);
    assert_eq!(code, 0, "{err}");
    // only the new run: no stale file, no plots or report from the earlier run
    assert_eq!(entries(&d.join("r")), ["summary.json", "timeseries.csv", "timeseries.schema.json"]);
    // and nothing else beside it (no staging or old folder left behind)
    assert_eq!(entries(&d), ["r"]);
}

#[cfg(unix)]
#[test]
fn symlinks_and_devices_are_never_written_through_or_replaced() {
    let d = tmp("links");
    let target = d.join("precious.txt");
    std::fs::write(&target, "keep me").unwrap();
    // a run directory that is a symlink (to a folder, or dangling)
    std::fs::create_dir(d.join("elsewhere")).unwrap();
    std::os::unix::fs::symlink(d.join("elsewhere"), d.join("link-dir")).unwrap();
    std::os::unix::fs::symlink(d.join("nowhere"), d.join("dangling")).unwrap();
    for out in ["link-dir", "dangling"] {
        let (code, _, err) = hauv(&["run", &scenario(), "--out", out, "--force", "-q", "--no-plots"], &d);
        assert_eq!(code, 1, "{out}: {err}");
        assert!(err.contains("is a symlink"), "{out}: {err}");
    }
    assert!(entries(&d.join("elsewhere")).is_empty(), "nothing written through the link");
    assert!(!d.join("nowhere").exists());
    // a device node survives --force
    let (code, _, err) = hauv(&["run", &scenario(), "--out", "/dev/null", "--force", "-q", "--no-plots"], &d);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("not a directory"), "{err}");
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device_like());
    // hauv trajectory: a symlink at the destination is refused, its target untouched
    std::fs::write(d.join("w.json"), r#"{"times": [0, 1], "values": [0, 1]}"#).unwrap();
    std::os::unix::fs::symlink(&target, d.join("out.csv")).unwrap();
    let (code, _, err) = hauv(&["trajectory", "w.json", "--out", "out.csv", "--force"], &d);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("not a regular file"), "{err}");
    // a link planted at the old fixed temporary name is never used either
    std::os::unix::fs::symlink(&target, d.join("fresh.csv.tmp")).unwrap();
    let (code, _, err) = hauv(&["trajectory", "w.json", "--out", "fresh.csv"], &d);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me");
    assert!(std::fs::read_to_string(d.join("fresh.csv")).unwrap().starts_with("t,"));
    assert!(!entries(&d).iter().any(|e| e.starts_with(".hauv-")), "{:?}", entries(&d));
}

/// `FileType::is_char_device` lives in an extension trait; spelled out here.
trait CharDevice {
    fn is_char_device_like(&self) -> bool;
}

impl CharDevice for std::fs::FileType {
    fn is_char_device_like(&self) -> bool {
        use std::os::unix::fs::FileTypeExt;
        self.is_char_device()
    }
}

#[cfg(unix)]
#[test]
fn sigterm_and_sigint_leave_no_trace() {
    for (sig, code) in [("-TERM", 143), ("-INT", 130)] {
        let d = tmp("signal");
        // a long run: the paper mission held for 2000 s (200 000 steps)
        let text = std::fs::read_to_string(scenario())
            .unwrap()
            .replace("duration = 40.0", "duration = 2000.0")
            .replace("../params/minerva.toml", concat!(env!("CARGO_MANIFEST_DIR"), "/params/minerva.toml"));
        std::fs::write(d.join("long.toml"), text).unwrap();
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_hauv"))
            .args(["run", "long.toml", "--out", "r", "-q"])
            .current_dir(&*d)
            .spawn()
            .unwrap();
        // let it start writing (the run itself takes well over a second)
        std::thread::sleep(std::time::Duration::from_millis(700));
        let pid = child.id().to_string();
        std::process::Command::new("kill").args([sig, &pid]).status().unwrap();
        let status = child.wait().unwrap();
        // the handler ran (it removes what the run created, then exits with 128 + the signal)
        assert_eq!(status.code(), Some(code), "{sig}: {status:?}");
        assert_eq!(entries(&d), ["long.toml"], "{sig}: trace left: {:?}", entries(&d));
    }
}

#[cfg(unix)]
#[test]
fn a_full_or_closed_stdout_or_stderr_is_exit_1_never_a_panic() {
    use std::process::{Command, Stdio};
    let full = || Stdio::from(std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap());
    let bin = env!("CARGO_BIN_EXE_hauv");
    // output lost to a full device: exit 1 with the reason on stderr
    for args in [vec!["body"], vec!["allocation"], vec!["validate", &scenario()], vec!["--help"]] {
        let o = Command::new(bin).args(&args).stdout(full()).output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    }
    // an error reported to a full stderr: still exit 1, not 101
    let o = Command::new(bin).args(["validate", "does-not-exist.toml"]).stderr(full()).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    // a reader that goes away early ends the output quietly
    let mut child = Command::new(bin).args(["body"]).stdout(Stdio::piped()).spawn().unwrap();
    drop(child.stdout.take());
    assert_eq!(child.wait().unwrap().code(), Some(0));
    // and a closed stderr pipe does not panic either
    let mut child = Command::new(bin).args(["validate", "does-not-exist.toml"]).stderr(Stdio::piped()).spawn().unwrap();
    drop(child.stderr.take());
    assert_eq!(child.wait().unwrap().code(), Some(1));
}

#[cfg(unix)]
#[test]
fn a_fifo_or_a_device_as_input_is_refused_at_once() {
    let d = tmp("reads");
    let fifo = d.join("scenario.toml");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let t0 = std::time::Instant::now();
    for args in [
        vec!["validate", "scenario.toml"],
        vec!["run", "scenario.toml", "-q"],
        vec!["validate", "/dev/zero"],
        vec!["trajectory", "/dev/zero"],
        vec!["trajectory", "/dev/urandom"],
    ] {
        let (code, _, err) = hauv(&args, &d);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(err.contains("not a regular file"), "{args:?}: {err}");
    }
    assert!(t0.elapsed().as_secs_f64() < 5.0, "refused at once, took {:?}", t0.elapsed());
    // a waypoint file over --max-input-mb is refused with its size
    std::fs::write(d.join("big.json"), vec![b' '; 2 << 20]).unwrap();
    let (code, _, err) = hauv(&["trajectory", "big.json", "--max-input-mb", "1"], &d);
    assert_eq!(code, 1);
    assert!(err.contains("2097152 bytes, more than the 1048576"), "{err}");
}

/// A small tmpfs mounted for one test and unmounted when dropped (also when the test fails).
#[cfg(target_os = "linux")]
struct SmallDisk(cli::Scratch);

#[cfg(target_os = "linux")]
impl SmallDisk {
    /// `None` (with the reason) when this process may not mount: the test is then skipped.
    fn mount(kib: u32) -> Result<Self, String> {
        use std::os::unix::fs::MetadataExt as _;
        let uid = std::fs::metadata("/proc/self").map_err(|e| e.to_string())?.uid();
        if uid != 0 {
            return Err(format!("not root (uid {uid})"));
        }
        let d = tmp("disk");
        let o = std::process::Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={kib}k"), "tmpfs"])
            .arg(&*d)
            .output()
            .map_err(|e| format!("mount: {e}"))?;
        if !o.status.success() {
            return Err(format!("mount: {}", String::from_utf8_lossy(&o.stderr).trim()));
        }
        Ok(Self(d))
    }
}

#[cfg(target_os = "linux")]
impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount").arg(&*self.0).status();
    }
}

/// A full disk (issue 16): the paper run's time series (a few MB) does not fit a 512 KiB
/// tmpfs. The run, `robustness` and `trajectory` must each fail with exit 1 and a message naming
/// the destination (not a hidden temporary), and leave the disk exactly as empty as before.
#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_leaves_no_trace() {
    let disk = match SmallDisk::mount(512) {
        Ok(d) => d,
        Err(why) => {
            eprintln!("SKIPPED a_full_disk_leaves_no_trace: cannot mount a tmpfs ({why})");
            return;
        }
    };
    let root: &Path = &disk.0;
    // missing parents are created for the run and removed again with it
    let (code, _, err) = hauv(&["run", &scenario(), "--out", "a/b/r", "-q"], root);
    assert_eq!(code, 1, "run: {err}");
    assert!(err.contains("a/b/r/timeseries.csv") && err.contains("No space left"), "run: {err}");
    assert!(!err.contains(".hauv-"), "run names a temporary: {err}");
    assert!(entries(root).is_empty(), "run left {:?}", entries(root));

    let (code, _, err) = hauv(&["robustness", &scenario(), "--random", "1", "--out", "s", "-q"], root);
    // robustness output is small: fill the disk first so that it, too, meets a full disk
    if code == 0 {
        std::fs::remove_dir_all(root.join("s")).unwrap();
        let filler = vec![0u8; 4096];
        let mut f = std::fs::File::create(root.join("filler")).unwrap();
        while std::io::Write::write_all(&mut f, &filler).is_ok() {}
        drop(f);
        let (code, _, err) = hauv(&["robustness", &scenario(), "--random", "1", "--out", "s", "-q"], root);
        assert_eq!(code, 1, "robustness: {err}");
        assert!(!err.contains(".hauv-"), "robustness names a temporary: {err}");
        assert_eq!(entries(root), ["filler"], "robustness left files");
        std::fs::remove_file(root.join("filler")).unwrap();
    } else {
        assert_eq!(code, 1, "robustness: {err}");
        assert!(entries(root).is_empty(), "robustness left {:?}", entries(root));
    }

    let w = root.join("w.json");
    let json = r#"{"times": [0, 1000], "values": [0, 1], "names": ["x"]}"#;
    std::fs::write(&w, json).unwrap();
    let (code, _, err) = hauv(&["trajectory", "w.json", "--dt", "0.001", "--out", "w.csv"], root);
    assert_eq!(code, 1, "trajectory: {err}");
    assert!(err.contains("w.csv") && !err.contains(".hauv-"), "trajectory: {err}");
    assert_eq!(entries(root), ["w.json"], "trajectory left files");
}

/// `trajectory --out` interrupted while it writes (its random temporary exists and grows) leaves
/// nothing; SIGTERM exits 143.
#[test]
fn an_interrupted_trajectory_leaves_no_trace() {
    let d = tmp("traj-signal");
    std::fs::write(d.join("w.json"), r#"{"times": [0, 1000], "values": [[0, 0], [1, 1]], "names": ["x", "y"]}"#)
        .unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_hauv"))
        .args(["trajectory", "w.json", "--dt", "1e-4", "--out", "w.csv"])
        .current_dir(&*d)
        .stderr(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // wait until the temporary is being written (10 million rows take several seconds)
    let t0 = std::time::Instant::now();
    let writing = loop {
        let tmp_len = std::fs::read_dir(&*d)
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().starts_with(".hauv-trajectory-"))
            .map(|e| e.metadata().map(|m| m.len()).unwrap_or(0))
            .max();
        if tmp_len.is_some_and(|n| n > 0) {
            break true;
        }
        if t0.elapsed().as_secs() > 20 || child.try_wait().unwrap().is_some() {
            break false;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    assert!(writing, "the temporary never appeared beside w.csv");
    std::process::Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(143), "{status:?}");
    assert_eq!(entries(&d), ["w.json"], "trace left");
}

/// An existing empty `--out` folder is used (it was refused after the whole run as "changed");
/// errors about a destination that cannot be made name it, never a temporary; result files get
/// the permissions of any file the user creates (not `tempfile`'s 0600).
#[cfg(unix)]
#[test]
fn destinations_empty_missing_and_permissions() {
    use std::os::unix::fs::PermissionsExt as _;
    let d = tmp("dest");
    let open_loop = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/open-loop-thrusters.toml");
    std::fs::create_dir(d.join("empty")).unwrap();
    let (code, _, err) = hauv(&["run", open_loop, "--out", "empty", "-q", "--no-plots"], &d);
    assert_eq!(code, 0, "{err}");
    assert_eq!(entries(&d.join("empty")), ["summary.json", "timeseries.csv", "timeseries.schema.json"]);

    std::fs::write(d.join("w.json"), r#"{"times": [0, 10], "values": [0, 1]}"#).unwrap();
    std::fs::write(d.join("a-file"), "x").unwrap();
    for out in ["nodir/x.csv", "a-file/x.csv"] {
        let (code, _, err) = hauv(&["trajectory", "w.json", "--out", out], &d);
        assert_eq!(code, 1, "{out}: {err}");
        assert!(err.starts_with(&format!("error: {out}: ")) && !err.contains(".hauv-"), "{out}: {err}");
    }
    let (code, _, err) = hauv(&["run", open_loop, "--out", "a-file/r", "-q"], &d);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("a-file/r") && !err.contains(".hauv-"), "{err}");

    let (code, _, err) = hauv(&["trajectory", "w.json", "--out", "w.csv"], &d);
    assert_eq!(code, 0, "{err}");
    let mode = |p: &str| std::fs::metadata(d.join(p)).unwrap().permissions().mode() & 0o777;
    // a-file was created by this test process: the same umask, the same mode
    assert_eq!(mode("w.csv"), mode("a-file"), "trajectory --out permissions");
    assert_eq!(mode("empty/summary.json"), mode("a-file"), "run file permissions");
    // a limit of 2^44 MiB must not wrap the byte count to zero
    let (code, _, err) = hauv(&["trajectory", "w.json", "--max-input-mb", "17592186044416"], &d);
    assert_eq!(code, 0, "{err}");
}
