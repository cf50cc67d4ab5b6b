//! Navigation and communication modes end to end: the truth mode (the default) is bit-identical
//! to the runs before navigation existed; EKF and link runs are deterministic and report what
//! they did.

use std::path::Path;

#[path = "common/cli.rs"]
mod cli;
use cli::{hauv, tmp};

fn scen(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name).display().to_string()
}

/// FNV-1a, 64 bit: a fingerprint of a file's bytes.
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// `timeseries.csv` of shipped scenarios as written by the release before navigation and
/// links existed (commit 416faa6), fingerprint and length in bytes. Truth mode with the ideal
/// link must reproduce them bit for bit. A change that moves the physics on purpose changes
/// them too: regenerate them and say so in the commit.
const BEFORE_NAVIGATION: &[(&str, u64, usize)] = &[
    ("paper-trajectory", 0xec58_1c2c_d44b_3189, 9_790_611),
    ("failure-trajectory", 0x9966_e399_09ce_2b4c, 9_728_785),
    ("three-vehicles-box", 0xf1fc_321e_89de_4c9f, 13_162_639),
    ("paper-trajectory-sea-state-4", 0xf351_184c_a59b_e145, 9_626_363),
];

#[test]
fn truth_mode_is_bit_identical_to_the_runs_before_navigation() {
    let d = tmp("truth");
    for (name, hash, len) in BEFORE_NAVIGATION {
        let out = d.join(name);
        let (code, _, err) = hauv(&["run", &scen(&format!("{name}.toml")), "--out", out.to_str().unwrap(), "-q"], &d);
        assert_eq!(code, 0, "{name}: {err}");
        let csv = std::fs::read(out.join("timeseries.csv")).unwrap();
        assert_eq!((fnv1a(&csv), csv.len()), (*hash, *len), "{name}: the truth-mode time series moved");
    }
}
