//! The typed tree of an `.osim` model into the engine's [`ModelBuilder`], with a
//! [`ConversionReport`] of what could not be converted.
//!
//! OpenSim's semantics, followed exactly:
//!
//! - Joint frames: the parent and child frames (OpenSim 4 `PhysicalOffsetFrame`s, or
//!   `location_in_parent`/`orientation_in_parent` and `location`/`orientation` before 4.0),
//!   orientations as body-fixed X-Y-Z angles, become the engine's `frame_in_parent` and
//!   `frame_in_child`.
//! - Every joint becomes the engine's general joint (`JointKindSpec::General`), the transform of
//!   OpenSim's CustomJoint (Simbody's `MobilizedBody::FunctionBased`): R = R(a1, f1) R(a2, f2)
//!   R(a3, f3), each axis in the frame rotated by the ones before; translations along axes of
//!   the parent's joint frame. PinJoint: rotation about z; SliderJoint: translation along x;
//!   UniversalJoint: x then y; BallJoint and GimbalJoint: body-fixed X-Y-Z; FreeJoint: X-Y-Z
//!   then translations x, y, z; PlanarJoint: rotation z, translations x, y. MultiplierFunctions
//!   are folded into the function they scale; PolynomialFunction coefficients (highest power
//!   first in OpenSim) are reversed.
//! - Coordinates: kind from OpenSim's motion type ([`crate::tree::Joint::motion_types`]);
//!   a coupled coordinate is marked translational, so that its column is never converted from
//!   degrees (as OpenSim does), and the report notes it. Every unlocked coordinate is balanced
//!   by muscles and reserves (OpenSim's Static Optimization), a locked one by the joint, held
//!   at its default value.
//! - A massless body welded to its parent (e.g. arm26's `base`) is merged into the parent;
//!   the frames and path points on it move with it. The report notes it.
//! - `CoordinateActuator`s become reserve actuators, `PointActuator`s and `TorqueActuator`s
//!   the engine's point and torque reserves. Muscles (optional) become straight lines
//!   through their path points with f_max = max_isometric_force: a ConditionalPathPoint is on
//!   the path while its coordinate lies in its range, a MovingPathPoint's x, y, z locations are
//!   its functions of its coordinates (its frame must not be rotated in its body).

use crate::tree::{self, Function as OFn, JointKind, MotionType, OsimModel, PathPoint, Transform};
use crate::OsimError;
use myoforce::model::Function;
use myoforce::model::{
    AxisSpec, BalancedBy, BodySpec, CoordinateKind, CoordinateSpec, Frame, JointKindSpec,
    JointSpec, ModelBuilder,
};
use myoforce::model::{ConditionSpec, MovingSpec, MuscleSpec, PathPointSpec, ReserveSpec};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use std::fmt;

/// What to convert besides the skeleton.
#[derive(Debug, Clone)]
pub struct ConversionOptions {
    /// muscles as straight lines through their (fixed, conditional, moving) path points
    pub muscles: bool,
    /// the model's CoordinateActuators as reserve actuators
    pub coordinate_actuators: bool,
}

impl Default for ConversionOptions {
    fn default() -> Self {
        ConversionOptions {
            muscles: true,
            coordinate_actuators: true,
        }
    }
}

/// A component that was not converted, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Unconverted {
    /// type and name, e.g. `CoordinateCouplerConstraint 'patellofemoral_knee_angle_r_con'`
    pub component: String,
    pub reason: String,
}

impl fmt::Display for Unconverted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.component, self.reason)
    }
}

/// Every component the conversion could not carry over, and what it did with a caveat.
#[derive(Debug, Clone, Default)]
pub struct ConversionReport {
    /// the model file
    pub source: String,
    /// components left out, each with its reason
    pub unconverted: Vec<Unconverted>,
    /// components converted with a caveat (merged bodies, coupled coordinates, ...)
    pub notes: Vec<String>,
}

impl ConversionReport {
    pub(crate) fn skip(&mut self, component: impl Into<String>, reason: impl Into<String>) {
        self.unconverted.push(Unconverted {
            component: component.into(),
            reason: reason.into(),
        });
    }
}

impl fmt::Display for ConversionReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{}: {} component(s) not converted",
            self.source,
            self.unconverted.len()
        )?;
        for u in &self.unconverted {
            writeln!(f, "  not converted: {u}")?;
        }
        for n in &self.notes {
            writeln!(f, "  note: {n}")?;
        }
        Ok(())
    }
}

