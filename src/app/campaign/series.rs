//! The tracking error over time of a campaign: each run's error in `B` equal time bins (its
//! smallest, largest and first value per bin, per tracked axis), folded into the envelope of
//! every run (order-free: min and max, so shards merge exactly), and kept as a decimated series
//! for the runs the campaign file asks for (`series.csv`).

use serde::{Deserialize, Serialize};

use crate::base::error::Error;
use crate::record::{ClearanceNeed, Recorder, StepRecord};

/// The error of one run per time bin.
#[derive(Debug, Clone, PartialEq)]
pub struct RunBins {
    /// Smallest error per bin and axis (x, y, z, psi).
    pub lo: Vec<[f64; 4]>,
    /// Largest.
    pub hi: Vec<[f64; 4]>,
    /// The error at the first step of the bin (the decimated series).
    pub sample: Vec<[f64; 4]>,
    /// The band at the first step of the bin.
    pub band: Vec<[f64; 4]>,
    /// Whether the bin saw a step.
    seen: Vec<bool>,
    steps: usize,
}

impl RunBins {
    /// Empty bins for a run of `steps` steps (`steps + 1` records, the initial state included).
    pub fn new(bins: usize, steps: usize) -> Self {
        let z = vec![[0.0; 4]; bins];
        Self { lo: z.clone(), hi: z.clone(), sample: z.clone(), band: z, seen: vec![false; bins], steps: steps.max(1) }
    }

    /// Number of bins.
    pub fn len(&self) -> usize {
        self.lo.len()
    }

    /// `true` without bins.
    pub fn is_empty(&self) -> bool {
        self.lo.is_empty()
    }

    fn bin_of(&self, step: usize) -> usize {
        let b = self.len();
        ((step as u128 * b as u128 / self.steps as u128) as usize).min(b - 1)
    }
}

impl Recorder for RunBins {
    fn clearance_need(&self) -> ClearanceNeed {
        ClearanceNeed::Below(f64::NEG_INFINITY)
    }
    fn record(&mut self, r: &StepRecord<'_>) -> Result<(), Error> {
        let Some(c) = r.control else { return Ok(()) };
        if self.is_empty() {
            return Ok(());
        }
        let b = self.bin_of(r.step);
        if !self.seen[b] {
            self.seen[b] = true;
            self.lo[b] = c.error;
            self.hi[b] = c.error;
            self.sample[b] = c.error;
            self.band[b] = c.band;
            return Ok(());
        }
        for k in 0..4 {
            self.lo[b][k] = self.lo[b][k].min(c.error[k]);
            self.hi[b][k] = self.hi[b][k].max(c.error[k]);
        }
        Ok(())
    }
}

/// The envelope of the tracking error over every run folded in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Envelope {
    /// Runs folded in.
    pub runs: u64,
    /// Smallest error per bin and axis over the runs.
    pub lo: Vec<[f64; 4]>,
    /// Largest.
    pub hi: Vec<[f64; 4]>,
    /// Smallest band per bin and axis.
    pub band: Vec<[f64; 4]>,
}

impl Envelope {
    /// Fold in one run's bins.
    pub fn add(&mut self, b: &RunBins) {
        self.fold(1, &b.lo, &b.hi, &b.band);
    }

    /// Fold in another envelope (a shard's).
    pub fn merge(&mut self, o: &Envelope) {
        self.fold(o.runs, &o.lo, &o.hi, &o.band);
    }

    fn fold(&mut self, runs: u64, lo: &[[f64; 4]], hi: &[[f64; 4]], band: &[[f64; 4]]) {
        if runs == 0 {
            return;
        }
        if self.runs == 0 {
            *self = Envelope { runs, lo: lo.to_vec(), hi: hi.to_vec(), band: band.to_vec() };
            return;
        }
        self.runs += runs;
        for (i, l) in lo.iter().enumerate().take(self.lo.len()) {
            for k in 0..4 {
                self.lo[i][k] = self.lo[i][k].min(l[k]);
                self.hi[i][k] = self.hi[i][k].max(hi[i][k]);
                self.band[i][k] = self.band[i][k].min(band[i][k]);
            }
        }
    }

    /// `envelope.csv`: `bin,t,lo_x,hi_x,...,band_psi`, `t` the start of the bin.
    pub fn csv(&self, duration: f64) -> String {
        let mut s = String::from("bin,t,lo_x,hi_x,lo_y,hi_y,lo_z,hi_z,lo_psi,hi_psi,band_x,band_y,band_z,band_psi\n");
        let n = self.lo.len();
        for i in 0..n {
            s.push_str(&format!("{i},{}", duration * i as f64 / n as f64));
            for k in 0..4 {
                s.push_str(&format!(",{},{}", self.lo[i][k], self.hi[i][k]));
            }
            for k in 0..4 {
                s.push_str(&format!(",{}", self.band[i][k]));
            }
            s.push('\n');
        }
        s
    }
}

/// The header of `series.csv`.
pub const SERIES_HEADER: &str = "index,bin,t,e_x,e_y,e_z,e_psi\n";

/// The `series.csv` rows of run `index`.
pub fn series_rows(index: u64, b: &RunBins, duration: f64) -> String {
    let n = b.len();
    let mut s = String::new();
    for i in 0..n {
        let e = b.sample[i];
        s.push_str(&format!("{index},{i},{},{},{},{},{}\n", duration * i as f64 / n as f64, e[0], e[1], e[2], e[3]));
    }
    s
}
