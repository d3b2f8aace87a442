//! Muscle wrapping over cylinders and spheres, OpenSim's semantics (WrapCylinder, WrapSphere,
//! PathWrap, GeometryPath's wrapping pass).
//!
//! A wrap object is a surface fixed on a body (or ground) by a frame; a cylinder's axis is the
//! frame's z axis, centred on the origin, of finite length for the wrap test only. A quadrant
//! (`+x`, `-y`, ..., or `all`) constrains the side the path may wrap on. A muscle lists its
//! wraps in order, each over a range of its path points (default: all).
//!
//! For every wrap the straight segment between two consecutive points of the current path
//! (original points and tangent points of other wraps) that hits the object is replaced by
//! the straight tangent lines and the geodesic on the surface: a great-circle arc on a sphere,
//! a helix on a cylinder (a straight line once the cylinder and its tangent planes are
//! unrolled). Which segment, and whether it wraps, follows OpenSim: a segment that intersects
//! the object (or, for a quadrant, passes on the forbidden side) must wrap; among the others
//! the one of least length change is taken; a point inside the radius disables it.
//!
//! The length gradient: the wrapped length is the minimum over tangent points of the path
//! through them, so (envelope theorem) its derivative is that of the straight tangent segments
//! with the tangent points held fixed on the wrap object's body, the arc's length being
//! invariant under rigid motion. The columns therefore treat tangent points as fixed points
//! of the wrap object's body: the force on it is the change of direction of the path.

use crate::model::Model;
use crate::muscle::PathPoint;
use crate::workspace::Workspace;
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;

/// The surface of a wrap object in its own frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WrapShape {
    /// axis z, centred on the origin; `length` limits where the tangent points may lie (m)
    Cylinder { radius: f64, length: f64 },
    /// centred on the origin (m)
    Sphere { radius: f64 },
}

/// The side a path may wrap on: `axis` 0, 1, 2 (x, y, z) and `sign` +1 or -1; `sign` 0 is
/// unconstrained (`all`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quadrant {
    pub axis: usize,
    pub sign: i8,
}

impl Quadrant {
    pub const ALL: Quadrant = Quadrant { axis: 0, sign: 0 };

    /// OpenSim's quadrant text: `all`, `+x`, `x`, `-x`, `+y`, ... (case-insensitive).
    pub fn parse(text: &str) -> Option<Quadrant> {
        let t = text.trim().to_ascii_lowercase();
        if t.is_empty() || t == "all" {
            return Some(Quadrant::ALL);
        }
        let (sign, rest) = match t.as_bytes()[0] {
            b'-' => (-1, &t[1..]),
            b'+' => (1, &t[1..]),
            _ => (1, &t[..]),
        };
        let axis = match rest {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return None,
        };
        Some(Quadrant { axis, sign })
    }
}

/// A wrap object of the model.
#[derive(Debug, Clone, PartialEq)]
pub struct WrapObject {
    pub name: String,
    /// `None` is ground
    pub body: Option<usize>,
    /// m, the wrap frame's origin in the body frame
    pub location_in_body: Vector3<f64>,
    /// the wrap frame's orientation in the body frame
    pub rotation_in_body: Matrix3<f64>,
    pub shape: WrapShape,
    pub quadrant: Quadrant,
    /// an inactive object never wraps
    pub active: bool,
}

/// One wrap of a muscle: over wrap object `object`, for the path points `start..=end` of each
/// strand (0-based indices into the strand's points, inactive ones included; `None`: the
/// first / last point).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathWrap {
    pub object: usize,
    pub start: Option<usize>,
    pub end: Option<usize>,
}

/// A wrap object as the builder takes it.
#[derive(Debug, Clone, PartialEq)]
pub struct WrapObjectSpec {
    pub name: String,
    /// body name or `ground`
    pub body: String,
    /// m
    pub location: [f64; 3],
    /// rad, body-fixed X-Y-Z (OpenSim's xyz_body_rotation)
    pub xyz_body_rotation: [f64; 3],
    pub shape: WrapShape,
    pub quadrant: Quadrant,
    pub active: bool,
}

/// A muscle's wrap as the builder takes it; a muscle's wraps apply in the order given.
#[derive(Debug, Clone, PartialEq)]
pub struct PathWrapSpec {
    pub muscle: String,
    pub wrap_object: String,
    /// 0-based first and last path point; `None`: the whole path
    pub start: Option<usize>,
    pub end: Option<usize>,
}

