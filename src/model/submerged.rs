//! Submerged volume and centre of buoyancy of a part's hull below a free-surface plane.
//!
//! A pure, allocation-free geometry kernel for the free-surface hydrostatics: given a hull (a
//! sphere, a box or a circular cylinder in the part's own frame), the part's pose in the earth
//! frame and a plane for the sea surface, [`submerged`] returns the volume of the hull below the
//! plane, the centroid of that volume (the centre of buoyancy), the submerged fraction and the
//! depth of the hull's highest point.
//!
//! # Units and frames
//! - SI units: m, m^3.
//! - Earth frame: North-East-Down (NED), z positive **down**; the calm sea is the plane `z = 0`
//!   and the water is at `z > 0`.
//! - Part frame: x forward, y starboard, z down, origin at the part's origin; a [`Hull`] sits in
//!   it at [`Hull::center`]. The pose is a rotation part axes -> NED axes and the position of the
//!   part's origin in NED, as everywhere in [`crate::model`].
//! - "Depth" of a point is its signed distance below the surface, measured along the plane's unit
//!   normal: positive in the water, negative in the air ([`SurfacePlane::depth`]).
//!
//! # Method
//! 1. **Bounding slab (fast path).** The support function of the hull along the plane normal
//!    gives the depths of its highest and lowest points in a few flops; when the highest point is
//!    in the water the result is the full volume at the hull's centre, when the lowest point is in
//!    the air it is zero, without clipping. This is tighter than the bounding-sphere test (every
//!    hull whose bounding sphere is clear of the plane takes it) and costs a few ns.
//! 2. **Sphere:** the spherical cap in closed form, `V = pi h^2 (3a - h) / 3` for a wet height
//!    `h`, centroid `3 (2a - h)^2 / (4 (3a - h))` from the centre towards the deep side; exact.
//! 3. **Box and cylinder:** a convex polyhedron (the box itself; for the cylinder a prism on a
//!    regular [`CYLINDER_SIDES`]-gon) clipped by the half-space. The volume and first moment are
//!    sums of signed pyramids from a reference point `q` **on** the plane (the projection of the
//!    hull's centre) over the clipped faces, so the cap face that the cut opens on the plane
//!    spans pyramids of zero volume and is never built. A face wholly on the integrated side
//!    gives one pyramid from its area vector and centroid; a face the plane cuts is clipped
//!    (Sutherland-Hodgman, one plane) and its vertices stream, without being stored, into a fan
//!    of signed tetrahedra from `q` (or, for the prism's flat ends, into the shoelace formula and
//!    one pyramid). The side of the plane that does *not* hold the hull's centre is the one
//!    integrated (the dry part when the centre is wet, then subtracted from the full hull), which
//!    keeps thin wet or dry slivers accurate and makes the result continuous, to the last bit,
//!    with the fast path: a hull with every vertex in the water clips to an empty dry part and
//!    returns exactly the fast path's values. The point where an edge crosses the plane is
//!    computed symmetrically in its two ends, so the two faces sharing the edge agree on it bit
//!    for bit (the clipped surface is watertight).
//!
//! Vertices exactly on the plane, faces lying in it and edges along it need no special case: a
//! vertex counts on a side only when strictly inside it, and an on-plane vertex reached from
//! inside is emitted exactly (the crossing weights are then exactly 0 and 1), so degenerate
//! triangles have exactly zero volume.
//!
//! # Accuracy of the cylinder
//! The prism's polygon radius is `r` times [`CYLINDER_POLYGON_SCALE`], so that its cross-section
//! area is exactly `pi r^2`: the full volume, the centroid of a fully submerged cylinder and the
//! volume at any depth of a *vertical* cylinder are exact. Against the exact circular segment of a
//! horizontal cylinder, measured in the test `cylinder_horizontal_segment_error` over 2001 axis
//! depths from `-r` to `r` and 16 roll angles across one polygon side (which asserts the bounds
//! in brackets):
//! - submerged volume: within `3.9e-5` of the full volume (`< 5e-5`);
//! - first moment about the axis (what the buoyancy moment needs): within `3.9e-5 V r`
//!   (`< 5e-5`);
//! - centroid: within `2.4e-4 r` when at least 10 % is submerged (`< 3e-4`), `1.2e-3 r` from
//!   1 % (`< 1.5e-3`); on the thinnest slivers the polygon's corner stands in for the circle's
//!   arc and the centroid may be off by up to `0.073 r`, with a negligible volume.
//!
//! The highest point reported is that of the exact circular cylinder: the prism's corners stand
//! `0.32 %` of `r` outside the circle and its flats `0.16 %` inside, so `fraction` may leave 1 up
//! to `0.0032 r` before [`Submerged::top_depth`] reaches zero, or stay 1 until `-0.0016 r`.

use std::f64::consts::{FRAC_1_SQRT_2, PI};

use crate::base::math::{Matrix3, Vector3};

/// Number of sides of the regular polygon on which the cylinder's prism is built.
pub const CYLINDER_SIDES: usize = 32;

/// Circumradius of the cylinder's polygon over the cylinder radius, dimensionless:
/// `sqrt(2 pi / (n sin(2 pi / n)))` for `n` = [`CYLINDER_SIDES`], so that the polygon's area
/// `n/2 R^2 sin(2 pi / n)` equals `pi r^2`.
pub const CYLINDER_POLYGON_SCALE: f64 = 1.003_222_080_498_412_9;

/// `cos(k pi / 16)`, `k = 0..=8`.
const COS_SIXTEENTHS: [f64; 9] = [
    1.0,
    0.980_785_280_403_230_4,
    0.923_879_532_511_286_7,
    0.831_469_612_302_545_2,
    FRAC_1_SQRT_2,
    0.555_570_233_019_602_3,
    0.382_683_432_365_089_84,
    0.195_090_322_016_128_33,
    0.0,
];

/// `cos(k pi / 16)` for any `k`, by the symmetries of the cosine.
const fn cos_sixteenth(k: usize) -> f64 {
    let k = k % 32;
    if k <= 8 {
        COS_SIXTEENTHS[k]
    } else if k <= 16 {
        -COS_SIXTEENTHS[16 - k]
    } else if k <= 24 {
        -COS_SIXTEENTHS[k - 16]
    } else {
        COS_SIXTEENTHS[32 - k]
    }
}

const _: () = assert!(CYLINDER_SIDES == 32, "the unit ring table is built for 32 sides");

/// The unit polygon `(cos theta_k, sin theta_k)`, `theta_k = 2 pi k / n`, in the part's (y, z)
/// plane: increasing `k` turns positively about the part's x axis.
const UNIT_RING: [[f64; 2]; CYLINDER_SIDES] = {
    let mut ring = [[0.0; 2]; CYLINDER_SIDES];
    let mut k = 0;
    while k < CYLINDER_SIDES {
        // sin(k pi / 16) = cos((8 - k) pi / 16)
        ring[k] = [cos_sixteenth(k), cos_sixteenth(40 - k)];
        k += 1;
    }
    ring
};

/// The faces of a box, as indices into its vertices `i = x + 2 y + 4 z` (bit set: `+h` on that
/// axis), each counter-clockwise seen from outside (the right-hand normal points out).
const BOX_FACES: [[usize; 4]; 6] = [[0, 4, 6, 2], [1, 3, 7, 5], [0, 1, 5, 4], [2, 6, 7, 3], [0, 2, 3, 1], [4, 5, 7, 6]];

/// The side faces of the prism, as indices into its vertices (`k`: ring at `x = -L/2`, `N + k`:
/// ring at `x = +L/2`), counter-clockwise seen from outside.
const PRISM_SIDES: [[usize; 4]; CYLINDER_SIDES] = {
    const N: usize = CYLINDER_SIDES;
    let mut faces = [[0; 4]; N];
    let mut k = 0;
    while k < N {
        let k1 = (k + 1) % N;
        faces[k] = [k, k1, N + k1, N + k];
        k += 1;
    }
    faces
};

/// The prism's end at `x = -L/2` (outward normal -x: decreasing angle) ...
const PRISM_BACK: [usize; CYLINDER_SIDES] = {
    let mut face = [0; CYLINDER_SIDES];
    let mut k = 0;
    while k < CYLINDER_SIDES {
        face[k] = CYLINDER_SIDES - 1 - k;
        k += 1;
    }
    face
};