/// An OpenSim function (with a scale folded in) as an engine function; `Err` says why not.
pub fn engine_function(f: &OFn, scale: f64) -> Result<Function, String> {
    let scaled = |y: &[f64]| y.iter().map(|v| v * scale).collect::<Vec<f64>>();
    Ok(match f {
        OFn::Constant(c) => Function::Constant(c * scale),
        OFn::Linear { slope, intercept } => Function::Linear {
            slope: slope * scale,
            intercept: intercept * scale,
        },
        OFn::SimmSpline { x, y } => {
            Function::simm_spline(x, &scaled(y)).map_err(|e| format!("SimmSpline: {e}"))?
        }
        OFn::NaturalCubicSpline { x, y } => Function::natural_cubic_spline(x, &scaled(y))
            .map_err(|e| format!("NaturalCubicSpline: {e}"))?,
        OFn::Polynomial(c) => Function::Polynomial(c.iter().rev().map(|v| v * scale).collect()),
        OFn::Multiplier { scale: s, function } => engine_function(function, scale * s)?,
        OFn::PiecewiseLinear { x, y } if x.len() == 2 && x[1] > x[0] => {
            let slope = (y[1] - y[0]) / (x[1] - x[0]);
            Function::Linear {
                slope: slope * scale,
                intercept: (y[0] - slope * x[0]) * scale,
            }
        }
        OFn::PiecewiseLinear { x, .. } => {
            return Err(format!(
                "a PiecewiseLinearFunction of {} points has no engine counterpart (the engine has constant, linear, spline and polynomial functions)",
                x.len()
            ))
        }
        OFn::Other(tag) => {
            return Err(format!(
                "function type '{tag}' is not supported (Constant, LinearFunction, SimmSpline, NaturalCubicSpline, PolynomialFunction, MultiplierFunction)"
            ))
        }
    })
}

/// A PointActuator or TorqueActuator of the model as the engine's, on the bodies that carry
/// its bodies after merges: a point and a direction given in a merged body's frame are moved
/// into the frame of the body it is merged into, as a torque axis given in body A's frame.
/// `Err` says why it is left out.
fn body_actuator(
    a: &tree::BodyActuator,
    options: &ConversionOptions,
    bodies: &[tree::Body],
    on_body: &dyn Fn(&str, &Transform) -> (String, Transform),
) -> Result<myoforce::model::BodyActuatorSpec, String> {
    use myoforce::model::BodyActuatorKindSpec as K;
    if !options.coordinate_actuators {
        return Err("actuators not requested".into());
    }
    if a.disabled {
        return Err("disabled".into());
    }
    let known = |b: &str| b == "ground" || bodies.iter().any(|x| x.name == b);
    let rotate = |x: &Transform, v: &[f64; 3]| -> [f64; 3] {
        std::array::from_fn(|i| (0..3).map(|k| x.rotation[i][k] * v[k]).sum())
    };
    let kind = match &a.spec.kind {
        K::Point {
            body,
            point,
            point_is_global,
            direction,
            force_is_global,
        } => {
            if !known(body) {
                return Err(format!("its body '{body}' is not a body of the model"));
            }
            let (nb, x) = on_body(body, &Transform::identity());
            K::Point {
                body: nb,
                point: if *point_is_global {
                    *point
                } else {
                    x.apply(*point)
                },
                point_is_global: *point_is_global,
                direction: if *force_is_global {
                    *direction
                } else {
                    rotate(&x, direction)
                },
                force_is_global: *force_is_global,
            }
        }
        K::Torque {
            body_a,
            body_b,
            axis,
            torque_is_global,
        } => {
            for b in [body_a, body_b] {
                if !known(b) {
                    return Err(format!("its body '{b}' is not a body of the model"));
                }
            }
            let (na, xa) = on_body(body_a, &Transform::identity());
            let (nb, _) = on_body(body_b, &Transform::identity());
            K::Torque {
                body_a: na,
                body_b: nb,
                axis: if *torque_is_global {
                    *axis
                } else {
                    rotate(&xa, axis)
                },
                torque_is_global: *torque_is_global,
            }
        }
    };
    Ok(myoforce::model::BodyActuatorSpec {
        kind,
        ..a.spec.clone()
    })
}

/// The constant value of a function, if it is one.
fn constant_value(f: &OFn) -> Option<f64> {
    match f {
        OFn::Constant(c) => Some(*c),
        OFn::Multiplier { scale, function } => constant_value(function).map(|c| c * scale),
        OFn::Linear { slope, intercept } if *slope == 0.0 => Some(*intercept),
        OFn::Polynomial(c) if c.len() <= 1 => Some(c.first().copied().unwrap_or(0.0)),
        _ => None,
    }
}