/// A wrapped segment in the wrap object's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrapping {
    /// m, the tangent point of the line from the first point
    pub t1: Vector3<f64>,
    /// m, the tangent point of the line to the second point
    pub t2: Vector3<f64>,
    /// m, the geodesic's length on the surface from t1 to t2
    pub arc: f64,
}

impl Wrapping {
    /// m, the length of the path p -> t1 -> (surface) -> t2 -> q.
    pub fn length(&self, p: &Vector3<f64>, q: &Vector3<f64>) -> f64 {
        (self.t1 - p).norm() + self.arc + (q - self.t2).norm()
    }
}

/// What a wrap object does to one straight segment (OpenSim's WrapAction).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WrapOutcome {
    NoWrap,
    /// a point lies inside the radius: no wrapping
    InsideRadius,
    /// the segment may wrap; among several, the least length change wins
    Wrapped(Wrapping),
    /// the segment intersects the object: it must wrap
    Mandatory(Wrapping),
}

impl WrapOutcome {
    pub fn wrapping(&self) -> Option<&Wrapping> {
        match self {
            WrapOutcome::Wrapped(w) | WrapOutcome::Mandatory(w) => Some(w),
            _ => None,
        }
    }
}

fn dsign(x: f64) -> i8 {
    if x >= 0.0 {
        1
    } else {
        -1
    }
}

/// angle in [0, 2 pi)
fn wrap_angle(a: f64) -> f64 {
    let r = a.rem_euclid(2.0 * PI);
    if r >= 2.0 * PI {
        0.0
    } else {
        r
    }
}

/// The planar problem: points at polar (rho, phi) outside a circle of radius r about the
/// origin; the path travels counter-clockwise around the circle when `sense` is +1. Returns
/// the tangent point angles and the arc angle.
fn circle_wrap(r: f64, p: (f64, f64), q: (f64, f64), sense: f64) -> (f64, f64, f64) {
    let ap = (r / p.0).clamp(-1.0, 1.0).acos();
    let aq = (r / q.0).clamp(-1.0, 1.0).acos();
    let a1 = p.1 + sense * ap;
    let a2 = q.1 - sense * aq;
    let arc = wrap_angle(sense * (a2 - a1));
    (a1, a2, arc)
}

/// The sense of travel around a cylinder with a quadrant on x or y, by OpenSim's choice of
/// tangent points on the active side: of the first point's two tangent points, the one on the
/// active side; if both or neither are, the second point's decides; if none of the four is,
/// the pair whose tangent points lie further apart. Counter-clockwise: true.
fn constrained_sense(r: f64, p: (f64, f64), q: (f64, f64), quad: &Quadrant) -> bool {
    let active = |ang: f64| {
        let c = if quad.axis == 0 { ang.cos() } else { ang.sin() };
        dsign(r * c) == quad.sign
    };
    let ap = (r / p.0).clamp(-1.0, 1.0).acos();
    let aq = (r / q.0).clamp(-1.0, 1.0).acos();
    // "a" candidates lie counter-clockwise of their point's direction, "b" clockwise;
    // (r1a, r2b) is the counter-clockwise path, (r1b, r2a) the clockwise one
    let (r1a, r1b, r2a, r2b) = (p.1 + ap, p.1 - ap, q.1 + aq, q.1 - aq);
    match (active(r1a), active(r1b)) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => !active(r2a),
        (false, false) => {
            if active(r2a) {
                false
            } else if active(r2b) {
                true
            } else {
                // the angles between the tangent points of each pair
                let between = |a: f64, b: f64| (a - b).cos().clamp(-1.0, 1.0).acos();
                between(r1a, r2b) > between(r1b, r2a)
            }
        }
    }
}