/// ... and at `x = +L/2` (outward normal +x: increasing angle).
const PRISM_FRONT: [usize; CYLINDER_SIDES] = {
    let mut face = [0; CYLINDER_SIDES];
    let mut k = 0;
    while k < CYLINDER_SIDES {
        face[k] = CYLINDER_SIDES + k;
        k += 1;
    }
    face
};

/// The shape of a hull in its own axes (parallel to the part's axes), centred on [`Hull::center`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HullShape {
    /// A sphere of `radius` (m).
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// A rectangular box with edges along the part's axes.
    Box {
        /// Full edge lengths along the part's x, y and z axes, m.
        dims: [f64; 3],
    },
    /// A circular cylinder whose axis is the part's x axis (through the centre), with flat ends.
    /// Clipped as a prism on a regular [`CYLINDER_SIDES`]-gon of equal cross-section area (see the
    /// module documentation for the accuracy).
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Length along the axis (part x), m.
        length: f64,
    },
}

fn check_length(what: &str, value: f64) -> Result<(), String> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(format!("hull {what} must be finite and > 0 m, got {value}"))
    }
}

impl HullShape {
    /// A sphere of `radius` (m); `Err` unless the radius is finite and positive.
    pub fn sphere(radius: f64) -> Result<Self, String> {
        let s = Self::Sphere { radius };
        s.validate()?;
        Ok(s)
    }

    /// A box with full edge lengths `dims` (m) along the part's x, y, z axes; `Err` unless every
    /// length is finite and positive.
    pub fn cuboid(dims: [f64; 3]) -> Result<Self, String> {
        let s = Self::Box { dims };
        s.validate()?;
        Ok(s)
    }

    /// A cylinder of `radius` and `length` (m), axis along the part's x axis; `Err` unless both
    /// are finite and positive.
    pub fn cylinder(radius: f64, length: f64) -> Result<Self, String> {
        let s = Self::Cylinder { radius, length };
        s.validate()?;
        Ok(s)
    }

    /// `Ok` when every dimension is finite and positive and the volume is a finite positive
    /// number (no overflow or underflow).
    pub fn validate(&self) -> Result<(), String> {
        match *self {
            Self::Sphere { radius } => check_length("sphere radius", radius)?,
            Self::Box { dims } => {
                for (d, axis) in dims.iter().zip(["x", "y", "z"]) {
                    check_length(&format!("box size along {axis}"), *d)?;
                }
            }
            Self::Cylinder { radius, length } => {
                check_length("cylinder radius", radius)?;
                check_length("cylinder length", length)?;
            }
        }
        let v = self.volume();
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(format!("hull volume must be finite and > 0 m^3, got {v} for {self:?}"))
        }
    }

    /// Full volume, m^3 (for the cylinder the exact `pi r^2 L`, which the prism matches).
    pub fn volume(&self) -> f64 {
        match *self {
            Self::Sphere { radius } => 4.0 / 3.0 * PI * radius * radius * radius,
            Self::Box { dims } => dims[0] * dims[1] * dims[2],
            Self::Cylinder { radius, length } => PI * radius * radius * length,
        }
    }

    /// Radius of the smallest sphere about the centre that holds the hull (for the cylinder, the
    /// prism, whose corners lie slightly outside the circle), m.
    pub fn bounding_radius(&self) -> f64 {
        match *self {
            Self::Sphere { radius } => radius,
            Self::Box { dims } => 0.5 * (dims[0] * dims[0] + dims[1] * dims[1] + dims[2] * dims[2]).sqrt(),
            Self::Cylinder { radius, length } => {
                let rp = radius * CYLINDER_POLYGON_SCALE;
                (0.25 * length * length + rp * rp).sqrt()
            }
        }
    }
}

/// A part's hull: a [`HullShape`] whose centre sits at `center` in the part frame (m); the
/// shape's axes are the part's axes. Built by [`Hull::new`], which validates it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hull {
    shape: HullShape,
    center: Vector3,
}

impl Hull {
    /// A hull of `shape` centred at `center` (part frame, m); `Err` when the shape is invalid
    /// ([`HullShape::validate`]) or the centre is not finite.
    pub fn new(shape: HullShape, center: Vector3) -> Result<Self, String> {
        shape.validate()?;
        if !center.iter().all(|c| c.is_finite()) {
            return Err(format!("hull centre must be finite, got {:?}", center.as_slice()));
        }
        Ok(Self { shape, center })
    }

    /// The shape.
    pub fn shape(&self) -> &HullShape {
        &self.shape
    }

    /// The shape's centre in the part frame, m.
    pub fn center(&self) -> &Vector3 {
        &self.center
    }

    /// Full volume, m^3.
    pub fn volume(&self) -> f64 {
        self.shape.volume()
    }
}

/// The free surface as a plane in NED: the points `p` with `normal . p > offset` are in the
/// water, and [`SurfacePlane::depth`] `= normal . p - offset` is the signed distance below the
/// plane (m). The unit normal points **into the water** (down: its NED z component is positive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePlane {
    normal: Vector3,
    offset: f64,
}

impl SurfacePlane {
    /// The calm sea: the plane `z = 0` of NED, water at `z > 0` (depth = z).
    pub fn calm() -> Self {
        Self { normal: Vector3::new(0.0, 0.0, 1.0), offset: 0.0 }
    }

    /// The level surface at elevation `zeta` (m, positive up): the plane `z = -zeta`, water below.
    #[inline]
    pub fn level(zeta: f64) -> Self {
        Self { normal: Vector3::new(0.0, 0.0, 1.0), offset: -zeta }
    }

    /// The plane through `point` (NED, m) normal to `normal` (NED, any length and either
    /// orientation, up or down): for instance the local tangent plane of a wave surface. The
    /// water is on the side of positive NED z, so the stored normal is `normal` scaled to unit
    /// length and turned to point down. `Err` when an input is not finite, the normal is zero or
    /// horizontal (a vertical plane has no water side).
    pub fn through(point: &Vector3, normal: &Vector3) -> Result<Self, String> {
        if !point.iter().chain(normal.iter()).all(|c| c.is_finite()) {
            return Err(format!(
                "surface plane point and normal must be finite, got {:?} and {:?}",
                point.as_slice(),
                normal.as_slice()
            ));
        }
        let len = normal.norm();
        if !(len > 0.0 && len.is_finite()) {
            return Err(format!("surface plane normal must be non-zero, got {:?}", normal.as_slice()));
        }
        let mut n = normal / len;
        if n.z == 0.0 {
            return Err(format!("surface plane normal must not be horizontal, got {:?}", normal.as_slice()));
        }
        if n.z < 0.0 {
            n = -n;
        }
        let offset = n.dot(point);
        if !offset.is_finite() {
            return Err(format!("surface plane offset is not finite for point {:?}", point.as_slice()));
        }
        Ok(Self { normal: n, offset })
    }

    /// Unit normal into the water (NED, positive z component).
    pub fn normal(&self) -> &Vector3 {
        &self.normal
    }

    /// Offset `normal . p` of the points `p` on the plane, m.
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// Signed depth of the NED point `p` below the plane, m: positive in the water.
    #[inline]
    pub fn depth(&self, p: &Vector3) -> f64 {
        self.normal.dot(p) - self.offset
    }
}

/// The submerged part of a hull.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Submerged {
    /// Submerged volume, m^3, in `0..=` the full volume.
    pub volume: f64,
    /// Centroid of the submerged volume (the centre of buoyancy), NED, m. Equals the hull's centre
    /// (in NED) when fully submerged, and also, by convention, when nothing is submerged.
    pub centroid: Vector3,
    /// `volume` over the full volume, `0..=1` (exactly 1 when fully submerged, 0 when emerged).
    pub fraction: f64,
    /// Depth below the surface of the hull's highest point, m (along the plane normal): negative
    /// when the hull sticks out of the water. For the cylinder, that of the exact circular
    /// cylinder (see the module documentation).
    pub top_depth: f64,
}

/// The submerged volume, its centroid, the fraction and the depth of the highest point of `hull`
/// for a part at `position` (NED, m, the part's origin) with axes `rotation` (part -> NED, a
/// proper rotation), below the free surface `surface`.
///
/// Pure and allocation-free. On the development machine (2.6 GHz Xeon, shared) a hull clear of
/// the plane costs 4 to 6 ns, a crossing sphere 9 ns, a crossing box 85 ns and a crossing
/// cylinder (32-sided prism) 320 ns. Non-finite inputs give a result whose fields are all NaN.
#[inline]
pub fn submerged(hull: &Hull, rotation: &Matrix3, position: &Vector3, surface: &SurfacePlane) -> Submerged {
    let frame = Frame::new(hull, rotation, position, surface);
    match frame.bounded() {
        Some(s) => s,
        None => frame.clip(),
    }
}