/// A pure translation.
fn at(location: [f64; 3]) -> Transform {
    Transform {
        translation: location,
        ..Transform::identity()
    }
}

/// A MovingPathPoint as an engine path point on the (merged) body: the location in the body
/// is R (x(q_a), y(q_b), z(q_c)) + t with the frame's transform (R, t) in the body; the engine
/// adds each component's function to one axis, so R must be the identity. A component without
/// a function keeps `location`'s value; one without a coordinate is constant (its value at 0).
fn moving_point(
    body: &str,
    frame: &Transform,
    location: &[f64; 3],
    components: &[Option<(String, OFn)>; 3],
    coordinate_names: &[&str],
    on_body: &dyn Fn(&str, &Transform) -> (String, Transform),
) -> Result<PathPointSpec, String> {
    let (nb, x) = on_body(body, frame);
    let identity = Transform::identity().rotation;
    let rotated = x
        .rotation
        .iter()
        .flatten()
        .zip(identity.iter().flatten())
        .any(|(a, b)| (a - b).abs() > 1e-12);
    if rotated {
        return Err(
            "its frame is rotated in its body (the engine moves each location component along one body axis)"
                .into(),
        );
    }
    let mut pt = PathPointSpec::fixed(&nb, x.translation);
    for (k, c) in components.iter().enumerate() {
        let axis = ["x", "y", "z"][k];
        match c {
            None => pt.location[k] += location[k],
            Some((coordinate, f)) => {
                let function = engine_function(f, 1.0)
                    .map_err(|e| format!("its {axis}_location function: {e}"))?;
                if let Some(v) = constant_value(f) {
                    pt.location[k] += v;
                } else if coordinate.is_empty() {
                    pt.location[k] += function.value(0.0);
                } else if !coordinate_names.contains(&coordinate.as_str()) {
                    return Err(format!(
                        "its {axis} coordinate '{coordinate}' is not in the model"
                    ));
                } else {
                    pt.moving[k] = Some(MovingSpec {
                        coordinate: coordinate.clone(),
                        function,
                    });
                }
            }
        }
    }
    Ok(pt)
}

fn frame_of(t: &Transform) -> Frame {
    let r = t.rotation;
    Frame {
        location_in_body: Vector3::from(t.translation),
        rotation_in_body: Matrix3::new(
            r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
        ),
    }
}

fn unit(i: usize) -> [f64; 3] {
    let mut a = [0.0; 3];
    a[i] = 1.0;
    a
}

fn identity_axis(axis: [f64; 3], coordinate: &str) -> AxisSpec {
    AxisSpec {
        axis,
        coordinate: Some(coordinate.to_string()),
        function: Function::Linear {
            slope: 1.0,
            intercept: 0.0,
        },
    }
}

/// The principal moments of an inertia [xx, yy, zz, xy, xz, yz], ascending, where they violate
/// the triangle inequality (e0 + e1 < e2: no rigid body has them); `None` when they satisfy it
/// (or the inertia is not positive definite, which the engine's own error reports).
fn triangle_violation(i: &[f64; 6]) -> Option<[f64; 3]> {
    let [xx, yy, zz, xy, xz, yz] = *i;
    let m = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
    if !m.iter().all(|v| v.is_finite()) {
        return None;
    }
    let mut e: Vec<f64> = m.symmetric_eigenvalues().iter().copied().collect();
    e.sort_by(f64::total_cmp);
    (e[0] > 0.0 && e[2] - e[0] - e[1] > 1e-9 * e[2]).then(|| [e[0], e[1], e[2]])
}