/// Wraps the segment p -> q (wrap frame) over a cylinder of axis z.
pub fn wrap_cylinder(
    radius: f64,
    length: f64,
    quad: &Quadrant,
    p: &Vector3<f64>,
    q: &Vector3<f64>,
) -> WrapOutcome {
    let r = radius;
    let rho_p = p.xy().norm();
    let rho_q = q.xy().norm();
    if rho_p < r || rho_q < r {
        return WrapOutcome::InsideRadius;
    }
    // closest approach of the line p + t (q - p) to the axis
    let d = q - p;
    let d2 = d.xy().norm_squared();
    let (intersects, near) = if d2 > 1e-30 {
        let t = -p.xy().dot(&d.xy()) / d2;
        let near = p + t * d;
        (near.xy().norm() < r && t > 0.0 && t < 1.0, near)
    } else {
        (false, *p)
    };
    let constrained = quad.sign != 0;
    let mandatory = if !constrained {
        if !intersects {
            return WrapOutcome::NoWrap;
        }
        true
    } else {
        let a = quad.axis;
        if dsign(p[a]) == quad.sign || dsign(q[a]) == quad.sign {
            if intersects {
                true
            } else if dsign(p[a]) != dsign(q[a]) && dsign(near[a]) != quad.sign {
                false
            } else {
                return WrapOutcome::NoWrap;
            }
        } else {
            false
        }
    };
    let pp = (rho_p, p.y.atan2(p.x));
    let qq = (rho_q, q.y.atan2(q.x));
    let ccw = circle_wrap(r, pp, qq, 1.0);
    let cw = circle_wrap(r, pp, qq, -1.0);
    let use_ccw = if constrained && quad.axis < 2 {
        constrained_sense(r, pp, qq, quad)
    } else {
        ccw.2 <= cw.2
    };
    let (a1, a2, arc) = if use_ccw { ccw } else { cw };
    // unroll: the whole path is one straight line over the horizontal length h
    let tp = (rho_p * rho_p - r * r).max(0.0).sqrt();
    let tq = (rho_q * rho_q - r * r).max(0.0).sqrt();
    let h = tp + r * arc + tq;
    let dz = q.z - p.z;
    let (z1, z2) = if h > 0.0 {
        (p.z + dz * tp / h, p.z + dz * (tp + r * arc) / h)
    } else {
        (p.z, q.z)
    };
    let half = 0.5 * length;
    if (z1 < -half || z1 > half) && (z2 < -half || z2 > half) {
        return WrapOutcome::NoWrap;
    }
    let t1 = Vector3::new(r * a1.cos(), r * a1.sin(), z1);
    let t2 = Vector3::new(r * a2.cos(), r * a2.sin(), z2);
    let w = Wrapping {
        t1,
        t2,
        arc: (r * arc).hypot(z2 - z1),
    };
    if mandatory {
        WrapOutcome::Mandatory(w)
    } else {
        WrapOutcome::Wrapped(w)
    }
}

/// Wraps the segment p -> q (wrap frame) over a sphere about the origin.
pub fn wrap_sphere(
    radius: f64,
    quad: &Quadrant,
    p: &Vector3<f64>,
    q: &Vector3<f64>,
) -> WrapOutcome {
    let r = radius;
    let (np, nq) = (p.norm(), q.norm());
    if np < r || nq < r {
        return WrapOutcome::InsideRadius;
    }
    // both intersections of the line with the sphere between p and q
    let d = q - p;
    let a = d.norm_squared();
    if a < 1e-30 {
        return WrapOutcome::NoWrap;
    }
    let t = -p.dot(&d) / a;
    if !(t > 0.0 && t < 1.0) || (p + t * d).norm() >= r {
        return WrapOutcome::NoWrap;
    }
    // the plane through p, q and the centre
    let e1 = p / np;
    let mut n = p.cross(q);
    if n.norm() < 1e-5 * np * nq {
        // the line passes (nearly) through the centre: any plane through it
        let k = if e1.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        n = e1.cross(&k);
    }
    let n = n.normalize();
    let e2 = n.cross(&e1);
    let pp = (np, 0.0);
    let qq = (nq, q.dot(&e2).atan2(q.dot(&e1)));
    let ccw = circle_wrap(r, pp, qq, 1.0);
    let cw = circle_wrap(r, pp, qq, -1.0);
    let dir = |ang: f64| ang.cos() * e1 + ang.sin() * e2;
    let mut use_ccw = ccw.2 <= cw.2;
    let mut mandatory = false;
    if quad.sign != 0 {
        let ax = quad.axis;
        let on_p = dsign(p[ax]) == quad.sign;
        let on_q = dsign(q[ax]) == quad.sign;
        if on_p || on_q {
            mandatory = true;
        }
        let mut c = Vector3::zeros();
        c[ax] = quad.sign as f64;
        if !(on_p && on_q) {
            // OpenSim's choice: the first tangent point facing the centre as seen from both
            // points, then the other side if the path does not bulge towards the quadrant,
            // (t1 - p) + (t2 - q) along its axis
            let s = (-p - q).normalize();
            use_ccw = dir(ccw.0).dot(&s) > dir(cw.0).dot(&s);
            let bulge = |(a1, a2, _): (f64, f64, f64)| (r * dir(a1) - p + r * dir(a2) - q).dot(&c);
            if bulge(if use_ccw { ccw } else { cw }) < 0.0 {
                use_ccw = !use_ccw;
            }
        }
    }
    let (a1, a2, arc) = if use_ccw { ccw } else { cw };
    let w = Wrapping {
        t1: r * dir(a1),
        t2: r * dir(a2),
        arc: r * arc,
    };
    if mandatory {
        WrapOutcome::Mandatory(w)
    } else {
        WrapOutcome::Wrapped(w)
    }
}