/// The depth below `surface` of the highest point of `hull` (m, negative when it sticks out of
/// the water), for a part at `position` (NED, m) with axes `rotation` (part -> NED): the
/// [`Submerged::top_depth`] of [`submerged`] alone, bit for bit (the same placement, without the
/// volume and its centroid). Pure and allocation-free.
#[inline]
pub fn top_depth(hull: &Hull, rotation: &Matrix3, position: &Vector3, surface: &SurfacePlane) -> f64 {
    Frame::new(hull, rotation, position, surface).top_depth
}

/// [`top_depth`] under a level plane (normal exactly down: [`SurfacePlane::level`],
/// [`SurfacePlane::calm`]) from the hull rotation's third (NED z) row `r2` and the NED z of the
/// hull frame's origin `position_z` (m), each entry as nalgebra's products sum it: bit for bit
/// [`top_depth`] at a finite placement whose hull centre is not exactly at `z = 0` (the rotation's
/// other rows and the centre's x, y enter it only through zero-weighted terms, which can change
/// nothing but the sign of a zero sum, and the plane's normal in part axes only through `abs`
/// and squares). `None` for any other plane or a centre at `z = 0` (then take [`top_depth`]).
#[inline]
pub fn top_depth_level(hull: &Hull, r2: &Vector3, position_z: f64, surface: &SurfacePlane) -> Option<f64> {
    if surface.normal != Vector3::new(0.0, 0.0, 1.0) {
        return None;
    }
    let c = &hull.center;
    let center_z = (r2.x * c.x + r2.y * c.y + r2.z * c.z) + position_z;
    if center_z == 0.0 {
        return None;
    }
    let s = center_z - surface.offset;
    let exact_extent = match hull.shape {
        HullShape::Sphere { radius } => radius,
        HullShape::Box { dims } => 0.5 * (r2.x.abs() * dims[0] + r2.y.abs() * dims[1] + r2.z.abs() * dims[2]),
        HullShape::Cylinder { radius, length } => {
            let axial = 0.5 * length * r2.x.abs();
            let radial = (1.0 - r2.x * r2.x).max(0.0).sqrt();
            axial + radius * radial
        }
    };
    Some(s - exact_extent)
}

/// A hull placed relative to a plane: what the fast path and the clipping share.
struct Frame<'a> {
    hull: &'a Hull,
    rotation: &'a Matrix3,
    surface: &'a SurfacePlane,
    /// The hull's centre in NED, m.
    center_ned: Vector3,
    /// Depth of the hull's centre, m.
    s: f64,
    /// Plane normal (into the water) in part axes; zero (unused) for the sphere.
    n: Vector3,
    /// Half-extent of the clipped solid along the normal, m: its points have depths within
    /// `s -+ extent`.
    extent: f64,
    /// Depth of the highest point of the exact hull, m.
    top_depth: f64,
}

impl<'a> Frame<'a> {
    #[inline]
    fn new(hull: &'a Hull, rotation: &'a Matrix3, position: &Vector3, surface: &'a SurfacePlane) -> Self {
        let center_ned = rotation * hull.center + position;
        let s = surface.depth(&center_ned);
        let (n, extent, exact_extent) = match hull.shape {
            HullShape::Sphere { radius } => (Vector3::zeros(), radius, radius),
            HullShape::Box { dims } => {
                let n = rotation.tr_mul(&surface.normal);
                let e = 0.5 * (n.x.abs() * dims[0] + n.y.abs() * dims[1] + n.z.abs() * dims[2]);
                (n, e, e)
            }
            HullShape::Cylinder { radius, length } => {
                let n = rotation.tr_mul(&surface.normal);
                let axial = 0.5 * length * n.x.abs();
                let radial = (1.0 - n.x * n.x).max(0.0).sqrt();
                (n, axial + radius * CYLINDER_POLYGON_SCALE * radial, axial + radius * radial)
            }
        };
        debug_assert!(
            !rotation.iter().all(|x| x.is_finite()) || (rotation.tr_mul(rotation) - Matrix3::identity()).amax() < 1e-6,
            "rotation must be orthonormal: {rotation:?}"
        );
        Self { hull, rotation, surface, center_ned, s, n, extent, top_depth: s - exact_extent }
    }

    /// The fast path: the full hull when its highest point is in the water, nothing when its
    /// lowest point is in the air, `None` when the plane may cut it (or an input is NaN).
    #[inline]
    fn bounded(&self) -> Option<Submerged> {
        if self.s - self.extent >= 0.0 {
            let volume = self.hull.volume();
            Some(Submerged { volume, centroid: self.center_ned, fraction: 1.0, top_depth: self.top_depth })
        } else if self.s + self.extent <= 0.0 {
            Some(self.empty())
        } else {
            None
        }
    }

    fn empty(&self) -> Submerged {
        Submerged { volume: 0.0, centroid: self.center_ned, fraction: 0.0, top_depth: self.top_depth }
    }

    /// The clipping path (valid for any placement, also one the fast path would take); kept out
    /// of line so that the inlined fast path stays small.
    #[inline(never)]
    fn clip(&self) -> Submerged {
        if !(self.s.is_finite() && self.n.iter().all(|c| c.is_finite())) {
            return Submerged {
                volume: f64::NAN,
                centroid: Vector3::repeat(f64::NAN),
                fraction: f64::NAN,
                top_depth: f64::NAN,
            };
        }
        match self.hull.shape {
            HullShape::Sphere { radius } => self.cap(radius),
            HullShape::Box { dims } => self.clip_box(dims),
            HullShape::Cylinder { radius, length } => self.clip_prism(radius, length),
        }
    }

    /// The spherical cap below the plane, exact.
    fn cap(&self, a: f64) -> Submerged {
        let full = self.hull.volume();
        let h = (a + self.s).clamp(0.0, 2.0 * a);
        let volume = (PI * h * h * (3.0 * a - h) / 3.0).clamp(0.0, full);
        if volume <= 0.0 {
            return self.empty();
        }
        // from the centre towards the deep side; 3 (2a - h)^2 / (4 (3a - h)), (3a - h) >= a > 0
        let offset = 3.0 * (2.0 * a - h) * (2.0 * a - h) / (4.0 * (3.0 * a - h));
        Submerged {
            volume,
            centroid: self.center_ned + self.surface.normal * offset,
            fraction: volume / full,
            top_depth: self.top_depth,
        }
    }

    /// Which side to integrate: the one without the centre. `sigma` = +1 for the wet side, -1 for
    /// the dry side, and the reference point `q` (hull-centred part coordinates) on the plane.
    fn side(&self) -> (f64, Vector3) {
        let sigma = if self.s < 0.0 { 1.0 } else { -1.0 };
        (sigma, self.n * -self.s)
    }

    /// A vertex `v` (hull-centred part coordinates) relative to `q`, and its depth on the side
    /// `sigma` (positive inside that side).
    #[inline]
    fn vertex(&self, v: Vector3, sigma: f64, q: &Vector3) -> (Vector3, f64) {
        (v - q, sigma * (self.n.dot(&v) + self.s))
    }

    fn clip_box(&self, dims: [f64; 3]) -> Submerged {
        let (sigma, q) = self.side();
        let h = Vector3::new(0.5 * dims[0], 0.5 * dims[1], 0.5 * dims[2]);
        let mut verts = [Vector3::zeros(); 8];
        let mut depth = [0.0; 8];
        for (i, (v, d)) in verts.iter_mut().zip(depth.iter_mut()).enumerate() {
            let corner = Vector3::new(
                if i & 1 == 0 { -h.x } else { h.x },
                if i & 2 == 0 { -h.y } else { h.y },
                if i & 4 == 0 { -h.z } else { h.z },
            );
            (*v, *d) = self.vertex(corner, sigma, &q);
        }
        let mut acc = Moments::default();
        if depth.iter().any(|&d| d > 0.0) {
            for face in &BOX_FACES {
                clip_face(&verts, &depth, face, || parallelogram(&verts, face), Fan::default(), &mut acc);
            }
        }
        self.finish(sigma, &q, &acc)
    }