/// Converts a model. Fails only where a component the skeleton needs cannot be expressed (a
/// joint type, a function of a joint axis, a massless body that moves); everything else that
/// is left out is listed in the report.
pub fn convert(
    model: &OsimModel,
    options: &ConversionOptions,
) -> Result<(ModelBuilder, ConversionReport), OsimError> {
    let source = model.source.display().to_string();
    let mut report = ConversionReport {
        source: source.clone(),
        ..Default::default()
    };
    let name = if model.name.is_empty() {
        model
            .source
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "osim".into())
    } else {
        model.name.clone()
    };
    let mut b = ModelBuilder::new(&name);
    b.gravity = model.gravity;
    b.notes = format!(
        "converted from {} (OpenSimDocument Version {})",
        source, model.version
    );

    // Massless bodies welded to their parent are merged into it: body -> (new body, X_new_old).
    let merged = merge_massless(model, &mut report)?;
    // A frame or point on a (possibly merged) body: the body that carries it and the transform.
    let on_body = |body: &str, t: &Transform| -> (String, Transform) {
        match merged.get(body) {
            Some((nb, x)) => (nb.clone(), x.then_inner(t)),
            None => (body.to_string(), *t),
        }
    };

    add_bodies(model, &merged, &mut b, &mut report);
    // Wrap objects (crate::wrap): cylinders and spheres.
    let converted_wraps = crate::wrap::convert_wrap_objects(model, &on_body, &mut b, &mut report);

    // Joints.
    add_joints(model, &merged, &on_body, &mut b, &mut report)?;

    // Constraints.
    // Markers, on the bodies they are merged into.
    for m in &model.markers {
        let (body, t) = on_body(&m.body, &at(m.location));
        b.markers.push(myoforce::model::MarkerSpec {
            name: m.name.clone(),
            body,
            location: t.translation,
            fixed: m.fixed,
        });
    }
    add_constraints(model, &mut b, &mut report);

    // Forces.
    add_actuators(model, options, &on_body, &mut b, &mut report);
    add_muscles(
        model,
        options,
        &on_body,
        &converted_wraps,
        &mut b,
        &mut report,
    )?;
    // Everything else, grouped by set and type.
    report_others(model, &mut report);
    Ok((b, report))
}

/// A component of `model` that cannot be converted.
fn unsupported(model: &OsimModel, component: impl Into<String>, problem: String) -> OsimError {
    OsimError::Unsupported {
        path: model.source.clone(),
        component: component.into(),
        problem,
    }
}

/// Massless bodies welded to their parent, merged into it: body -> (new body, X_new_old).
fn merge_massless(
    model: &OsimModel,
    report: &mut ConversionReport,
) -> Result<HashMap<String, (String, Transform)>, OsimError> {
    let mut merged: HashMap<String, (String, Transform)> = HashMap::new();
    loop {
        let mut changed = false;
        for body in &model.bodies {
            if merged.contains_key(&body.name) || body.mass > 0.0 {
                continue;
            }
            let Some(j) = model.joints.iter().find(|j| j.child.body == body.name) else {
                continue;
            };
            let welded = matches!(j.kind, JointKind::Weld)
                || (matches!(j.kind, JointKind::Custom { .. }) && j.coordinates.is_empty());
            if !welded {
                return Err(unsupported(
                    model,
                    format!("Body '{}'", body.name),
                    format!(
                        "has no mass but moves by joint '{}' ({}); the engine needs a positive mass and inertia for every moving body: give it a mass, or weld it",
                        j.name, j.type_name
                    ),
                ));
            }
            // X_parent_body = T_parent_P * inv(T_body_C), then through earlier merges.
            let (pbody, pt) = match merged.get(&j.parent.body) {
                Some((nb, x)) => (nb.clone(), x.then_inner(&j.parent.transform)),
                None => (j.parent.body.clone(), j.parent.transform),
            };
            let x = pt.then_inner(&j.child.transform.inverse());
            report.notes.push(format!(
                "body '{}' has no mass and is welded to '{}' by joint '{}': merged into '{}' (its frames and path points move with it)",
                body.name, j.parent.body, j.name, pbody
            ));
            merged.insert(body.name.clone(), (pbody, x));
            changed = true;
        }
        if !changed {
            break;
        }
    }
    Ok(merged)
}

/// The bodies that are not merged into others, with physical inertias.
fn add_bodies(
    model: &OsimModel,
    merged: &HashMap<String, (String, Transform)>,
    b: &mut ModelBuilder,
    report: &mut ConversionReport,
) {
    for body in &model.bodies {
        if merged.contains_key(&body.name) {
            continue;
        }
        if let Some(e) = triangle_violation(&body.inertia) {
            report.notes.push(format!(
                "body '{}': principal moments {:.5e} {:.5e} {:.5e} kg m^2 violate the triangle inequality (no rigid body has them); used as given, as OpenSim does (the equations stay well posed with a positive definite inertia)",
                body.name, e[0], e[1], e[2]
            ));
        }
        let inertia = body.inertia;
        b.body(BodySpec {
            name: body.name.clone(),
            mass: body.mass,
            mass_center: body.mass_center,
            inertia,
        });
    }
}