impl WrapObject {
    /// Wraps the segment p -> q given in the wrap object's frame.
    pub fn wrap_line(&self, p: &Vector3<f64>, q: &Vector3<f64>) -> WrapOutcome {
        match self.shape {
            WrapShape::Cylinder { radius, length } => {
                wrap_cylinder(radius, length, &self.quadrant, p, q)
            }
            WrapShape::Sphere { radius } => wrap_sphere(radius, &self.quadrant, p, q),
        }
    }

    /// A point of the wrap frame in the body frame.
    pub fn to_body(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.location_in_body + self.rotation_in_body * x
    }

    /// A point of the body frame in the wrap frame.
    pub fn from_body(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.rotation_in_body.transpose() * (x - self.location_in_body)
    }
}

/// One point of a wrapped path: a point of the strand, or a tangent point (a fixed point of
/// the wrap object's body).
#[derive(Debug, Clone)]
pub struct WrappedPoint {
    /// the tangent point (a fixed point on the wrap object's body); for a strand point a
    /// placeholder: use [`WrappedPoint::path_point`]
    pub tangent: PathPoint,
    /// index of the original point in the strand, `None` for a tangent point
    pub original: Option<usize>,
    /// the muscle's wrap (index into its list) a tangent point belongs to
    pub wrap: Option<usize>,
    /// m, for the second tangent point of a wrap: the length over the surface from the first
    pub arc: f64,
}

impl WrappedPoint {
    /// The path point: `strand[original]`, or the tangent point.
    #[inline]
    pub fn path_point<'a>(&'a self, strand: &'a [PathPoint]) -> &'a PathPoint {
        match self.original {
            Some(k) => &strand[k],
            None => &self.tangent,
        }
    }
}

/// Reusable buffers of the wrapping pass (one per workspace), so that the frame loop does not
/// allocate once their capacities are reached ([`WrapScratch::for_model`] reserves them).
#[derive(Debug, Clone, Default)]
pub struct WrapScratch {
    pub path: Vec<WrappedPoint>,
    order: Vec<usize>,
    result: Vec<u8>,
}

impl WrapScratch {
    /// Capacities for the longest wrapped strand of `model`: its points plus two tangent
    /// points per wrap.
    pub fn for_model(model: &Model) -> Self {
        let mut points = 0;
        let mut wraps = 0;
        for (m, muscle) in model.muscles.iter().enumerate() {
            let nw = model.muscle_wraps.get(m).map_or(0, |w| w.len());
            if nw == 0 {
                continue;
            }
            wraps = wraps.max(nw);
            for strand in &muscle.strands {
                points = points.max(strand.len() + 2 * nw);
            }
        }
        WrapScratch {
            path: Vec::with_capacity(points),
            order: Vec::with_capacity(wraps),
            result: Vec::with_capacity(wraps),
        }
    }
}

/// m, a path point in ground at the frame's coordinates.
fn in_ground(model: &Model, ws: &Workspace, p: &PathPoint) -> Vector3<f64> {
    let x = p.location(&ws.q);
    match p.body {
        None => x,
        Some(i) => {
            ws.com_in_ground[i] + ws.rot_in_ground[i] * (x - model.bodies[i].mass_center_in_body)
        }
    }
}

/// m, a ground point in the frame of body `body` (`None`: ground).
fn to_body_frame(
    model: &Model,
    ws: &Workspace,
    body: Option<usize>,
    g: &Vector3<f64>,
) -> Vector3<f64> {
    match body {
        None => *g,
        Some(i) => {
            ws.rot_in_ground[i].transpose() * (g - ws.com_in_ground[i])
                + model.bodies[i].mass_center_in_body
        }
    }
}