    fn clip_prism(&self, radius: f64, length: f64) -> Submerged {
        const N: usize = CYLINDER_SIDES;
        let (sigma, q) = self.side();
        let rp = radius * CYLINDER_POLYGON_SCALE;
        let half = 0.5 * length;
        // 0..N: the ring at x = -L/2; N..2N: the ring at x = +L/2
        let mut verts = [Vector3::zeros(); 2 * N];
        let mut depth = [0.0; 2 * N];
        for (k, [c, s]) in UNIT_RING.iter().enumerate() {
            (verts[k], depth[k]) = self.vertex(Vector3::new(-half, rp * c, rp * s), sigma, &q);
            (verts[N + k], depth[N + k]) = self.vertex(Vector3::new(half, rp * c, rp * s), sigma, &q);
        }
        let mut acc = Moments::default();
        if depth.iter().any(|&d| d > 0.0) {
            for face in &PRISM_SIDES {
                clip_face(&verts, &depth, face, || parallelogram(&verts, face), Fan::default(), &mut acc);
            }
            // the ends: regular polygons of area pi r^2 centred on the axis
            let area = PI * radius * radius;
            for (x, face) in [(-half, &PRISM_BACK), (half, &PRISM_FRONT)] {
                let whole = || (Vector3::new(x.signum() * area, 0.0, 0.0), Vector3::new(x, 0.0, 0.0) - q);
                clip_face(&verts, &depth, face, whole, CapSink::new(x - q.x), &mut acc);
            }
        }
        self.finish(sigma, &q, &acc)
    }

    /// The result from the moments of the integrated side.
    fn finish(&self, sigma: f64, q: &Vector3, acc: &Moments) -> Submerged {
        let full = self.hull.volume();
        let v_side = acc.vol6 / 6.0;
        // first moment of the integrated side about the hull's centre, part axes
        let m_side = q * v_side + acc.mom24 / 24.0;
        let (volume, moment) = if sigma > 0.0 { (v_side, m_side) } else { (full - v_side, -m_side) };
        let volume = volume.clamp(0.0, full);
        if volume <= 0.0 {
            return self.empty();
        }
        Submerged {
            volume,
            centroid: self.center_ned + self.rotation * (moment / volume),
            fraction: volume / full,
            top_depth: self.top_depth,
        }
    }
}

/// Sums over signed tetrahedra and pyramids with apex `q`, coordinates relative to `q`: six times
/// the volume and 24 times the first moment about `q`.
#[derive(Default)]
struct Moments {
    vol6: f64,
    mom24: Vector3,
}

impl Moments {
    /// The pyramid from `q` over a planar polygon of area vector `area` (outward, m^2) and area
    /// centroid `centroid` (relative to `q`): volume `area . centroid / 3`, centroid at
    /// `3/4 centroid`.
    #[inline]
    fn add_pyramid(&mut self, area: &Vector3, centroid: &Vector3) {
        let v6 = 2.0 * area.dot(centroid);
        self.vol6 += v6;
        self.mom24 += centroid * (3.0 * v6);
    }
}

/// Clips the convex planar face `idx` (indices into `verts`, counter-clockwise from outside) to
/// the side `depth > 0` and adds the pyramid from `q` over the clipped part to `acc`, without
/// storing the clipped polygon: the clipped vertices stream into `sink`. A face wholly inside
/// takes the pyramid over its `whole` area vector and centroid instead; one wholly outside adds
/// nothing.
fn clip_face<S: PolygonSink>(
    verts: &[Vector3],
    depth: &[f64],
    idx: &[usize],
    whole: impl FnOnce() -> (Vector3, Vector3),
    mut sink: S,
    acc: &mut Moments,
) {
    let inside = idx.iter().filter(|&&i| depth[i] > 0.0).count();
    if inside == 0 {
        return;
    }
    if inside == idx.len() {
        let (area, centroid) = whole();
        acc.add_pyramid(&area, &centroid);
        return;
    }
    // Sutherland-Hodgman, starting with the closing edge (a cyclic shift of the usual order)
    let mut a = idx[idx.len() - 1];
    for &b in idx {
        let (da, db) = (depth[a], depth[b]);
        let (a_in, b_in) = (da > 0.0, db > 0.0);
        if a_in {
            sink.push(&verts[a]);
        }
        if a_in != b_in {
            // the crossing a (1 - t) + b t, t = da / (da - db): symmetric in (a, b) to the bit, and
            // exactly a (or b) when da (or db) is 0
            let den = db - da;
            sink.push(&(verts[a] * (db / den) + verts[b] * (-da / den)));
        }
        a = b;
    }
    sink.close(acc);
}

/// Area vector and centroid of the parallelogram `idx` (four vertices, counter-clockwise).
#[inline]
fn parallelogram(verts: &[Vector3], idx: &[usize; 4]) -> (Vector3, Vector3) {
    let [a, b, c, d] = idx.map(|i| verts[i]);
    ((b - a).cross(&(d - a)), (a + b + c + d) * 0.25)
}

/// Receives the vertices of a clipped convex polygon in order and adds the pyramid over it.
trait PolygonSink {
    fn push(&mut self, p: &Vector3);
    fn close(self, acc: &mut Moments);
}

/// Any planar polygon: a fan of tetrahedra from `q` and the polygon's first vertex. (Plain
/// `[f64; 3]` state: it keeps the generated code free of store-forwarding stalls.)
#[derive(Default)]
struct Fan {
    vol6: f64,
    mom24: [f64; 3],
    first: [f64; 3],
    prev: [f64; 3],
    count: usize,
}

impl PolygonSink for Fan {
    #[inline]
    fn push(&mut self, p: &Vector3) {
        let p = [p.x, p.y, p.z];
        match self.count {
            0 => self.first = p,
            1 => self.prev = p,
            _ => {
                let (a, b) = (self.first, self.prev);
                let cross = [b[1] * p[2] - b[2] * p[1], b[2] * p[0] - b[0] * p[2], b[0] * p[1] - b[1] * p[0]];
                let v6 = a[0] * cross[0] + a[1] * cross[1] + a[2] * cross[2];
                self.vol6 += v6;
                for k in 0..3 {
                    self.mom24[k] += (a[k] + b[k] + p[k]) * v6;
                }
                self.prev = p;
            }
        }
        self.count += 1;
    }

    fn close(self, acc: &mut Moments) {
        acc.vol6 += self.vol6;
        acc.mom24 += Vector3::from(self.mom24);
    }
}

/// A polygon in a plane `x = const` (an end of the prism): its area and centroid by the shoelace
/// formula in (y, z), then one pyramid.
struct CapSink {
    /// The plane's `x`, relative to `q`.
    x: f64,
    first: [f64; 2],
    prev: [f64; 2],
    count: usize,
    /// Twice the signed area (positive counter-clockwise about +x) and the (y, z) centroid sums.
    area2: f64,
    cy: f64,
    cz: f64,
}

impl CapSink {
    fn new(x: f64) -> Self {
        Self { x, first: [0.0; 2], prev: [0.0; 2], count: 0, area2: 0.0, cy: 0.0, cz: 0.0 }
    }

    #[inline]
    fn edge(&mut self, a: [f64; 2], b: [f64; 2]) {
        let cross = a[0] * b[1] - a[1] * b[0];
        self.area2 += cross;
        self.cy += (a[0] + b[0]) * cross;
        self.cz += (a[1] + b[1]) * cross;
    }
}

impl PolygonSink for CapSink {
    #[inline]
    fn push(&mut self, p: &Vector3) {
        let p = [p.y, p.z];
        if self.count == 0 {
            self.first = p;
        } else {
            self.edge(self.prev, p);
        }
        self.prev = p;
        self.count += 1;
    }

    fn close(mut self, acc: &mut Moments) {
        if self.count < 3 {
            return;
        }
        self.edge(self.prev, self.first);
        if self.area2 == 0.0 {
            return;
        }
        let area = Vector3::new(0.5 * self.area2, 0.0, 0.0);
        let centroid = Vector3::new(self.x, self.cy / (3.0 * self.area2), self.cz / (3.0 * self.area2));
        acc.add_pyramid(&area, &centroid);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // ---------------------------------------------------------------- helpers (independent code)

    fn rx(a: f64) -> Matrix3 {
        let (s, c) = a.sin_cos();
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
    }

    fn ry(a: f64) -> Matrix3 {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
    }

    fn rz(a: f64) -> Matrix3 {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    }

    fn deg(d: f64) -> f64 {
        d.to_radians()
    }

    /// SplitMix64, seeded: uniform numbers in [0, 1).
    struct Rng(u64);

    impl Rng {
        fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }

        fn uniform(&mut self) -> f64 {
            (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
        }

        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.uniform()
        }

        fn rotation(&mut self) -> Matrix3 {
            rz(self.range(-PI, PI)) * ry(self.range(-1.5, 1.5)) * rx(self.range(-PI, PI))
        }
    }

