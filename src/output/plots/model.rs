//! A backend-independent description of a figure: panels of lines, shaded bands and horizontal
//! reference lines. The figure builders fill it in; [`super::draw`] turns it into SVG or PNG.

use plotters::style::RGBColor;

/// How a line is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stroke {
    /// Solid line of this width (px).
    Solid(u32),
    /// Dashed line of this width (px): 9 px dashes, 6 px gaps.
    Dashed(u32),
    /// Dashed line of width `.0` (px) with dashes of `.1` px and gaps of `.2` px.
    Pattern(u32, u32, u32),
}

impl Stroke {
    /// Width, dash and gap (px); dash 0 for a solid line.
    pub fn parts(self) -> (u32, u32, u32) {
        match self {
            Stroke::Solid(w) => (w, 0, 0),
            Stroke::Dashed(w) => (w, 9, 6),
            Stroke::Pattern(w, on, off) => (w, on.max(1), off.max(1)),
        }
    }
}

/// Dash patterns that tell apart lines drawn on top of each other: pattern `i` of a panel
/// (solid first, then dashes of decreasing length, so that two overlapping lines show both
/// colours in turn).
pub(crate) fn pattern(i: usize, width: u32) -> Stroke {
    const P: [(u32, u32); 6] = [(0, 0), (14, 6), (7, 5), (3, 4), (20, 4), (10, 10)];
    match P[i % P.len()] {
        (0, _) => Stroke::Solid(width),
        (on, off) => Stroke::Pattern(width, on, off),
    }
}

/// One labelled polyline. Non-finite points split the line into separate pieces.
#[derive(Debug, Clone)]
pub(crate) struct Line {
    /// Legend entry.
    pub label: String,
    /// Horizontal coordinates.
    pub xs: Vec<f64>,
    /// Vertical coordinates.
    pub ys: Vec<f64>,
    /// Colour.
    pub color: RGBColor,
    /// Stroke.
    pub stroke: Stroke,
}

/// A shaded region between `lo` and `hi` over `xs`.
#[derive(Debug, Clone)]
pub(crate) struct Band {
    /// Legend entry.
    pub label: String,
    /// Horizontal coordinates.
    pub xs: Vec<f64>,
    /// Lower edge.
    pub lo: Vec<f64>,
    /// Upper edge.
    pub hi: Vec<f64>,
    /// Fill colour (drawn translucent).
    pub color: RGBColor,
}

/// A horizontal line across the whole panel at `y`.
#[derive(Debug, Clone)]
pub(crate) struct HLine {
    /// Legend entry.
    pub label: String,
    /// Height.
    pub y: f64,
    /// Colour.
    pub color: RGBColor,
    /// Drawn as a faint solid line (limits behind the data) instead of dashed.
    pub faint: bool,
}

/// A vertical marker across the whole panel at `x` with a short label at its top (an event).
#[derive(Debug, Clone)]
pub(crate) struct VLine {
    /// Label drawn beside the line, at the top of the panel.
    pub label: String,
    /// Position on the horizontal axis.
    pub x: f64,
    /// Colour.
    pub color: RGBColor,
}

/// A short text at a point of the data (e.g. the time of a formation snapshot).
#[derive(Debug, Clone)]
pub(crate) struct Mark {
    /// The text.
    pub text: String,
    /// Horizontal coordinate.
    pub x: f64,
    /// Vertical coordinate.
    pub y: f64,
    /// Colour.
    pub color: RGBColor,
    /// Drawn below-right of the point (else above-right).
    pub below: bool,
}

/// One chart inside a figure.
#[derive(Debug, Clone, Default)]
pub(crate) struct Panel {
    /// Caption above the chart.
    pub title: String,
    /// Horizontal axis label (with unit).
    pub x_label: String,
    /// Vertical axis label (with unit).
    pub y_label: String,
    /// Lines, drawn after the bands.
    pub lines: Vec<Line>,
    /// Shaded bands, drawn first.
    pub bands: Vec<Band>,
    /// Horizontal reference lines (dashed).
    pub hlines: Vec<HLine>,
    /// Plot `-y` and label the ticks with `y`, so that values increase downward (depth).
    pub flip_y: bool,
    /// Use the same scale (m per pixel) on both axes.
    pub equal_aspect: bool,
    /// Horizontal range exactly the data's (time axes) instead of padded.
    pub tight_x: bool,
    /// Vertical range fixed by the figure (before room is made for the legend) instead of
    /// covering every line and band; what lies outside is clipped.
    pub y_range: Option<(f64, f64)>,
    /// Vertical markers (events), drawn when inside the horizontal range.
    pub vlines: Vec<VLine>,
    /// Text marks at data points.
    pub marks: Vec<Mark>,
}

/// A corner of the plotting area (legend placement).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) enum Corner {
    /// Top right.
    #[default]
    UpperRight,
    /// Top left.
    UpperLeft,
    /// Bottom right.
    LowerRight,
    /// Bottom left.
    LowerLeft,
}

impl Corner {
    /// The plotters equivalent.
    pub fn position(self) -> plotters::chart::SeriesLabelPosition {
        use plotters::chart::SeriesLabelPosition as P;
        match self {
            Corner::UpperRight => P::UpperRight,
            Corner::UpperLeft => P::UpperLeft,
            Corner::LowerRight => P::LowerRight,
            Corner::LowerLeft => P::LowerLeft,
        }
    }
}

impl Panel {
    /// `true` when the panel has nothing to draw.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty() && self.bands.is_empty()
    }
}

/// A figure: a grid of panels under one title.
#[derive(Debug, Clone)]
pub(crate) struct FigureSpec {
    /// File stem.
    pub name: String,
    /// Title drawn at the top.
    pub title: String,
    /// Grid columns (rows follow from the number of panels).
    pub cols: usize,
    /// Panels in row-major order.
    pub panels: Vec<Panel>,
    /// Pixel size of the whole figure.
    pub size: (u32, u32),
    /// Lines of explanation drawn under the panels.
    pub notes: Vec<String>,
}

/// A categorical palette (Tableau 10), readable on white.
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colour `i` of [`PALETTE`], cycling.
pub(crate) fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Near-black for the combined body / actual values.
pub(crate) const INK: RGBColor = RGBColor(20, 20, 20);
/// Red for ratings and desired values.
pub(crate) const ALERT: RGBColor = RGBColor(200, 30, 30);
/// Purple for event markers (not in [`PALETTE`]).
pub(crate) const EVENT: RGBColor = RGBColor(123, 45, 142);
/// Grey for the payload and arms of the formation.
pub(crate) const FRAME: RGBColor = RGBColor(90, 90, 90);
