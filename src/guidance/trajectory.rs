//! Several axes (e.g. x, y, z, psi) interpolated on shared waypoint times, each a
//! minimum-snap [`PiecewisePoly`], with the same stops on every axis.

use super::error::GuidanceError;
use super::minsnap::{self, Workspace};
use super::spline::{self, MAX_DERIV, PiecewisePoly};

/// A d-axis minimum-snap trajectory on shared knot times (s). Units per axis are those of the
/// values it was built from (m, rad, ...).
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    axes: Vec<PiecewisePoly>,
    stops: Vec<usize>,
    /// Axes `2p` and `2p + 1` as SIMD pairs for [`Sampler::eval_pva_into`] (empty when two
    /// axes of a pair differ in their number of pieces).
    #[cfg(target_arch = "x86_64")]
    pva_pairs: Vec<spline::PvaPair>,
}

impl Trajectory {
    /// Builds the trajectory through `values[i][axis]` at `times[i]` (s), stopping
    /// (`v = a = j = 0`) at every waypoint time listed in `rest_at` (s; must be waypoint times).
    /// Every row of `values` must have the same, non-zero number of axes.
    pub fn new(times: &[f64], values: &[Vec<f64>], rest_at: &[f64]) -> Result<Self, GuidanceError> {
        spline::check_times(times)?;
        if values.len() != times.len() {
            return Err(GuidanceError::LengthMismatch { times: times.len(), values: values.len() });
        }
        let stops = minsnap::rest_indices(times, rest_at)?;
        Self::from_rows(times, values, &stops)
    }

    /// Like [`Self::new`] with stops given as waypoint indices.
    pub fn from_rows(times: &[f64], values: &[Vec<f64>], stops: &[usize]) -> Result<Self, GuidanceError> {
        spline::check_times(times)?;
        if values.len() != times.len() {
            return Err(GuidanceError::LengthMismatch { times: times.len(), values: values.len() });
        }
        let d = values[0].len();
        if d == 0 {
            return Err(GuidanceError::RaggedValues { index: 0, expected: 1, found: 0 });
        }
        for (i, row) in values.iter().enumerate() {
            if row.len() != d {
                return Err(GuidanceError::RaggedValues { index: i, expected: d, found: row.len() });
            }
            for &v in row {
                if !v.is_finite() {
                    return Err(GuidanceError::NonFinite { what: "values".into(), index: i, value: v });
                }
            }
        }
        let mut ws = Workspace::default();
        let mut column = vec![0.0; times.len()];
        let mut axes = Vec::with_capacity(d);
        for a in 0..d {
            for (c, row) in column.iter_mut().zip(values) {
                *c = row[a];
            }
            axes.push(minsnap::solve_with(times, &column, stops, &mut ws).map_err(|e| e.on_axis(a))?);
        }
        let mut stops: Vec<usize> = stops.to_vec();
        stops.sort_unstable();
        stops.dedup();
        Ok(Self::of_axes(axes, stops))
    }

    /// Like [`Self::new`] with the values given column by column: `columns[axis][i]` at
    /// `times[i]` (s); every column must have `times.len()` entries, and there must be at least
    /// one. Saves the row-to-column copy of [`Self::from_rows`] (`hauv trajectory` parses its
    /// file straight into columns).
    pub fn from_columns<C: AsRef<[f64]>>(times: &[f64], columns: &[C], rest_at: &[f64]) -> Result<Self, GuidanceError> {
        spline::check_times(times)?;
        if columns.is_empty() {
            return Err(GuidanceError::RaggedValues { index: 0, expected: 1, found: 0 });
        }
        for c in columns {
            let c = c.as_ref();
            if c.len() != times.len() {
                return Err(GuidanceError::LengthMismatch { times: times.len(), values: c.len() });
            }
        }
        // the first row (then axis) holding a value that is not finite, as `from_rows` reports it
        let bad = columns
            .iter()
            .filter_map(|c| {
                let c = c.as_ref();
                c.iter().position(|v| !v.is_finite()).map(|i| (i, c[i]))
            })
            .min_by_key(|&(i, _)| i);
        if let Some((index, value)) = bad {
            return Err(GuidanceError::NonFinite { what: "values".into(), index, value });
        }
        let stops = minsnap::rest_indices(times, rest_at)?;
        let mut ws = Workspace::default();
        let mut axes = Vec::with_capacity(columns.len());
        for (a, column) in columns.iter().enumerate() {
            axes.push(minsnap::solve_with(times, column.as_ref(), &stops, &mut ws).map_err(|e| e.on_axis(a))?);
        }
        let mut stops = stops;
        stops.sort_unstable();
        stops.dedup();
        Ok(Self::of_axes(axes, stops))
    }

    fn of_axes(axes: Vec<PiecewisePoly>, stops: Vec<usize>) -> Self {
        #[cfg(target_arch = "x86_64")]
        let pva_pairs = axes.chunks_exact(2).map(|a| spline::PvaPair::new(&a[0], &a[1])).collect::<Option<_>>();
        Self {
            axes,
            stops,
            #[cfg(target_arch = "x86_64")]
            pva_pairs: pva_pairs.unwrap_or_default(),
        }
    }

    /// Number of axes.
    pub fn dims(&self) -> usize {
        self.axes.len()
    }

    /// The polynomial of one axis.
    pub fn axis(&self, a: usize) -> Option<&PiecewisePoly> {
        self.axes.get(a)
    }

    /// Knot times, s.
    pub fn times(&self) -> &[f64] {
        self.axes[0].times()
    }

    /// Waypoint indices where the trajectory stops.
    pub fn stops(&self) -> &[usize] {
        &self.stops
    }