    fn hull(shape: HullShape) -> Hull {
        Hull::new(shape, Vector3::zeros()).unwrap()
    }

    /// The clipping path alone, bypassing the fast path.
    fn clipped(h: &Hull, r: &Matrix3, p: &Vector3, surface: &SurfacePlane) -> Submerged {
        Frame::new(h, r, p, surface).clip()
    }

    /// Monte Carlo estimate of the wet volume and its centroid (NED): `n` points uniform in the
    /// hull, drawn in the part frame as `sample` returns them (`None` = rejected), over the
    /// sampled region of volume `region`.
    fn monte_carlo(
        n: usize,
        seed: u64,
        region: f64,
        r: &Matrix3,
        p: &Vector3,
        surface: &SurfacePlane,
        mut sample: impl FnMut(&mut Rng) -> Option<Vector3>,
    ) -> (f64, Vector3) {
        let mut rng = Rng(seed);
        let mut wet = 0usize;
        let mut sum = Vector3::zeros();
        for _ in 0..n {
            if let Some(x) = sample(&mut rng) {
                let w = r * x + p;
                if surface.depth(&w) > 0.0 {
                    wet += 1;
                    sum += w;
                }
            }
        }
        (region * wet as f64 / n as f64, sum / wet as f64)
    }

    /// The tolerance on a Monte Carlo volume of `n` samples of which a share `p` is wet (of the
    /// sampled region): 0.5 % when the body is well immersed, five standard deviations of the
    /// binomial estimate for a thin wet sliver.
    fn mc_tolerance(p: f64, n: usize) -> f64 {
        let sigma = ((1.0 - p) / (p * n as f64)).sqrt();
        if p >= 0.2 { 5e-3 } else { (5.0 * sigma).max(5e-3) }
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    // ---------------------------------------------------------------- tables and constructors

    #[test]
    fn ring_table_and_polygon_scale() {
        for (k, [c, s]) in UNIT_RING.iter().enumerate() {
            let t = 2.0 * PI * k as f64 / CYLINDER_SIDES as f64;
            // the reference itself carries the rounding of t (up to 6.3 rad)
            assert!((c - t.cos()).abs() < 1e-15 && (s - t.sin()).abs() < 1e-15, "k = {k}");
            assert!((c * c + s * s - 1.0).abs() < 3e-16, "k = {k}");
        }
        let n = CYLINDER_SIDES as f64;
        let area = 0.5 * n * CYLINDER_POLYGON_SCALE * CYLINDER_POLYGON_SCALE * (2.0 * PI / n).sin();
        assert!(rel(area, PI) < 1e-15, "polygon area {area}");
    }

    #[test]
    fn constructors_validate() {
        assert!(HullShape::sphere(0.5).is_ok());
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(HullShape::sphere(bad).is_err(), "radius {bad}");
            assert!(HullShape::cuboid([1.0, bad, 1.0]).is_err(), "dims {bad}");
            assert!(HullShape::cylinder(bad, 1.0).is_err(), "radius {bad}");
            assert!(HullShape::cylinder(1.0, bad).is_err(), "length {bad}");
        }
        assert!(HullShape::cuboid([1e200, 1e200, 1.0]).is_err(), "overflowing volume");
        assert!(HullShape::sphere(1e-120).is_err(), "underflowing volume");
        assert!(HullShape::cuboid([1e-120; 3]).is_err(), "underflowing volume");
        assert!(HullShape::cuboid([1e-120, 1.0, 1.0]).is_ok());
        assert!(Hull::new(HullShape::Sphere { radius: -1.0 }, Vector3::zeros()).is_err());
        assert!(Hull::new(HullShape::Sphere { radius: 1.0 }, Vector3::new(0.0, f64::NAN, 0.0)).is_err());

        let calm = SurfacePlane::calm();
        assert_eq!(calm.depth(&Vector3::new(3.0, -2.0, 0.7)), 0.7);
        let up = SurfacePlane::through(&Vector3::new(0.0, 0.0, -1.0), &Vector3::new(0.0, 0.0, -2.0)).unwrap();
        let down = SurfacePlane::through(&Vector3::new(5.0, 1.0, -1.0), &Vector3::new(0.0, 0.0, 3.0)).unwrap();
        assert_eq!(up, down);
        assert_eq!(*up.normal(), Vector3::new(0.0, 0.0, 1.0));
        assert_eq!(up.offset(), -1.0);
        assert_eq!(up.depth(&Vector3::new(0.0, 0.0, 1.0)), 2.0);
        let tilted = SurfacePlane::through(&Vector3::zeros(), &Vector3::new(-1.0, 0.0, -1.0)).unwrap();
        assert!((tilted.normal() - Vector3::new(1.0, 0.0, 1.0) * FRAC_1_SQRT_2).norm() < 3e-16);
        let o = Vector3::zeros();
        assert!(SurfacePlane::through(&o, &Vector3::zeros()).is_err());
        assert!(SurfacePlane::through(&o, &Vector3::new(1.0, 1.0, 0.0)).is_err());
        assert!(SurfacePlane::through(&o, &Vector3::new(0.0, 0.0, f64::NAN)).is_err());
        assert!(SurfacePlane::through(&Vector3::new(f64::INFINITY, 0.0, 0.0), &Vector3::z()).is_err());
    }

    #[test]
    fn non_finite_pose_gives_nan() {
        let calm = SurfacePlane::calm();
        for shape in [
            HullShape::Sphere { radius: 0.5 },
            HullShape::Box { dims: [1.0; 3] },
            HullShape::Cylinder { radius: 0.2, length: 1.0 },
        ] {
            let r = submerged(&hull(shape), &Matrix3::identity(), &Vector3::new(0.0, f64::NAN, 0.0), &calm);
            assert!(r.volume.is_nan() && r.fraction.is_nan() && r.top_depth.is_nan(), "{shape:?}: {r:?}");
            let mut bad = Matrix3::identity();
            bad[(2, 2)] = f64::NAN;
            let r = submerged(&hull(shape), &bad, &Vector3::zeros(), &calm);
            assert!(r.volume.is_nan(), "{shape:?}: {r:?}");
        }
    }

    // ---------------------------------------------------------------- sphere

    #[test]
    fn sphere_fully_submerged_and_emerged() {
        // binary fractions, so that the touching cases below are exact
        let a = 0.5;
        let h = Hull::new(HullShape::sphere(a).unwrap(), Vector3::new(0.125, 0.0, -0.25)).unwrap();
        let full = 4.0 / 3.0 * PI * a * a * a;
        let r = submerged(&h, &Matrix3::identity(), &Vector3::new(1.0, 2.0, 3.0), &SurfacePlane::calm());
        assert_eq!(r.volume, full);
        assert_eq!(r.fraction, 1.0);
        assert_eq!(r.centroid, Vector3::new(1.125, 2.0, 2.75));
        assert_eq!(r.top_depth, 2.25);
        let r = submerged(&h, &Matrix3::identity(), &Vector3::new(1.0, 2.0, -0.5), &SurfacePlane::calm());
        assert_eq!((r.volume, r.fraction, r.top_depth), (0.0, 0.0, -1.25));
        // touching the surface from below and from above
        let r = submerged(&h, &Matrix3::identity(), &Vector3::new(0.0, 0.0, 0.75), &SurfacePlane::calm());
        assert_eq!((r.volume, r.fraction, r.top_depth), (full, 1.0, 0.0));
        let r = submerged(&h, &Matrix3::identity(), &Vector3::new(0.0, 0.0, -0.25), &SurfacePlane::calm());
        assert_eq!((r.volume, r.fraction), (0.0, 0.0));
    }