/// m, the length of a wrapped path: straight segments, and the arcs between the two tangent
/// points of a wrap.
pub fn path_length(
    model: &Model,
    ws: &Workspace,
    strand: &[PathPoint],
    path: &[WrappedPoint],
) -> f64 {
    let mut l = 0.0;
    for w in path.windows(2) {
        if w[0].wrap.is_some() && w[0].wrap == w[1].wrap {
            l += w[1].arc;
        } else {
            let p0 = in_ground(model, ws, w[0].path_point(strand));
            let p1 = in_ground(model, ws, w[1].path_point(strand));
            l += (p1 - p0).norm();
        }
    }
    l
}

/// The path of one strand at the frame's positions: its active points with the tangent
/// points of the wraps inserted (OpenSim's GeometryPath wrapping pass: with two or more wraps
/// up to 8 passes, until the length changes by less than 0.5 mm).
pub fn wrapped_path(
    model: &Model,
    ws: &Workspace,
    wraps: &[PathWrap],
    strand: &[PathPoint],
) -> Vec<WrappedPoint> {
    let mut scratch = WrapScratch::default();
    wrapped_path_into(model, ws, wraps, strand, &mut scratch);
    scratch.path
}

/// [`wrapped_path`] into `scratch.path`, reusing its buffers (no allocation once their
/// capacities suffice).
pub fn wrapped_path_into(
    model: &Model,
    ws: &Workspace,
    wraps: &[PathWrap],
    strand: &[PathPoint],
    scratch: &mut WrapScratch,
) {
    let WrapScratch {
        path,
        order,
        result,
    } = scratch;
    path.clear();
    let placeholder = |k: usize| WrappedPoint {
        tangent: PathPoint::fixed(strand[k].body, Vector3::zeros()),
        original: Some(k),
        wrap: None,
        arc: 0.0,
    };
    for (k, p) in strand.iter().enumerate() {
        if p.is_active(&ws.q) {
            path.push(placeholder(k));
        }
    }
    if wraps.is_empty() || path.len() < 2 {
        return;
    }
    let n = wraps.len();
    order.clear();
    order.extend(0..n);
    let max_passes = if n < 2 { 1 } else { 8 };
    let mut last_length = f64::INFINITY;
    result.clear();
    result.resize(n, 0u8); // 0 no wrap, 1 inside radius, 2 wrapped, 3 mandatory
    for pass in 0..max_passes {
        for i in 0..n {
            let wi = order[i];
            result[i] = 0;
            path.retain(|x| x.wrap != Some(wi));
            let pw = &wraps[wi];
            let obj = &model.wrap_objects[pw.object];
            if !obj.active {
                continue;
            }
            let last = strand.len() - 1;
            let s = pw.start.unwrap_or(0).min(last);
            let e = pw.end.unwrap_or(last).min(last);
            let Some(smp) = (s..=e).find(|&k| strand[k].is_active(&ws.q)) else {
                continue;
            };
            let Some(emp) = (s..=e).rev().find(|&k| strand[k].is_active(&ws.q)) else {
                continue;
            };
            let start = path.iter().position(|x| x.original == Some(smp));
            let end = path.iter().position(|x| x.original == Some(emp));
            let (Some(start), Some(end)) = (start, end) else {
                continue;
            };
            let mut best: Option<(usize, Wrapping)> = None;
            let mut min_change = f64::INFINITY;
            for a in start..end {
                let b = a + 1;
                if path[a].wrap.is_some() && path[a].wrap == path[b].wrap {
                    continue;
                }
                let pa = in_ground(model, ws, path[a].path_point(strand));
                let pb = in_ground(model, ws, path[b].path_point(strand));
                let wa = obj.from_body(&to_body_frame(model, ws, obj.body, &pa));
                let wb = obj.from_body(&to_body_frame(model, ws, obj.body, &pb));
                let outcome = obj.wrap_line(&wa, &wb);
                match outcome {
                    WrapOutcome::Mandatory(w) => {
                        result[i] = 3;
                        best = Some((a, w));
                        break;
                    }
                    WrapOutcome::Wrapped(w) => {
                        result[i] = 2;
                        let change = w.length(&wa, &wb) - (wb - wa).norm();
                        if change < min_change {
                            min_change = change;
                            best = Some((a, w));
                        }
                    }
                    WrapOutcome::InsideRadius => result[i] = 1,
                    WrapOutcome::NoWrap => result[i] = 0,
                }
            }
            if let Some((a, w)) = best {
                let fixed = |x: &Vector3<f64>| PathPoint::fixed(obj.body, obj.to_body(x));
                path.insert(
                    a + 1,
                    WrappedPoint {
                        tangent: fixed(&w.t1),
                        original: None,
                        wrap: Some(wi),
                        arc: 0.0,
                    },
                );
                path.insert(
                    a + 2,
                    WrappedPoint {
                        tangent: fixed(&w.t2),
                        original: None,
                        wrap: Some(wi),
                        arc: w.arc,
                    },
                );
            }
        }
        let length = path_length(model, ws, strand, path);
        if (length - last_length).abs() < 0.0005 {
            break;
        }
        last_length = length;
        if pass == 0 && n > 1 && result[0] == 0 && result[1] == 1 {
            order.swap(0, 1);
            path.retain(|x| x.wrap != Some(0));
        }
    }
}