    /// First knot time, s.
    pub fn start(&self) -> f64 {
        self.axes[0].start()
    }

    /// Last knot time, s.
    pub fn end(&self) -> f64 {
        self.axes[0].end()
    }

    /// Derivatives 0..=6 of axis `a` at `t` (s), piece located by binary search
    /// (right-continuous). `t` outside the range extrapolates.
    pub fn eval_axis(&self, a: usize, t: f64) -> [f64; MAX_DERIV + 1] {
        self.axes[a].eval(t)
    }

    /// A sequential sampler (O(1) per increasing sample, no allocation per sample).
    pub fn sampler(&self) -> Sampler<'_> {
        Sampler { traj: self, idx: 0 }
    }

    /// Checks that derivatives `0..=max_order` (at most 6) of every axis are finite at every time
    /// of `times` (s, as the sampler evaluates them): [`GuidanceError::TooLarge`] with the axis,
    /// the derivative, the piece and the time of the first that is not. Finite coefficients can
    /// still give an infinite derivative (`T^-k` scaling, large values).
    pub fn check_samples(&self, times: &[f64], max_order: usize) -> Result<(), GuidanceError> {
        let orders = max_order.min(MAX_DERIV) + 1;
        let mut sampler = self.sampler();
        for &t in times {
            let i = sampler.seek(t);
            for (a, ax) in self.axes.iter().enumerate() {
                let d = ax.eval_piece(i, t);
                if let Some((k, &v)) = d[..orders].iter().enumerate().find(|(_, v)| !v.is_finite()) {
                    return Err(ax.sample_too_large(i, k, t, v).on_axis(a));
                }
            }
        }
        Ok(())
    }
}

/// Sequential sampler of a [`Trajectory`]: one piece index shared by all axes.
#[derive(Debug, Clone)]
pub struct Sampler<'a> {
    traj: &'a Trajectory,
    idx: usize,
}

impl Sampler<'_> {
    /// Piece index containing `t` (right-continuous, clamped), walking from the last one.
    #[inline]
    pub fn seek(&mut self, t: f64) -> usize {
        self.idx = self.traj.axes[0].seek_from(self.idx, t);
        self.idx
    }

    /// Derivatives 0..=6 of axis `a` at `t` (s) (see [`Self::seek`]).
    #[inline]
    pub fn eval_axis(&mut self, a: usize, t: f64) -> [f64; MAX_DERIV + 1] {
        let i = self.seek(t);
        self.traj.axes[a].eval_piece(i, t)
    }

    /// Derivatives 0..=6 of every axis at `t` into `out` (`out.len()` must be `dims()`; extra
    /// entries are left untouched). No allocation.
    #[inline]
    pub fn eval_into(&mut self, t: f64, out: &mut [[f64; MAX_DERIV + 1]]) {
        let i = self.seek(t);
        for (o, ax) in out.iter_mut().zip(&self.traj.axes) {
            *o = ax.eval_piece(i, t);
        }
    }

    /// Position, velocity and acceleration of every axis at `t` (s) into `out` (one `[p, v, a]`
    /// per axis): the controller's per-step query.
    pub fn eval_pva_into(&mut self, t: f64, out: &mut [[f64; 3]]) {
        // bit for bit `eval_n_into::<3>`: the axes two at a time where the CPU has the SIMD
        // pairs, the last of an odd count alone
        #[cfg(target_arch = "x86_64")]
        if !self.traj.pva_pairs.is_empty() {
            let i = self.seek(t);
            for (o, pair) in out.chunks_exact_mut(2).zip(&self.traj.pva_pairs) {
                let [p, q] = pair.eval_pva(i, t);
                (o[0], o[1]) = (p, q);
            }
            let done = 2 * (out.len().min(self.traj.axes.len()) / 2);
            if let (Some(o), Some(ax)) = (out.get_mut(done), self.traj.axes.get(done)) {
                *o = ax.eval_piece_n::<3>(i, t);
            }
            return;
        }
        self.eval_n_into::<3>(t, out);
    }

    /// Derivatives `0..N` of every axis at `t` (s) into `out` (one array per axis), bit for bit
    /// the first `N` of [`Self::eval_into`] at `N` Horner passes instead of 7.
    #[inline]
    pub fn eval_n_into<const N: usize>(&mut self, t: f64, out: &mut [[f64; N]]) {
        let i = self.seek(t);
        for (o, ax) in out.iter_mut().zip(&self.traj.axes) {
            *o = ax.eval_piece_n::<N>(i, t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pva_of_every_axis_is_bit_for_bit_the_three_order_evaluation() {
        let times = [0.0, 2.0, 3.5, 7.0];
        for dims in 1..=5 {
            let values: Vec<Vec<f64>> = (0..times.len())
                .map(|r| (0..dims).map(|a| ((r * 7 + a * 3) % 5) as f64 - 1.5 * a as f64).collect())
                .collect();
            let traj = Trajectory::new(&times, &values, &[]).unwrap();
            let (mut s, mut r) = (traj.sampler(), traj.sampler());
            for k in 0..=800 {
                let t = -0.3 + k as f64 * 0.0095;
                let mut pva = vec![[f64::NAN; 3]; dims];
                let mut reference = vec![[f64::NAN; 3]; dims];
                s.eval_pva_into(t, &mut pva);
                r.eval_n_into::<3>(t, &mut reference);
                for a in 0..dims {
                    assert_eq!(
                        pva[a].map(f64::to_bits),
                        reference[a].map(f64::to_bits),
                        "{dims} axes, axis {a}, t {t}"
                    );
                }
            }
        }
    }
}