    #[test]
    fn sphere_half_submerged() {
        let a = 0.3;
        let r = submerged(
            &hull(HullShape::sphere(a).unwrap()),
            &Matrix3::identity(),
            &Vector3::zeros(),
            &SurfacePlane::calm(),
        );
        assert!(rel(r.volume, 2.0 / 3.0 * PI * a * a * a) < 1e-15);
        assert!((r.fraction - 0.5).abs() < 1e-15);
        assert!((r.centroid - Vector3::new(0.0, 0.0, 3.0 * a / 8.0)).norm() < 1e-16);
        assert_eq!(r.top_depth, -a);
    }

    /// The cap against a quadrature of the slices `pi (a^2 - z^2)`: volume and centroid depth.
    #[test]
    fn sphere_cap_against_quadrature() {
        let a = 0.5;
        let h = hull(HullShape::sphere(a).unwrap());
        for zc in [-0.49, -0.4, -0.25, -0.1, 0.0, 0.05, 0.2, 0.33, 0.45, 0.499] {
            // wet slices: sphere-local z from -zc (the surface) to a; composite Simpson, 2000 cells
            let (lo, hi, m) = (-zc, a, 2000);
            let step = (hi - lo) / m as f64;
            let (mut v, mut mz) = (0.0, 0.0);
            for i in 0..=m {
                let z = lo + i as f64 * step;
                let w = if i == 0 || i == m {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                let area = PI * (a * a - z * z);
                v += w * area;
                mz += w * area * z;
            }
            v *= step / 3.0;
            mz *= step / 3.0;
            let r = submerged(&h, &Matrix3::identity(), &Vector3::new(0.0, 0.0, zc), &SurfacePlane::calm());
            assert!(rel(r.volume, v) < 1e-12, "zc {zc}: {} vs {v}", r.volume);
            assert!((r.centroid.z - (zc + mz / v)).abs() < 1e-12, "zc {zc}: {} vs {}", r.centroid.z, zc + mz / v);
            assert!(r.centroid.x.abs() < 1e-16 && r.centroid.y.abs() < 1e-16);
            assert!((r.fraction - v / (4.0 / 3.0 * PI * a * a * a)).abs() < 1e-12);
        }
    }

    #[test]
    fn sphere_rotation_invariance() {
        let c = Vector3::new(0.3, -0.2, 0.1);
        let off = Hull::new(HullShape::sphere(0.25).unwrap(), c).unwrap();
        let centred = hull(HullShape::sphere(0.25).unwrap());
        let p = Vector3::new(1.0, -1.0, 0.05);
        let mut rng = Rng(7);
        let calm = SurfacePlane::calm();
        let reference = submerged(&centred, &Matrix3::identity(), &p, &calm);
        for _ in 0..50 {
            let r = rng.rotation();
            let a = submerged(&off, &r, &p, &calm);
            let b = submerged(&centred, &Matrix3::identity(), &(p + r * c), &calm);
            assert!((a.volume - b.volume).abs() < 1e-15 && (a.centroid - b.centroid).norm() < 1e-15, "{a:?} {b:?}");
            // a centred sphere ignores its rotation altogether
            assert_eq!(submerged(&centred, &r, &p, &calm), reference);
        }
    }

    // ---------------------------------------------------------------- box

    #[test]
    fn box_axis_aligned_at_depths() {
        let dims = [1.2, 0.8, 0.5];
        let h = Hull::new(HullShape::cuboid(dims).unwrap(), Vector3::new(0.1, 0.2, 0.0)).unwrap();
        let p = Vector3::new(3.0, -1.0, 0.0);
        for zc in [-0.3, -0.25, -0.2, -0.1, -0.01, 0.0, 0.07, 0.2, 0.249, 0.25, 0.4] {
            let pos = p + Vector3::new(0.0, 0.0, zc);
            let r = submerged(&h, &Matrix3::identity(), &pos, &SurfacePlane::calm());
            let (top, bottom) = (zc - 0.25, zc + 0.25);
            let wet = (bottom - top.max(0.0)).clamp(0.0, 0.5);
            let v = dims[0] * dims[1] * wet;
            assert!((r.volume - v).abs() < 1e-14, "zc {zc}: {} vs {v}", r.volume);
            assert!((r.fraction - wet / 0.5).abs() < 1e-14);
            assert!((r.top_depth - top).abs() < 1e-15);
            if wet > 0.0 {
                let c = Vector3::new(3.1, -0.8, 0.5 * (top.max(0.0) + bottom));
                assert!((r.centroid - c).norm() < 1e-14, "zc {zc}: {:?} vs {c:?}", r.centroid);
            }
        }
    }

    #[test]
    fn box_rotated_against_monte_carlo() {
        let dims = [1.0, 0.6, 0.4];
        let h = hull(HullShape::cuboid(dims).unwrap());
        let r = ry(deg(20.0)) * rx(deg(30.0));
        let calm = SurfacePlane::calm();
        let region = dims[0] * dims[1] * dims[2];
        for zc in [0.1, 0.0, -0.15] {
            let p = Vector3::new(0.5, 0.2, zc);
            let s = submerged(&h, &r, &p, &calm);
            let (v, c) = monte_carlo(1_000_000, 42, region, &r, &p, &calm, |g| {
                Some(Vector3::new(
                    g.range(-0.5, 0.5) * dims[0],
                    g.range(-0.5, 0.5) * dims[1],
                    g.range(-0.5, 0.5) * dims[2],
                ))
            });
            let (ev, ec) = (rel(s.volume, v), (s.centroid - c).norm() / dims[0]);
            eprintln!(
                "box 30x/20y at zc {zc}: fraction {:.4}, volume rel. diff {ev:.2e}, centroid diff / L {ec:.2e}",
                s.fraction
            );
            assert!(s.fraction > 0.1 && s.fraction < 0.9);
            assert!(ev < mc_tolerance(v / region, 1_000_000) && ec < 5e-3, "zc {zc}");
        }
    }

    #[test]
    fn box_face_edge_and_vertices_on_the_plane() {
        let dims = [2.0, 1.0, 0.5];
        let h = hull(HullShape::cuboid(dims).unwrap());
        let full = 1.0;
        let calm = SurfacePlane::calm();
        let id = Matrix3::identity();
        // top face in the plane: full; bottom face in the plane: empty (both paths, exactly)
        for (zc, v) in [(0.25, full), (-0.25, 0.0)] {
            let p = Vector3::new(0.0, 0.0, zc);
            let a = submerged(&h, &id, &p, &calm);
            assert_eq!((a.volume, a.fraction), (v, v / full));
            assert_eq!(a, clipped(&h, &id, &p, &calm), "zc {zc}");
        }
        // the same in a tilted world: the plane through a face of a rotated box
        let q = ry(deg(20.0)) * rx(deg(30.0));
        let pos = Vector3::new(0.3, -0.4, 1.0);
        for (face, v) in [(-0.25, full), (0.25, 0.0)] {
            let plane = SurfacePlane::through(&(pos + q * Vector3::new(0.0, 0.0, face)), &(q * Vector3::z())).unwrap();
            for r in [submerged(&h, &q, &pos, &plane), clipped(&h, &q, &pos, &plane)] {
                assert!((r.volume - v).abs() < 1e-14, "face {face}: {r:?}");
                if v > 0.0 {
                    assert!((r.centroid - pos).norm() < 1e-14);
                }
                assert!(r.top_depth.abs() < 1e-15 || v == 0.0);
            }
        }
        // a unit cube turned 45 deg about x (exact matrix) with its centre on the plane: four
        // vertices and two edges exactly in the plane; the wet half is a triangular prism
        let cube = hull(HullShape::cuboid([1.0; 3]).unwrap());
        let c = FRAC_1_SQRT_2;
        let r45 = Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -c, 0.0, c, c);
        for r in [submerged(&cube, &r45, &Vector3::zeros(), &calm), clipped(&cube, &r45, &Vector3::zeros(), &calm)] {
            assert!((r.volume - 0.5).abs() < 1e-15, "{r:?}");
            assert!((r.centroid - Vector3::new(0.0, 0.0, c / 3.0)).norm() < 1e-15, "{r:?}");
            assert!((r.top_depth + c).abs() < 1e-15);
        }
        // the same cube with an edge in the plane from below (full) and from above (empty)
        for (zc, v) in [(c, 1.0), (-c, 0.0)] {
            let p = Vector3::new(0.0, 0.0, zc);
            for r in [submerged(&cube, &r45, &p, &calm), clipped(&cube, &r45, &p, &calm)] {
                assert!((r.volume - v).abs() < 1e-15, "zc {zc}: {r:?}");
            }
        }
    }

