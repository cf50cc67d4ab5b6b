//! Where a run came from: the program version, the git commit it was built from, the scenario's
//! source and SHA-256, and when it ran (UTC). Serialized into `summary.json` and shown in the
//! report, so a result can be traced back to the exact program and input that produced it.
//!
//! SHA-256 is implemented here from its specification (NIST FIPS 180-4, *Secure Hash Standard*,
//! 2015, sections 4.1.2, 4.2.2, 5.1.1, 5.3.3 and 6.2) to keep the dependency list short; the
//! tests check it against the standard's own examples. The UTC date is computed from the Unix
//! time with the proleptic Gregorian calendar (400-year cycles of 146 097 days).

use std::time::{SystemTime, UNIX_EPOCH};

use serde::Serialize;

use crate::scenario::Scenario;

/// The git commit the program was built from (`HEAD` at build time, set by `build.rs`), or
/// `None` when it was built outside a git checkout.
pub const GIT_COMMIT: Option<&str> = option_env!("HAUV_GIT_COMMIT");

/// `Some(true)` when tracked files differed from [`GIT_COMMIT`] at build time (set by `build.rs`).
pub const GIT_DIRTY: Option<&str> = option_env!("HAUV_GIT_DIRTY");

/// The provenance of one run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Provenance {
    /// The hauv version (`CARGO_PKG_VERSION`).
    pub hauv_version: String,
    /// The git commit hauv was built from (40 hex digits), `null` when unknown.
    pub git_commit: Option<String>,
    /// Whether the build had uncommitted changes to tracked files (`null` when unknown): a
    /// `true` here means the commit alone does not reproduce the program.
    pub git_dirty: Option<bool>,
    /// Where the scenario came from, as the user gave it (a path or `<built-in>`).
    pub scenario_source: String,
    /// SHA-256 of the scenario file's exact text (UTF-8 bytes), 64 lowercase hex digits.
    pub scenario_sha256: String,
    /// When the run started, UTC, ISO 8601 (`YYYY-MM-DDThh:mm:ssZ`).
    pub run_at_utc: String,
    /// The parameter file of a composed body, as the scenario names it.
    pub parameter_file: Option<String>,
    /// SHA-256 of the parameter file's exact text, as the scenario's.
    pub parameter_sha256: Option<String>,
    /// The `--set KEY=VALUE` overrides applied on top of the files, in order.
    pub overrides: Vec<String>,
    /// Every how many steps `timeseries.csv` has a row (`--record-every`; 1: every step).
    pub record_every: usize,
}

impl Provenance {
    /// The provenance of a run of `s` starting now.
    pub fn for_scenario(s: &Scenario) -> Self {
        Self {
            parameter_file: match &s.body {
                crate::scenario::Body::Composed { file, .. } => Some(file.display().to_string()),
                crate::scenario::Body::Explicit(_) => None,
            },
            parameter_sha256: s.parameter_text.as_ref().map(|t| sha256_hex(t.as_bytes())),
            overrides: s.overrides.clone(),
            ..Self::new(&s.source.display().to_string(), &s.text, SystemTime::now())
        }
    }

    /// The same provenance for a `timeseries.csv` thinned to every `n`-th step.
    pub fn recording_every(self, n: usize) -> Self {
        Self { record_every: n.max(1), ..self }
    }

    /// The provenance of a run of the scenario `text` read from `source`, started at `at`.
    /// A time before 1970 (a clock set wrong) is written as the epoch itself.
    pub fn new(source: &str, text: &str, at: SystemTime) -> Self {
        let secs = at.duration_since(UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
        Self {
            hauv_version: env!("CARGO_PKG_VERSION").to_string(),
            git_commit: GIT_COMMIT.map(str::to_string),
            git_dirty: GIT_DIRTY.map(|d| d == "true"),
            scenario_source: source.to_string(),
            scenario_sha256: sha256_hex(text.as_bytes()),
            run_at_utc: utc_iso8601(secs),
            parameter_file: None,
            parameter_sha256: None,
            overrides: Vec::new(),
            record_every: 1,
        }
    }
}

/// `secs` seconds after 1970-01-01T00:00:00Z as `YYYY-MM-DDThh:mm:ssZ`.
pub fn utc_iso8601(secs: u64) -> String {
    let (days, rem) = (secs / 86_400, secs % 86_400);
    let (y, m, d) = civil_date(days);
    format!("{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z", rem / 3600, rem % 3600 / 60, rem % 60)
}

/// The Gregorian (year, month 1-12, day 1-31) `days` days after 1970-01-01.
fn civil_date(days: u64) -> (u64, u64, u64) {
    // Count from 0000-03-01 so that the leap day ends each year: 1970-01-01 is 719 468 days later.
    let z = days + 719_468;
    let era = z / 146_097; // 400-year cycles
    let doe = z % 146_097; // day of the cycle, 0..=146096
    // year of the cycle: remove the leap days (one every 4 years, none every 100, one every 400)
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100); // day of the March-based year, 0..=365
    let mp = (5 * doy + 2) / 153; // month from March = 0; months alternate 31/30 days in 153-day runs
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = era * 400 + yoe + u64::from(month <= 2);
    (year, month, day)
}

/// FIPS 180-4, 4.2.2: the first 32 bits of the fractional parts of the cube roots of the first
/// 64 primes.
const K: [u32; 64] = [
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5, 0xd807aa98,
    0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786,
    0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8,
    0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13,
    0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819,
    0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a,
    0x5b9cca4f, 0x682e6ff3, 0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
    0xc67178f2,
];