/// The joints of the bodies that are not merged, with their coordinates and axes.
fn add_joints(
    model: &OsimModel,
    merged: &HashMap<String, (String, Transform)>,
    on_body: &dyn Fn(&str, &Transform) -> (String, Transform),
    b: &mut ModelBuilder,
    report: &mut ConversionReport,
) -> Result<(), OsimError> {
    for j in &model.joints {
        if merged.contains_key(&j.child.body) {
            continue;
        }
        let component = format!("{} '{}'", j.type_name, j.name);
        if j.reverse {
            return Err(unsupported(
                model,
                component,
                "is reversed (<reverse>true</reverse>); write it with parent and child swapped"
                    .into(),
            ));
        }
        if let Some(f) = j.legacy_scale_factors {
            if f != [1.0; 3] {
                report.skip(
                    format!("scale_factors {f:?} of {component}"),
                    "an OpenSim 1.9 joint property (OpenSim 4 refuses such files): not applied to the joint's functions",
                );
            }
        }
        let motion = j.motion_types();
        let coordinates: Vec<CoordinateSpec> = j
            .coordinates
            .iter()
            .zip(&motion)
            .map(|(c, mt)| coordinate_spec(j, c, mt, report))
            .collect();
        let names: Vec<&str> = j.coordinates.iter().map(|c| c.name.as_str()).collect();
        let need = |n: usize| -> Result<(), OsimError> {
            if names.len() != n {
                return Err(unsupported(
                    model,
                    component.clone(),
                    format!(
                        "a {} has {n} coordinate(s), the file gives {}; give its coordinates",
                        j.type_name,
                        names.len()
                    ),
                ));
            }
            Ok(())
        };
        let (rotations, translations): (Vec<AxisSpec>, Vec<AxisSpec>) = match &j.kind {
            JointKind::Weld => {
                need(0)?;
                (vec![], vec![])
            }
            JointKind::Pin => {
                need(1)?;
                (vec![identity_axis(unit(2), names[0])], vec![])
            }
            JointKind::Slider => {
                need(1)?;
                (vec![], vec![identity_axis(unit(0), names[0])])
            }
            JointKind::Universal => {
                need(2)?;
                (
                    vec![
                        identity_axis(unit(0), names[0]),
                        identity_axis(unit(1), names[1]),
                    ],
                    vec![],
                )
            }
            JointKind::Ball | JointKind::Gimbal => {
                need(3)?;
                if matches!(j.kind, JointKind::Ball) {
                    report.notes.push(format!(
                        "BallJoint '{}': its coordinates are body-fixed X-Y-Z angles as in OpenSim; OpenSim's speeds of a BallJoint are the angular velocity in the parent joint frame, so its CoordinateActuators apply torques about that frame's axes, and its tools fill those speeds with the angle rates dq/dt (not the motion's angular velocity); myoforce applies the reserves as OpenSim does (torques about the parent frame's axes), and balances the motion's true angular velocity and acceleration unless --ball-speeds euler-rates asks for OpenSim's",
                        j.name
                    ));
                }
                (
                    (0..3).map(|i| identity_axis(unit(i), names[i])).collect(),
                    vec![],
                )
            }
            JointKind::Free => {
                need(6)?;
                report.notes.push(format!(
                    "FreeJoint '{}': rotations as body-fixed X-Y-Z angles as in OpenSim; OpenSim's rotation speeds of a FreeJoint are the angular velocity in the parent joint frame, so its CoordinateActuators apply torques about that frame's axes, and its tools fill those speeds with the angle rates dq/dt (not the motion's angular velocity); myoforce applies the reserves as OpenSim does, and balances the motion's true angular velocity and acceleration unless --ball-speeds euler-rates asks for OpenSim's",
                    j.name
                ));
                (
                    (0..3).map(|i| identity_axis(unit(i), names[i])).collect(),
                    (0..3).map(|i| identity_axis(unit(i), names[3 + i])).collect(),
                )
            }
            JointKind::Planar => {
                need(3)?;
                (
                    vec![identity_axis(unit(2), names[0])],
                    vec![
                        identity_axis(unit(0), names[1]),
                        identity_axis(unit(1), names[2]),
                    ],
                )
            }
            JointKind::Custom {
                rotations,
                translations,
            } => {
                (
                    custom_axes(model, &component, rotations)?,
                    custom_axes(model, &component, translations)?,
                )
            }
            JointKind::Other(t) => {
                return Err(unsupported(
                    model,
                    component,
                    format!("joint type '{t}' is not supported (WeldJoint, PinJoint, SliderJoint, UniversalJoint, BallJoint, GimbalJoint, FreeJoint, PlanarJoint, CustomJoint)"),
                ))
            }
        };
        let (parent_body, parent_t) = on_body(&j.parent.body, &j.parent.transform);
        b.joint(JointSpec {
            name: j.name.clone(),
            parent: parent_body,
            child: j.child.body.clone(),
            frame_in_parent: frame_of(&parent_t),
            frame_in_child: frame_of(&j.child.transform),
            kind: JointKindSpec::General {
                rotations,
                translations,
            },
            coordinates,
        });
    }
    Ok(())
}