    // ---------------------------------------------------------------- cylinder

    /// Exact wet area and centroid depth (below the axis) of a circle of radius `a` whose centre
    /// is at depth `zc`.
    fn circular_segment(a: f64, zc: f64) -> (f64, f64) {
        let h = (a + zc).clamp(0.0, 2.0 * a); // wet height
        let alpha = ((a - h) / a).clamp(-1.0, 1.0).acos(); // half angle of the wet arc
        let area = a * a * (alpha - alpha.sin() * alpha.cos());
        let ybar =
            if area > 0.0 { 4.0 * a * alpha.sin().powi(3) / (3.0 * (2.0 * alpha - (2.0 * alpha).sin())) } else { 0.0 };
        (area, ybar)
    }

    #[test]
    fn cylinder_horizontal_axis_at_surface() {
        let (a, l) = (0.25, 2.0);
        let h = hull(HullShape::cylinder(a, l).unwrap());
        for yaw in [0.0, deg(37.0)] {
            for roll in [0.0, deg(3.0), PI / 32.0] {
                let r = rz(yaw) * rx(roll);
                let s = submerged(&h, &r, &Vector3::zeros(), &SurfacePlane::calm());
                let full = PI * a * a * l;
                // the accuracy stated in the module documentation
                assert!((s.volume - full / 2.0).abs() < 5e-5 * full, "roll {roll}: {}", s.volume / full);
                assert!((s.centroid.z - 4.0 * a / (3.0 * PI)).abs() < 3e-4 * a, "roll {roll}: {}", s.centroid.z);
                // along the axis: symmetric; across it: the polygon's asymmetry at this roll
                assert!((s.centroid - Vector3::new(0.0, 0.0, s.centroid.z)).norm() < 3e-4 * a, "{:?}", s.centroid);
                assert!((r.transpose() * s.centroid).x.abs() < 1e-15, "{:?}", s.centroid);
                assert_eq!(s.top_depth, -a);
                if roll == 0.0 {
                    // the polygon is symmetric about the horizontal through the axis
                    assert!((s.fraction - 0.5).abs() < 1e-14);
                }
            }
        }
    }

    /// The accuracy stated in the module documentation.
    #[test]
    fn cylinder_horizontal_segment_error() {
        let (a, l) = (0.3, 1.0);
        let h = hull(HullShape::cylinder(a, l).unwrap());
        let full = PI * a * a * l;
        // volume error / full volume; moment error about the axis / (full volume r); centroid error
        // / r where the exact fraction is at least 1 %, and at any fraction
        let (mut ev, mut em, mut ec, mut ec_any) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let mut ec10 = 0.0f64;
        for i in 0..=2000 {
            let zc = -a + 2.0 * a * i as f64 / 2000.0;
            for j in 0..16 {
                let r = rx(2.0 * PI / 32.0 * j as f64 / 16.0);
                let s = submerged(&h, &r, &Vector3::new(0.0, 0.0, zc), &SurfacePlane::calm());
                let (area, ybar) = circular_segment(a, zc);
                let exact = area * l;
                ev = ev.max((s.volume - exact).abs() / full);
                let moment = (s.centroid - Vector3::new(0.0, 0.0, zc)) * s.volume;
                em = em.max((moment - Vector3::new(0.0, 0.0, ybar * exact)).norm() / (full * a));
                if exact > 0.0 && s.volume > 0.0 {
                    let dc = (s.centroid - Vector3::new(0.0, 0.0, zc + ybar)).norm() / a;
                    ec_any = ec_any.max(dc);
                    if exact >= 0.01 * full {
                        ec = ec.max(dc);
                    }
                    if exact >= 0.1 * full {
                        ec10 = ec10.max(dc);
                    }
                }
            }
        }
        eprintln!(
            "horizontal cylinder, 32-gon: max |dV| / V = {ev:.3e}, max |d(V c)| / (V r) = {em:.3e}, \
             max |dc| / r = {ec10:.3e} (fraction >= 10 %), {ec:.3e} (>= 1 %), {ec_any:.3e} (any)"
        );
        assert!(ev < 5e-5 && em < 5e-5, "{ev} {em}");
        assert!(ec10 < 3e-4 && ec < 1.5e-3 && ec_any < 0.1, "{ec10} {ec} {ec_any}");
    }

    #[test]
    fn cylinder_vertical_is_exact() {
        let (a, l) = (0.2, 1.5);
        let h = hull(HullShape::cylinder(a, l).unwrap());
        // part x -> NED -z (axis vertical), exact matrix
        let up = Matrix3::new(0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0);
        for roll in [0.0, deg(5.0), deg(50.0)] {
            let r = up * rx(roll);
            for zc in [-0.8, -0.75, -0.6, -0.2, 0.0, 0.3, 0.7, 0.75, 0.9] {
                let p = Vector3::new(0.4, -0.3, zc);
                let s = submerged(&h, &r, &p, &SurfacePlane::calm());
                let (top, bottom) = (zc - 0.75, zc + 0.75);
                let wet = (bottom - top.max(0.0)).clamp(0.0, l);
                assert!((s.volume - PI * a * a * wet).abs() < 1e-14, "zc {zc}: {} vs {}", s.volume, PI * a * a * wet);
                assert!((s.fraction - wet / l).abs() < 1e-14);
                assert!((s.top_depth - top).abs() < 1e-15);
                if wet > 0.0 {
                    let c = Vector3::new(0.4, -0.3, 0.5 * (top.max(0.0) + bottom));
                    assert!((s.centroid - c).norm() < 1e-14, "zc {zc}: {:?} vs {c:?}", s.centroid);
                }
            }
        }
    }

    #[test]
    fn cylinder_tilted_against_monte_carlo() {
        let (a, l) = (0.3, 1.5);
        let h = Hull::new(HullShape::cylinder(a, l).unwrap(), Vector3::new(0.2, 0.0, 0.1)).unwrap();
        let r = rz(deg(15.0)) * ry(deg(35.0)) * rx(deg(10.0));
        let calm = SurfacePlane::calm();
        let region = l * 4.0 * a * a;
        for zc in [0.1, -0.1, -0.3] {
            let p = Vector3::new(-1.0, 0.5, zc);
            let s = submerged(&h, &r, &p, &calm);
            let c0 = *h.center();
            let (v, c) = monte_carlo(1_000_000, 2024, region, &r, &p, &calm, |g| {
                let (x, y, z) = (g.range(-0.5, 0.5) * l, g.range(-a, a), g.range(-a, a));
                (y * y + z * z <= a * a).then(|| c0 + Vector3::new(x, y, z))
            });
            let (ev, ec) = (rel(s.volume, v), (s.centroid - c).norm() / l);
            eprintln!(
                "cylinder tilted at zc {zc}: fraction {:.4}, volume rel. diff {ev:.2e}, centroid diff / L {ec:.2e}",
                s.fraction
            );
            assert!(s.fraction > 0.1 && s.fraction < 0.9);
            assert!(ev < mc_tolerance(v / region, 1_000_000) && ec < 5e-3, "zc {zc}");
        }
    }

    // ---------------------------------------------------------------- all shapes

