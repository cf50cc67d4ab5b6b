//! Motion-response plots of a closed-loop run, as SVG text and PNG bytes.
//!
//! [`render_all`] reads the recorded [`TimeSeries`] (column contract in `docs/output.md`) and
//! draws six figures: `tracking`, `tracking_error`, `attitude`, `thrusters`, `connections` and
//! `path`. A column that was not recorded removes the line or panel that needs it; a figure with
//! nothing to draw is left out. Nothing here panics on odd data: empty, constant or non-finite
//! columns give padded, finite axis ranges.
//!
//! Text is drawn with DejaVu Sans, embedded in the binary (`assets/DejaVuSans.ttf`, Bitstream
//! Vera licence in `assets/DejaVuSans-LICENSE.txt`) and registered with plotters' `ab_glyph`
//! font support, so no system font library is needed at build or run time.

mod data;
mod draw;
mod figures;
mod model;

use std::path::PathBuf;
use std::sync::OnceLock;

use plotters::style::{FontStyle, register_font};

use crate::output::TimeSeries;

/// The embedded font (DejaVu Sans).
static FONT_BYTES: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");

/// Result of the one-time font registration.
static FONT: OnceLock<Result<(), String>> = OnceLock::new();

/// Register the embedded font with plotters (once per process).
fn ensure_font() -> Result<(), PlotError> {
    FONT.get_or_init(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            register_font(draw::FAMILY, style, FONT_BYTES)
                .map_err(|_| "embedded font DejaVuSans.ttf could not be parsed".to_string())?;
        }
        Ok(())
    })
    .clone()
    .map_err(PlotError::Font)
}

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The embedded font could not be registered.
    #[error("plot font: {0}")]
    Font(String),
    /// plotters reported a drawing error.
    #[error("drawing a plot failed: {0}")]
    Draw(String),
    /// The temporary PNG file could not be read back.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// Force limits of one thruster, drawn as dashed lines in the `thrusters` figure.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrusterLimits {
    /// Thruster name within its vehicle (e.g. `lat`); the column read is `<vehicle>.<name>`
    /// (a `name` that is itself a column, e.g. `V1.lat`, is used as is).
    pub name: String,
    /// Vehicle the thruster belongs to (e.g. `V1`).
    pub vehicle: String,
    /// Smallest thrust, N (negative for reverse thrust).
    pub min: f64,
    /// Largest thrust, N.
    pub max: f64,
}

/// Rating of one connection (manipulator), drawn as a horizontal line in `connections`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ConnectionRatingInfo {
    /// Connection name, the column prefix (e.g. `arm1` for `arm1.Fx`).
    pub name: String,
    /// Largest allowed force magnitude, N, if rated.
    pub rated_force: Option<f64>,
    /// Largest allowed moment magnitude, N m, if rated.
    pub rated_moment: Option<f64>,
}

/// What the figures need to know beyond the time series.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlotSpec {
    /// Run title, shown in every figure title (e.g. the scenario name).
    pub title: String,
    /// Vehicle names, the column prefixes of their poses and thrusters (e.g. `V1`).
    pub vehicles: Vec<String>,
    /// Thrusters with their limits. Thruster columns of a listed vehicle that are not listed here
    /// are still drawn, without limits.
    pub thrusters: Vec<ThrusterLimits>,
    /// Connections with their ratings. Connections recorded but not listed are drawn unrated.
    pub connections: Vec<ConnectionRatingInfo>,
    /// Axes under control, a subset of `x`, `y`, `z`, `psi`; the `tracking_error` figure shows
    /// these (all four that were recorded when empty).
    pub controlled_axes: Vec<String>,
}

/// One rendered figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem, e.g. `tracking` (write as `tracking.svg` / `tracking.png`).
    pub name: String,
    /// Human-readable title (as drawn at the top of the figure).
    pub title: String,
    /// The figure as a standalone SVG document.
    pub svg: String,
    /// The same figure as PNG bytes.
    pub png: Vec<u8>,
}

/// Draw every figure that the recorded columns allow, in SVG and PNG.
///
/// Figures come in the order `tracking`, `tracking_error`, `attitude`, `thrusters`,
/// `connections`, `path`; one whose columns are all missing is left out.
pub fn render_all(ts: &TimeSeries, spec: &PlotSpec) -> Result<Vec<Figure>, PlotError> {
    ensure_font()?;
    let specs = figures::build_all(ts, spec);
    let rendered: Vec<Result<Figure, PlotError>> = {
        use rayon::prelude::*;
        specs
            .par_iter()
            .map(|f| {
                Ok(Figure {
                    name: f.name.clone(),
                    title: f.title.clone(),
                    svg: draw::render_svg(f)?,
                    png: draw::render_png(f)?,
                })
            })
            .collect()
    };
    rendered.into_iter().collect()
}