/// A joint's coordinate: its kind from the joint's motion type, locked ones balanced by the
/// joint.
fn coordinate_spec(
    j: &tree::Joint,
    c: &tree::Coordinate,
    mt: &MotionType,
    report: &mut ConversionReport,
) -> CoordinateSpec {
    let kind = match mt {
        MotionType::Rotational => CoordinateKind::Rotational,
        MotionType::Translational => CoordinateKind::Translational,
        MotionType::Coupled => {
            report.notes.push(format!(
                "coordinate '{}' of joint '{}' is coupled (OpenSim's motion type): its motion column is used as written, never converted from degrees, as OpenSim does",
                c.name, j.name
            ));
            CoordinateKind::Translational
        }
    };
    if let Some(d) = &c.declared_motion_type {
        let computed = match mt {
            MotionType::Rotational => "rotational",
            MotionType::Translational => "translational",
            MotionType::Coupled => "coupled",
        };
        if !d.eq_ignore_ascii_case(computed) {
            report.notes.push(format!(
                "coordinate '{}' says motion_type {d} but its joint makes it {computed} (OpenSim 4 decides by the joint, as here)",
                c.name
            ));
        }
    }
    CoordinateSpec {
        name: c.name.clone(),
        kind: Some(kind),
        balanced_by: if c.locked {
            BalancedBy::Joint
        } else {
            BalancedBy::Muscles
        },
        locked_value: c.locked.then_some(c.default_value),
    }
}

/// The rotation or translation axes of a CustomJoint's SpatialTransform.
fn custom_axes(
    model: &OsimModel,
    component: &str,
    axes: &[tree::TransformAxis],
) -> Result<Vec<AxisSpec>, OsimError> {
    let mut out = Vec::new();
    for a in axes {
        let bad =
            |p: String| unsupported(model, format!("{component}, TransformAxis '{}'", a.name), p);
        if a.coordinates.len() > 1 {
            return Err(bad(format!(
                    "is a function of {} coordinates ({}); the engine's joint axes take one coordinate each",
                    a.coordinates.len(),
                    a.coordinates.join(", ")
                )));
        }
        let coordinate = a.coordinates.first().cloned();
        let (function, coordinate) = match (&a.function, coordinate) {
            (None, None) => continue, // nothing moves along this axis
            (None, Some(c)) => (
                Function::Linear {
                    slope: 1.0,
                    intercept: 0.0,
                },
                Some(c),
            ),
            (Some(f), c) => {
                if let Some(v) = constant_value(f) {
                    if v == 0.0 {
                        continue; // the identity
                    }
                    (Function::Constant(v), None)
                } else {
                    if c.is_none() {
                        return Err(bad(
                            "has a non-constant function but no coordinate; name its coordinate"
                                .into(),
                        ));
                    }
                    (engine_function(f, 1.0).map_err(bad)?, c)
                }
            }
        };
        if a.axis.iter().all(|v| *v == 0.0) {
            return Err(bad("has no axis direction; give a non-zero <axis>".into()));
        }
        out.push(AxisSpec {
            axis: a.axis,
            coordinate,
            function,
        });
    }
    Ok(out)
}

/// Coordinate couplers; other constraints are reported.
fn add_constraints(model: &OsimModel, b: &mut ModelBuilder, report: &mut ConversionReport) {
    for c in &model.constraints {
        let component = format!("{} '{}'", c.type_name, c.name);
        let state = if c.enabled {
            ""
        } else {
            " (disabled in the file)"
        };
        match &c.coupler {
            Some(k) if c.enabled => {
                if let Err(why) = crate::coupler::convert_coupler(&c.name, k, b) {
                    report.skip(component, why);
                }
            }
            Some(k) => report.skip(
                component,
                format!(
                    "couples '{}' to {}{state}: '{}' is driven by the motion like any other coordinate",
                    k.dependent,
                    k.independent.join(", "),
                    k.dependent
                ),
            ),
            None => report.skip(
                component,
                format!("kinematic constraints are not modelled{state}"),
            ),
        }
    }
}