    /// Rotating the whole world (hull pose and surface plane) rotates the centroid and keeps the
    /// volume.
    #[test]
    fn world_rotation_invariance() {
        let mut rng = Rng(11);
        let shapes = [HullShape::Box { dims: [0.9, 0.5, 0.3] }, HullShape::Cylinder { radius: 0.2, length: 1.1 }];
        for shape in shapes {
            let h = Hull::new(shape, Vector3::new(0.1, -0.05, 0.02)).unwrap();
            for _ in 0..40 {
                let r = rng.rotation();
                let p = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-0.3, 0.3));
                let q = rz(rng.range(-PI, PI)) * ry(rng.range(-1.0, 1.0)) * rx(rng.range(-1.0, 1.0));
                let a = submerged(&h, &r, &p, &SurfacePlane::calm());
                let plane = SurfacePlane::through(&Vector3::zeros(), &(q * Vector3::z())).unwrap();
                let b = submerged(&h, &(q * r), &(q * p), &plane);
                assert!((a.volume - b.volume).abs() < 1e-14 * h.volume(), "{shape:?}: {a:?} {b:?}");
                assert!((q * a.centroid - b.centroid).norm() < 1e-13, "{shape:?}: {a:?} {b:?}");
                assert!((a.top_depth - b.top_depth).abs() < 1e-14);
            }
        }
    }

    /// Lowering a tilted body through the surface: the volume never decreases and never grows by
    /// more than the largest horizontal section (bounded by the projected area) times the step.
    #[test]
    fn volume_is_continuous_through_the_surface() {
        let r = rz(deg(10.0)) * ry(deg(25.0)) * rx(deg(40.0));
        let cases = [
            HullShape::Sphere { radius: 0.3 },
            HullShape::Box { dims: [1.0, 0.6, 0.4] },
            HullShape::Cylinder { radius: 0.25, length: 1.2 },
            HullShape::Cylinder { radius: 0.25, length: 1.2 }, // horizontal, below
        ];
        for (i, shape) in cases.into_iter().enumerate() {
            let r = if i == 3 { rz(deg(20.0)) } else { r };
            let h = hull(shape);
            let n = r.transpose() * Vector3::z(); // vertical in part axes
            let area = match shape {
                HullShape::Sphere { radius } => PI * radius * radius,
                HullShape::Box { dims } => {
                    n.x.abs() * dims[1] * dims[2] + n.y.abs() * dims[0] * dims[2] + n.z.abs() * dims[0] * dims[1]
                }
                HullShape::Cylinder { radius, length } => {
                    n.x.abs() * PI * radius * radius
                        + (1.0 - n.x * n.x).sqrt() * 2.0 * radius * CYLINDER_POLYGON_SCALE * length
                }
            };
            let reach = shape.bounding_radius() + 0.01;
            let steps = 4000;
            let dz = 2.0 * reach / steps as f64;
            let mut prev = submerged(&h, &r, &Vector3::new(0.0, 0.0, -reach), &SurfacePlane::calm());
            assert_eq!(prev.volume, 0.0);
            let mut max_jump = 0.0f64;
            for k in 1..=steps {
                let s = submerged(&h, &r, &Vector3::new(0.0, 0.0, -reach + k as f64 * dz), &SurfacePlane::calm());
                let dv = s.volume - prev.volume;
                assert!(dv >= -1e-14 * h.volume(), "{shape:?} step {k}: volume decreased by {dv}");
                assert!(dv <= area * dz * (1.0 + 1e-9) + 1e-14, "{shape:?} step {k}: jump {dv} > {}", area * dz);
                max_jump = max_jump.max(dv / (area * dz));
                prev = s;
            }
            assert_eq!(prev.fraction, 1.0);
            assert!(max_jump > 0.3, "{shape:?}: the sweep missed the body");
            // no step at the fast path's thresholds either: tiny moves across them
            let calm = SurfacePlane::calm();
            for top in [true, false] {
                let fr = Frame::new(&h, &r, &Vector3::zeros(), &calm);
                let edge = if top { fr.extent - fr.s } else { -fr.extent - fr.s };
                for eps in [1e-9, 1e-12] {
                    let a = submerged(&h, &r, &Vector3::new(0.0, 0.0, edge - eps), &SurfacePlane::calm());
                    let b = submerged(&h, &r, &Vector3::new(0.0, 0.0, edge + eps), &SurfacePlane::calm());
                    assert!(
                        (b.volume - a.volume).abs() <= area * 2.0 * eps * 1.01 + 1e-15,
                        "{shape:?} {top}: {a:?} {b:?}"
                    );
                    if top {
                        assert!((b.centroid - a.centroid).norm() < 1e-6, "{shape:?}: {a:?} {b:?}");
                    }
                }
            }
        }
    }

    /// The level-surface top depth from the rotation's third row is bit for bit [`top_depth`],
    /// axis-aligned placements (exact zeros in the rotation) included.
    #[test]
    fn top_depth_level_is_bit_for_bit_top_depth() {
        let mut rng = Rng(11);
        let shapes = [
            HullShape::Sphere { radius: 0.3 },
            HullShape::Box { dims: [0.9, 0.5, 0.3] },
            HullShape::Cylinder { radius: 0.2, length: 1.1 },
        ];
        let aligned = [Matrix3::identity(), rz(std::f64::consts::PI), ry(0.5) * rz(std::f64::consts::FRAC_PI_2)];
        for shape in shapes {
            for center in [Vector3::zeros(), Vector3::new(0.1, -0.05, 0.02)] {
                let h = Hull::new(shape, center).unwrap();
                for surface in [SurfacePlane::calm(), SurfacePlane::level(0.3), SurfacePlane::level(-1.5)] {
                    for i in 0..200 {
                        let r = if i < aligned.len() { aligned[i] } else { rng.rotation() };
                        let p = Vector3::new(rng.range(-5.0, 5.0), rng.range(-5.0, 5.0), rng.range(-3.0, 3.0));
                        let r2 = Vector3::new(r[(2, 0)], r[(2, 1)], r[(2, 2)]);
                        let level = top_depth_level(&h, &r2, p.z, &surface).expect("level, centre off z = 0");
                        let full = top_depth(&h, &r, &p, &surface);
                        assert_eq!(level.to_bits(), full.to_bits(), "{shape:?} {r} {p}");
                    }
                }
            }
        }
        let wave = SurfacePlane::through(&Vector3::zeros(), &Vector3::new(0.1, -0.2, -1.0)).unwrap();
        let h = Hull::new(HullShape::Sphere { radius: 0.3 }, Vector3::zeros()).unwrap();
        assert!(top_depth_level(&h, &Vector3::z(), 1.0, &wave).is_none());
        assert!(top_depth_level(&h, &Vector3::z(), 0.0, &SurfacePlane::calm()).is_none());
    }

    /// The fast path and the clipping path agree, to the bit, for fully submerged (and fully
    /// emerged) hulls in any attitude.
    #[test]
    fn fast_path_equals_clipping_path() {
        let mut rng = Rng(5);
        let shapes = [
            HullShape::Sphere { radius: 0.3 },
            HullShape::Box { dims: [0.9, 0.5, 0.3] },
            HullShape::Cylinder { radius: 0.2, length: 1.1 },
        ];
        let wave = SurfacePlane::through(&Vector3::new(0.0, 0.0, -0.2), &Vector3::new(0.1, -0.2, -1.0)).unwrap();
        for shape in shapes {
            let h = Hull::new(shape, Vector3::new(0.1, -0.05, 0.02)).unwrap();
            for surface in [SurfacePlane::calm(), wave] {
                for _ in 0..100 {
                    let r = rng.rotation();
                    for z in [rng.range(1.0, 100.0), rng.range(-100.0, -1.0)] {
                        let p = Vector3::new(rng.range(-5.0, 5.0), rng.range(-5.0, 5.0), z);
                        let frame = Frame::new(&h, &r, &p, &surface);
                        let fast = frame.bounded().expect("clear of the plane");
                        let slow = frame.clip();
                        assert_eq!(fast, slow, "{shape:?} z {z}");
                        assert_eq!(fast, submerged(&h, &r, &p, &surface));
                        assert_eq!(fast.fraction, if z > 0.0 { 1.0 } else { 0.0 });
                        if z > 0.0 {
                            assert_eq!(fast.centroid, r * h.center() + p);
                        }
                    }
                }
            }
        }
    }

    /// The deep case takes the fast path (no clipping) and a crossing one does not. Asserts
    /// nothing about time.
    #[test]
    fn deep_case_takes_the_fast_path() {
        let shapes = [
            HullShape::Sphere { radius: 0.3 },
            HullShape::Box { dims: [0.9, 0.5, 0.3] },
            HullShape::Cylinder { radius: 0.2, length: 1.1 },
        ];
        let r = ry(deg(20.0)) * rx(deg(30.0));
        let calm = SurfacePlane::calm();
        for shape in shapes {
            let h = hull(shape);
            let mut total = 0.0;
            for k in 0..10_000 {
                let p = std::hint::black_box(Vector3::new(0.0, 0.0, 5.0 + 1e-3 * k as f64));
                assert!(Frame::new(&h, &r, &p, &calm).bounded().is_some());
                total += std::hint::black_box(submerged(&h, &r, &p, &calm)).fraction;
            }
            assert_eq!(total, 10_000.0);
            assert!(Frame::new(&h, &r, &Vector3::new(0.0, 0.0, 0.05), &calm).bounded().is_none());
            assert!(Frame::new(&h, &r, &Vector3::new(0.0, 0.0, -5.0), &calm).bounded().is_some());
        }
    }
}