/// Validates the builder's wrap objects and muscle wraps (`body_of`: a body name's index,
/// `Some(None)` for ground).
pub(crate) fn build(
    builder: &crate::model::ModelBuilder,
    body_of: &dyn Fn(&str) -> Option<Option<usize>>,
    muscles: &[crate::muscle::Muscle],
) -> Result<(Vec<WrapObject>, Vec<Vec<PathWrap>>), crate::model::ModelError> {
    use crate::model::ModelError;
    let mut objects: Vec<WrapObject> = Vec::with_capacity(builder.wrap_objects.len());
    for o in &builder.wrap_objects {
        let bad =
            |problem: String| ModelError::Other(format!("wrap object '{}': {problem}", o.name));
        if objects.iter().any(|x| x.name == o.name) {
            return Err(ModelError::Duplicate {
                what: "wrap object",
                name: o.name.clone(),
            });
        }
        let body = body_of(&o.body).ok_or_else(|| {
            bad(format!(
                "is on '{}', which is neither ground nor a body of the model",
                o.body
            ))
        })?;
        if !o
            .location
            .iter()
            .chain(o.xyz_body_rotation.iter())
            .all(|x| x.is_finite())
        {
            return Err(bad("location and rotation must be finite".into()));
        }
        let (radius, length) = match o.shape {
            WrapShape::Cylinder { radius, length } => (radius, length),
            WrapShape::Sphere { radius } => (radius, 0.0),
        };
        if !(radius.is_finite() && radius > 0.0) {
            return Err(bad(format!("radius {radius} m must be positive")));
        }
        if length.is_nan() || length < 0.0 {
            return Err(bad(format!("length {length} m must not be negative")));
        }
        if o.quadrant.axis > 2 || o.quadrant.sign.abs() > 1 {
            return Err(bad("quadrant must be all, +x, -x, +y, -y, +z or -z".into()));
        }
        objects.push(WrapObject {
            name: o.name.clone(),
            body,
            location_in_body: Vector3::from(o.location),
            rotation_in_body: crate::model::xyz_body_fixed(Vector3::from(o.xyz_body_rotation)),
            shape: o.shape,
            quadrant: o.quadrant,
            active: o.active,
        });
    }
    let mut per_muscle = vec![Vec::new(); muscles.len()];
    for w in &builder.path_wraps {
        let m = muscles
            .iter()
            .position(|m| m.name == w.muscle)
            .ok_or_else(|| {
                ModelError::Other(format!(
                    "wrap over '{}': muscle '{}' is not a muscle of the model",
                    w.wrap_object, w.muscle
                ))
            })?;
        let object = objects
            .iter()
            .position(|o| o.name == w.wrap_object)
            .ok_or_else(|| ModelError::BadMuscle {
                muscle: w.muscle.clone(),
                problem: format!(
                    "wraps over '{}', which is not a wrap object of the model",
                    w.wrap_object
                ),
            })?;
        if let (Some(s), Some(e)) = (w.start, w.end) {
            if s > e {
                return Err(ModelError::BadMuscle {
                    muscle: w.muscle.clone(),
                    problem: format!(
                        "the range of its wrap over '{}' runs from point {} back to point {}",
                        w.wrap_object,
                        s + 1,
                        e + 1
                    ),
                });
            }
        }
        per_muscle[m].push(PathWrap {
            object,
            start: w.start,
            end: w.end,
        });
    }
    Ok((objects, per_muscle))
}