/// Coordinate, point and torque actuators: reserves.
fn add_actuators(
    model: &OsimModel,
    options: &ConversionOptions,
    on_body: &dyn Fn(&str, &Transform) -> (String, Transform),
    b: &mut ModelBuilder,
    report: &mut ConversionReport,
) {
    let coordinate_names: Vec<&str> = model.coordinates().map(|(_, c)| c.name.as_str()).collect();
    for a in &model.coordinate_actuators {
        let component = format!("CoordinateActuator '{}'", a.name);
        if !options.coordinate_actuators {
            report.skip(component, "coordinate actuators not requested");
        } else if !coordinate_names.contains(&a.coordinate.as_str()) {
            report.skip(
                component,
                format!("its coordinate '{}' is not in the model", a.coordinate),
            );
        } else {
            b.reserve(ReserveSpec {
                name: a.name.clone(),
                coordinate: a.coordinate.clone(),
                optimal_force: a.optimal_force,
                min_control: a.min_control,
                max_control: a.max_control,
            });
        }
    }
    for a in &model.body_actuators {
        let component = format!("{} '{}'", a.type_name, a.spec.name);
        match body_actuator(a, options, &model.bodies, on_body) {
            Ok(spec) => {
                b.body_actuator(spec);
            }
            Err(reason) => report.skip(component, reason),
        }
    }
}

/// A body's name and a transform on it, as the converted model has them (`on_body`'s type).
type OnBody<'a> = &'a dyn Fn(&str, &Transform) -> (String, Transform);

/// The muscles: paths through their points, with their wraps.
fn add_muscles(
    model: &OsimModel,
    options: &ConversionOptions,
    on_body: OnBody,
    converted_wraps: &[String],
    b: &mut ModelBuilder,
    report: &mut ConversionReport,
) -> Result<(), OsimError> {
    let coordinate_names: Vec<&str> = model.coordinates().map(|(_, c)| c.name.as_str()).collect();
    for m in &model.muscles {
        let component = format!("{} '{}'", m.type_name, m.name);
        if !options.muscles {
            report.skip(component, "muscles not requested");
            continue;
        }
        let (points, original) = muscle_path(m, &coordinate_names, on_body, report);
        if points.len() < 2 {
            report.skip(
                component,
                format!(
                    "has {} convertible path point(s); a line of action needs two",
                    points.len()
                ),
            );
            continue;
        }
        if !(m.max_isometric_force.is_finite() && m.max_isometric_force > 0.0) {
            report.skip(
                component,
                format!(
                    "max_isometric_force {} N is not positive",
                    m.max_isometric_force
                ),
            );
            continue;
        }
        if let Some(spec) = &m.physiology {
            if let Err(e) = myoforce::physiology::Physiology::new(spec.clone()) {
                return Err(OsimError::Element {
                    path: model.source.clone(),
                    line: m.line,
                    element: format!("<{} name=\"{}\">", m.type_name, m.name),
                    problem: format!("{e} (OpenSim refuses this muscle too); fix the property"),
                });
            }
        }
        crate::wrap::convert_path_wraps(m, &original, converted_wraps, b, report);
        b.muscle(MuscleSpec {
            name: m.name.clone(),
            strands: vec![points],
            pcsa: None,
            max_force: Some(m.max_isometric_force),
            // OpenSim's Static Optimization bounds the activation below by the muscle's
            // minimum activation (force = activation x max_isometric_force)
            min_force: m.min_activation.clamp(0.0, 1.0) * m.max_isometric_force,
            physiology: m.physiology.clone(),
        });
    }
    if options.muscles && !model.muscles.is_empty() {
        note_muscles(model, report);
    }
    Ok(())
}

/// A muscle's path points as converted (a point that cannot be converted is left out and
/// reported; a point equal to the one before it is dropped) with the .osim index of every
/// converted point (for the wraps' ranges).
fn muscle_path(
    m: &tree::Muscle,
    coordinate_names: &[&str],
    on_body: OnBody,
    report: &mut ConversionReport,
) -> (Vec<PathPointSpec>, Vec<usize>) {
    let mut points: Vec<PathPointSpec> = Vec::new();
    let mut original: Vec<usize> = Vec::new();
    for (k, p) in m.path.iter().enumerate() {
        original.resize(points.len(), k.saturating_sub(1));
        match path_point(p, coordinate_names, on_body) {
            Ok(pt) => points.push(pt),
            Err((component, why)) => report.skip(
                format!("{component} of muscle '{}'", m.name),
                format!("{why}: left out of the path"),
            ),
        }
    }
    original.resize(points.len(), m.path.len().saturating_sub(1));
    let mut k = 1;
    while k < points.len() {
        if points[k] == points[k - 1] {
            points.remove(k);
            original.remove(k);
        } else {
            k += 1;
        }
    }
    (points, original)
}