/// FIPS 180-4, 5.3.3: the first 32 bits of the fractional parts of the square roots of the first
/// 8 primes.
const H0: [u32; 8] = [0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19];

/// SHA-256 of `data` as 64 lowercase hex digits.
pub fn sha256_hex(data: &[u8]) -> String {
    sha256(data).iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of `data` (FIPS 180-4, 6.2).
pub fn sha256(data: &[u8]) -> [u8; 32] {
    // 5.1.1 padding: the message, a 1 bit, zeros up to 56 mod 64 bytes, the bit length (64 bits).
    let bit_len = (data.len() as u64).wrapping_mul(8);
    let mut msg = data.to_vec();
    msg.push(0x80);
    while msg.len() % 64 != 56 {
        msg.push(0);
    }
    msg.extend_from_slice(&bit_len.to_be_bytes());
    let mut h = H0;
    let mut w = [0u32; 64];
    for block in msg.chunks_exact(64) {
        for (t, word) in block.chunks_exact(4).enumerate() {
            w[t] = u32::from_be_bytes([word[0], word[1], word[2], word[3]]);
        }
        for t in 16..64 {
            let s0 = w[t - 15].rotate_right(7) ^ w[t - 15].rotate_right(18) ^ (w[t - 15] >> 3);
            let s1 = w[t - 2].rotate_right(17) ^ w[t - 2].rotate_right(19) ^ (w[t - 2] >> 10);
            w[t] = w[t - 16].wrapping_add(s0).wrapping_add(w[t - 7]).wrapping_add(s1);
        }
        let [mut a, mut b, mut c, mut d, mut e, mut f, mut g, mut hh] = h;
        for t in 0..64 {
            let big_s1 = e.rotate_right(6) ^ e.rotate_right(11) ^ e.rotate_right(25);
            let ch = (e & f) ^ (!e & g);
            let t1 = hh.wrapping_add(big_s1).wrapping_add(ch).wrapping_add(K[t]).wrapping_add(w[t]);
            let big_s0 = a.rotate_right(2) ^ a.rotate_right(13) ^ a.rotate_right(22);
            let maj = (a & b) ^ (a & c) ^ (b & c);
            let t2 = big_s0.wrapping_add(maj);
            hh = g;
            g = f;
            f = e;
            e = d.wrapping_add(t1);
            d = c;
            c = b;
            b = a;
            a = t1.wrapping_add(t2);
        }
        for (hi, v) in h.iter_mut().zip([a, b, c, d, e, f, g, hh]) {
            *hi = hi.wrapping_add(v);
        }
    }
    let mut out = [0u8; 32];
    for (chunk, v) in out.chunks_exact_mut(4).zip(h) {
        chunk.copy_from_slice(&v.to_be_bytes());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_matches_the_standard_examples() {
        // FIPS 180-4 examples (NIST CSRC "SHA256.pdf"): one block, two blocks; and the empty
        // message.
        assert_eq!(sha256_hex(b"abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
        assert_eq!(
            sha256_hex(b"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"
        );
        assert_eq!(sha256_hex(b""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
        // one million 'a': 15 625 blocks, the length field beyond one byte
        assert_eq!(
            sha256_hex(&vec![b'a'; 1_000_000]),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"
        );
        // 55 and 56 bytes: the padding fits in one block, then needs a second one
        assert_ne!(sha256_hex(&[0u8; 55]), sha256_hex(&[0u8; 56]));
    }

    #[test]
    fn utc_dates_across_leap_years_and_centuries() {
        assert_eq!(utc_iso8601(0), "1970-01-01T00:00:00Z");
        assert_eq!(utc_iso8601(951_782_400), "2000-02-29T00:00:00Z"); // 400-year leap day
        assert_eq!(utc_iso8601(1_709_164_799), "2024-02-28T23:59:59Z");
        assert_eq!(utc_iso8601(1_709_251_199), "2024-02-29T23:59:59Z");
        assert_eq!(utc_iso8601(1_735_689_600), "2025-01-01T00:00:00Z");
        assert_eq!(utc_iso8601(4_107_542_400), "2100-03-01T00:00:00Z"); // 2100 is not a leap year
        // every day from 1970 to 2400 follows the previous one
        let mut prev = civil_date(0);
        for d in 1..(431 * 366) {
            let cur = civil_date(d);
            let (next_day, next_month, next_year) =
                ((prev.0, prev.1, prev.2 + 1), (prev.0, prev.1 + 1, 1), (prev.0 + 1, 1, 1));
            let (y, m) = (prev.0, prev.1);
            let leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
            let month_len = [31, if leap { 29 } else { 28 }, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31][m as usize - 1];
            let ok = if prev.2 < month_len {
                cur == next_day
            } else if m < 12 {
                cur == next_month
            } else {
                cur == next_year
            };
            assert!(ok, "{prev:?} -> {cur:?}");
            prev = cur;
        }
    }

    #[test]
    fn provenance_fields() {
        let p = Provenance::new("scenarios/x.toml", "abc", UNIX_EPOCH + std::time::Duration::from_secs(86_399));
        assert_eq!(p.scenario_sha256, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
        assert_eq!(p.run_at_utc, "1970-01-01T23:59:59Z");
        assert_eq!(p.hauv_version, env!("CARGO_PKG_VERSION"));
        assert_eq!(p.scenario_source, "scenarios/x.toml");
        if let Some(c) = &p.git_commit {
            assert!(c.len() == 40 && c.chars().all(|c| c.is_ascii_hexdigit()), "{c}");
            assert!(p.git_dirty.is_some(), "a known commit comes with its dirty flag");
        }
    }
}