/// One .osim path point on the converted model's bodies, or the point's component ("MovingPathPoint
/// 'NAME'") and why it cannot be converted.
fn path_point(
    p: &PathPoint,
    coordinate_names: &[&str],
    on_body: OnBody,
) -> Result<PathPointSpec, (String, String)> {
    match p {
        PathPoint::Fixed { body, location, .. } => {
            let (nb, x) = on_body(body, &at(*location));
            Ok(PathPointSpec::fixed(&nb, x.translation))
        }
        PathPoint::Conditional {
            name,
            body,
            location,
            coordinate,
            range,
        } => {
            if !coordinate_names.contains(&coordinate.as_str()) {
                return Err((
                    format!("ConditionalPathPoint '{name}'"),
                    format!("its coordinate '{coordinate}' is not in the model"),
                ));
            }
            let (nb, x) = on_body(body, &at(*location));
            let mut pt = PathPointSpec::fixed(&nb, x.translation);
            pt.condition = Some(ConditionSpec {
                coordinate: coordinate.clone(),
                min: range[0],
                max: range[1],
            });
            Ok(pt)
        }
        PathPoint::Moving {
            name,
            body,
            frame,
            location,
            components,
        } => moving_point(body, frame, location, components, coordinate_names, on_body)
            .map_err(|why| (format!("MovingPathPoint '{name}'"), why)),
    }
}

/// The report's notes on the muscles: how their paths are read, which have physiology, which
/// keep f_max = max_isometric_force.
fn note_muscles(model: &OsimModel, report: &mut ConversionReport) {
    report.notes.push(format!(
        "{} muscle(s) read as paths through their points (conditional points while their coordinate is in range, moving points where their coordinates put them; wrapping over cylinders and spheres as OpenSim's PathWrapSets give it) with f_max = max_isometric_force",
        model.muscles.len()
    ));
    let with: Vec<&str> = model
        .muscles
        .iter()
        .filter(|m| m.physiology.is_some())
        .map(|m| m.type_name.as_str())
        .collect();
    let mut classes: Vec<&str> = with.clone();
    classes.sort();
    classes.dedup();
    report.notes.push(format!(
        "{} muscle(s) with physiology ({}): with --physiology on their f_max at each frame is their strength, OpenSim's calcInextensibleTendonActiveFiberForce at activation 1 (rigid tendon, active force-length and force-velocity, no passive force)",
        with.len(),
        if classes.is_empty() { "none".to_string() } else { classes.join(", ") }
    ));
    let without: Vec<String> = model
        .muscles
        .iter()
        .filter(|m| m.physiology.is_none())
        .map(|m| format!("{} '{}'", m.type_name, m.name))
        .collect();
    if !without.is_empty() {
        report.notes.push(format!(
            "{} muscle(s) of a class without physiology in myoforce keep f_max = max_isometric_force: {}",
            without.len(),
            without.join(", ")
        ));
    }
}

/// Everything else, grouped by set and type, into the report.
fn report_others(model: &OsimModel, report: &mut ConversionReport) {
    let mut groups: Vec<((String, String), Vec<String>)> = Vec::new();
    for c in &model.others {
        if c.set == "ForceSet" {
            let reason = match c.type_name.as_str() {
                "BodyActuator" | "PathActuator" | "McKibbenActuator" => {
                    "actuator type not converted (CoordinateActuators, PointActuators and TorqueActuators become reserve actuators)"
                        .to_string()
                }
                _ => "force element not modelled: where OpenSim's inverse dynamics includes it (it is not a muscle and not excluded), its generalized forces are missing here".to_string(),
            };
            report.skip(format!("{} '{}'", c.type_name, c.name), reason);
            continue;
        }
        let key = (c.set.clone(), c.type_name.clone());
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(c.name.clone()),
            None => groups.push((key, vec![c.name.clone()])),
        }
    }
    for ((set, t), names) in groups {
        let reason = match set.as_str() {
            "ContactGeometrySet" => "contact geometry is not modelled",
            "ControllerSet" => "controllers do not enter inverse dynamics or recruitment",
            "ProbeSet" => "probes do not enter inverse dynamics or recruitment",
            _ => "component not modelled",
        };
        report.skip(format!("{set}: {} {t}", names.len()), reason);
    }
}
