//! The model's validation: [`ModelBuilder::build`] checks every entry of the builder (bodies,
//! joints and their coordinates, external loads, muscles and their paths, reserves and body
//! actuators, wrap objects and muscle wraps, couplers), naming the entry and what to fix, and
//! orders the tree into an immutable [`Model`].

use super::builder::{
    AxisSpec, BodySpec, ExternalLoadSpec, JointKindSpec, JointSpec, ModelBuilder,
};
use super::coupler::{CoordinateCoupler, CouplerSpec};
use super::function::Function;
use super::marker::{Marker, MarkerSpec};
use super::muscle::{
    BodyActuatorKindSpec, MovingComponent, Muscle, MuscleSpec, PathPoint, PathPointSpec,
    PointCondition, Reserve, ReserveKind,
};
use super::types::*;
use super::wrap::{PathWrap, WrapObject, WrapShape};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;

fn unit(v: [f64; 3], joint: &str, what: &str) -> Result<Vector3<f64>, ModelError> {
    let v = Vector3::from(v);
    let n = v.norm();
    if !n.is_finite() || n < 1e-12 {
        return Err(ModelError::BadJoint {
            joint: joint.to_string(),
            problem: format!(
                "{what} axis {:?} has no direction; give a non-zero vector",
                v.as_slice()
            ),
        });
    }
    Ok(v / n)
}

fn finite3(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Whether every parameter of a joint function is finite (a NaN would make every frame NaN).
fn finite_function(f: &Function) -> bool {
    let all = |v: &[f64]| v.iter().all(|x| x.is_finite());
    match f {
        Function::Constant(c) => c.is_finite(),
        Function::Linear { slope, intercept } => slope.is_finite() && intercept.is_finite(),
        Function::Polynomial(a) => all(a),
        Function::NaturalCubicSpline(s) | Function::SimmSpline(s) => {
            all(s.x()) && all(s.y()) && all(s.b()) && all(s.c()) && all(s.d())
        }
    }
}

impl ModelBuilder {
    /// Validates everything and orders the tree.
    pub fn build(&self) -> Result<Model, ModelError> {
        if !finite3(&self.gravity) {
            return Err(ModelError::Other("gravity must be finite".into()));
        }
        // Bodies.
        let body_pos = self.check_bodies()?;
        // Parent joint of every body.
        let parent_joint = self.parent_joints(&body_pos)?;
        // Topological order from ground.
        let order = self.topological_order(&parent_joint, &body_pos)?;
        let mut new_index = vec![0usize; self.bodies.len()];
        for (new, &old) in order.iter().enumerate() {
            new_index[old] = new;
        }
        let bodies: Vec<Body> = order
            .iter()
            .map(|&old| {
                let b = &self.bodies[old];
                let [xx, yy, zz, xy, xz, yz] = b.inertia;
                Body {
                    name: b.name.clone(),
                    mass: b.mass,
                    mass_center_in_body: Vector3::from(b.mass_center),
                    inertia_in_body: Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
                }
            })
            .collect();
        let lookup = |name: &str| -> Option<usize> {
            if name == GROUND {
                None
            } else {
                Some(new_index[body_pos[name]])
            }
        };
        // Joints and coordinates.
        let mut joints = Vec::with_capacity(bodies.len());
        let mut coordinates: Vec<Coordinate> = Vec::new();
        let mut coord_names: HashMap<String, usize> = HashMap::new();
        for &old in &order {
            let spec = &self.joints[parent_joint[old].unwrap()];
            let k = joints.len();
            let joint = build_joint(
                spec,
                k,
                lookup(&spec.parent),
                new_index[old],
                &mut coordinates,
                &mut coord_names,
            )?;
            joints.push(joint);
        }
        // External loads.
        let mut external_loads = Vec::with_capacity(self.external_loads.len());
        let mut load_names: HashMap<&str, ()> = HashMap::new();
        for l in &self.external_loads {
            if load_names.insert(&l.name, ()).is_some() {
                return Err(ModelError::Duplicate {
                    what: "external load",
                    name: l.name.clone(),
                });
            }
            external_loads.push(build_load(l, &body_pos, &new_index)?);
        }
        let total_mass: f64 = bodies.iter().map(|b| b.mass).sum();
        let body_mass = self.body_mass.unwrap_or(total_mass);
        if !(body_mass.is_finite() && body_mass > 0.0) {
            return Err(ModelError::Other(format!(
                "body_mass {body_mass} kg must be positive (it converts loads to body weights)"
            )));
        }
        let muscles = self.build_muscles(&body_pos, &new_index, &coord_names)?;
        let body_of = |name: &str| -> Option<Option<usize>> {
            if name == GROUND {
                Some(None)
            } else {
                body_pos.get(name).map(|&i| Some(new_index[i]))
            }
        };
        let (wrap_objects, muscle_wraps) = check_wraps(self, &body_of, &muscles)?;
        let mut reserves = self.build_reserves(&coord_names)?;
        self.build_body_actuators(&body_pos, &new_index, &mut reserves)?;
        let couplers = check_couplers(&self.couplers, &coordinates)?;
        let markers = check_markers(&self.markers, &body_of)?;
        Ok(Model {
            name: self.name.clone(),
            gravity: Vector3::from(self.gravity),
            body_mass,
            notes: self.notes.clone(),
            bodies,
            joints,
            coordinates,
            external_loads,
            muscles,
            wrap_objects,
            muscle_wraps,
            reserves,
            sigma_max: self.sigma_max,
            couplers,
            markers,
        })
    }

    /// Every body checked, by name: its index in the builder.
    fn check_bodies(&self) -> Result<HashMap<&str, usize>, ModelError> {
        let mut body_pos: HashMap<&str, usize> = HashMap::new();
        for (i, b) in self.bodies.iter().enumerate() {
            if b.name == GROUND {
                return Err(ModelError::BadBody {
                    body: b.name.clone(),
                    problem: "'ground' is the fixed reference frame and cannot be a body".into(),
                });
            }
            if body_pos.insert(&b.name, i).is_some() {
                return Err(ModelError::Duplicate {
                    what: "body",
                    name: b.name.clone(),
                });
            }
            check_body(b)?;
        }
        Ok(body_pos)
    }

    /// The parent joint of every body (each body has exactly one), the joints checked against
    /// the bodies.
    fn parent_joints(
        &self,
        body_pos: &HashMap<&str, usize>,
    ) -> Result<Vec<Option<usize>>, ModelError> {
        let mut parent_joint: Vec<Option<usize>> = vec![None; self.bodies.len()];
        let mut joint_names: HashMap<&str, usize> = HashMap::new();
        let known = || {
            self.bodies
                .iter()
                .map(|b| b.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        for (k, j) in self.joints.iter().enumerate() {
            if joint_names.insert(&j.name, k).is_some() {
                return Err(ModelError::Duplicate {
                    what: "joint",
                    name: j.name.clone(),
                });
            }
            let child = *body_pos
                .get(j.child.as_str())
                .ok_or_else(|| ModelError::UnknownBody {
                    joint: j.name.clone(),
                    role: "child",
                    name: j.child.clone(),
                    known: known(),
                })?;
            if j.parent != GROUND && !body_pos.contains_key(j.parent.as_str()) {
                return Err(ModelError::UnknownBody {
                    joint: j.name.clone(),
                    role: "parent",
                    name: j.parent.clone(),
                    known: format!("{GROUND}, {}", known()),
                });
            }
            if j.parent == j.child {
                return Err(ModelError::BadJoint {
                    joint: j.name.clone(),
                    problem: "parent and child are the same body".into(),
                });
            }
            if let Some(first) = parent_joint[child] {
                return Err(ModelError::TwoParents {
                    body: j.child.clone(),
                    first: self.joints[first].name.clone(),
                    second: j.name.clone(),
                });
            }
            parent_joint[child] = Some(k);
        }
        for (i, pj) in parent_joint.iter().enumerate() {
            if pj.is_none() {
                return Err(ModelError::NoJoint {
                    body: self.bodies[i].name.clone(),
                });
            }
        }
        Ok(parent_joint)
    }

    /// The bodies in topological order from ground (builder indices); a cycle is an error.
    fn topological_order(
        &self,
        parent_joint: &[Option<usize>],
        body_pos: &HashMap<&str, usize>,
    ) -> Result<Vec<usize>, ModelError> {
        let mut order: Vec<usize> = Vec::with_capacity(self.bodies.len()); // original body indices
        let mut placed = vec![false; self.bodies.len()];
        loop {
            let before = order.len();
            for (i, pj) in parent_joint.iter().enumerate() {
                if placed[i] {
                    continue;
                }
                let j = &self.joints[pj.unwrap()];
                let ready = j.parent == GROUND || placed[body_pos[j.parent.as_str()]];
                if ready {
                    placed[i] = true;
                    order.push(i);
                }
            }
            if order.len() == self.bodies.len() {
                break;
            }
            if order.len() == before {
                let stuck: Vec<&str> = (0..self.bodies.len())
                    .filter(|&i| !placed[i])
                    .map(|i| self.bodies[i].name.as_str())
                    .collect();
                return Err(ModelError::Cycle {
                    bodies: stuck.join(", "),
                });
            }
        }
        Ok(order)
    }
}

impl ModelBuilder {
    fn build_muscles(
        &self,
        body_pos: &HashMap<&str, usize>,
        new_index: &[usize],
        coord_names: &HashMap<String, usize>,
    ) -> Result<Vec<Muscle>, ModelError> {
        if let Some(s) = self.sigma_max {
            if !(s.is_finite() && s > 0.0) {
                return Err(ModelError::Other(format!(
                    "sigma_max = {s} Pa must be positive"
                )));
            }
        }
        if !(self.pcsa_scale.is_finite() && self.pcsa_scale > 0.0) {
            return Err(ModelError::Other(format!(
                "pcsa_scale = {} must be positive",
                self.pcsa_scale
            )));
        }
        let mut names: HashMap<&str, ()> = HashMap::new();
        let mut out = Vec::with_capacity(self.muscles.len());
        for m in &self.muscles {
            let bad = |problem: String| ModelError::BadMuscle {
                muscle: m.name.clone(),
                problem,
            };
            if names.insert(&m.name, ()).is_some() {
                return Err(ModelError::Duplicate {
                    what: "muscle",
                    name: m.name.clone(),
                });
            }
            if m.strands.is_empty() {
                return Err(bad(
                    "has no path; give at least an origin and an insertion".into()
                ));
            }
            let mut strands = Vec::with_capacity(m.strands.len());
            for (si, s) in m.strands.iter().enumerate() {
                if s.len() < 2 {
                    return Err(bad(format!(
                        "strand {} has {} point(s); a path needs an origin and an insertion",
                        si + 1,
                        s.len()
                    )));
                }
                let mut pts = Vec::with_capacity(s.len());
                for (pi, spec) in s.iter().enumerate() {
                    pts.push(check_path_point(
                        m,
                        pi,
                        spec,
                        body_pos,
                        new_index,
                        coord_names,
                    )?);
                }
                if pts.windows(2).any(|w| {
                    w[0].body == w[1].body
                        && w[0].condition.is_none()
                        && w[1].condition.is_none()
                        && !w[0].is_moving()
                        && !w[1].is_moving()
                        && (w[0].location_in_body - w[1].location_in_body).norm() < 1e-9
                }) {
                    return Err(bad(format!(
                        "strand {} has two consecutive points at the same place; the line of action is undefined",
                        si + 1
                    )));
                }
                strands.push(pts);
            }
            let pcsa = m.pcsa.map(|a| a * self.pcsa_scale);
            let max_force = match (m.max_force, pcsa, self.sigma_max) {
                (Some(f), _, _) => f,
                (None, Some(a), Some(s)) => a * s,
                (None, Some(_), None) => {
                    return Err(bad(
                        "has a PCSA but the model has no sigma_max; give sigma_max (Pa) or the muscle's max_force (N)".into(),
                    ))
                }
                (None, None, _) => return Err(bad("needs pcsa (m^2) or max_force (N)".into())),
            };
            if !(max_force.is_finite() && max_force > 0.0) {
                return Err(bad(format!("maximal force {max_force} N must be positive")));
            }
            if !(m.min_force.is_finite() && m.min_force >= 0.0 && m.min_force <= max_force) {
                return Err(bad(format!(
                    "lower bound {} N must lie in [0, {max_force}] N; muscles only pull",
                    m.min_force
                )));
            }
            let physiology = match &m.physiology {
                None => None,
                Some(spec) => {
                    let mut spec = spec.clone();
                    spec.properties.max_isometric_force = max_force;
                    let p = crate::physiology::Physiology::new(spec)
                        .map_err(|e| bad(format!("physiology: {e}")))?;
                    Some(p)
                }
            };
            out.push(Muscle {
                name: m.name.clone(),
                strands,
                pcsa,
                min_force: m.min_force,
                max_force,
                physiology,
            });
        }
        Ok(out)
    }

    fn build_reserves(
        &self,
        coord_names: &HashMap<String, usize>,
    ) -> Result<Vec<Reserve>, ModelError> {
        let mut out: Vec<Reserve> = Vec::with_capacity(self.reserves.len());
        for r in &self.reserves {
            let bad = |problem: String| ModelError::BadReserve {
                reserve: r.name.clone(),
                problem,
            };
            self.check_actuator_name(&r.name, out.as_slice())?;
            let coordinate = *coord_names
                .get(&r.coordinate)
                .ok_or_else(|| bad(format!("coordinate '{}' is not in the model", r.coordinate)))?;
            check_actuator_strength(r.optimal_force, r.min_control, r.max_control).map_err(bad)?;
            out.push(Reserve {
                name: r.name.clone(),
                kind: ReserveKind::Coordinate(coordinate),
                optimal_force: r.optimal_force,
                min_control: r.min_control,
                max_control: r.max_control,
            });
        }
        Ok(out)
    }

    /// An actuator's name must differ from the actuators before it and from every muscle.
    fn check_actuator_name(&self, name: &str, before: &[Reserve]) -> Result<(), ModelError> {
        if before.iter().any(|o| o.name == name) || self.muscles.iter().any(|m| m.name == name) {
            return Err(ModelError::Duplicate {
                what: "actuator",
                name: name.to_string(),
            });
        }
        Ok(())
    }

    /// Validates the point and torque actuators and appends them to `out`.
    fn build_body_actuators(
        &self,
        body_pos: &HashMap<&str, usize>,
        new_index: &[usize],
        out: &mut Vec<Reserve>,
    ) -> Result<(), ModelError> {
        for r in &self.body_actuators {
            let bad = |problem: String| ModelError::BadReserve {
                reserve: r.name.clone(),
                problem,
            };
            self.check_actuator_name(&r.name, out.as_slice())?;
            let body = |name: &str| -> Result<Option<usize>, ModelError> {
                if name == GROUND {
                    return Ok(None);
                }
                body_pos
                    .get(name)
                    .map(|&p| Some(new_index[p]))
                    .ok_or_else(|| {
                        bad(format!(
                            "body '{name}' is neither ground nor a body of the model"
                        ))
                    })
            };
            let unit = |v: &[f64; 3], what: &str| {
                let v = Vector3::from(*v);
                let n = v.norm();
                if n.is_finite() && n > 1e-12 {
                    Ok(v / n)
                } else {
                    Err(bad(format!("{what} {:?} has no direction", v.as_slice())))
                }
            };
            let kind = match &r.kind {
                BodyActuatorKindSpec::Point {
                    body: b,
                    point,
                    point_is_global,
                    direction,
                    force_is_global,
                } => {
                    if !finite3(point) {
                        return Err(bad("its point is not finite".to_string()));
                    }
                    ReserveKind::Point {
                        body: body(b)?,
                        point: Vector3::from(*point),
                        point_in_ground: *point_is_global,
                        direction: unit(direction, "direction")?,
                        direction_in_ground: *force_is_global,
                    }
                }
                BodyActuatorKindSpec::Torque {
                    body_a,
                    body_b,
                    axis,
                    torque_is_global,
                } => ReserveKind::Torque {
                    body_a: body(body_a)?,
                    body_b: body(body_b)?,
                    axis: unit(axis, "axis")?,
                    axis_in_ground: *torque_is_global,
                },
            };
            check_actuator_strength(r.optimal_force, r.min_control, r.max_control).map_err(bad)?;
            out.push(Reserve {
                name: r.name.clone(),
                kind,
                optimal_force: r.optimal_force,
                min_control: r.min_control,
                max_control: r.max_control,
            });
        }
        Ok(())
    }
}

fn check_body(b: &BodySpec) -> Result<(), ModelError> {
    let bad = |problem: String| ModelError::BadBody {
        body: b.name.clone(),
        problem,
    };
    if !(b.mass.is_finite() && b.mass > 0.0) {
        return Err(bad(format!(
            "mass {} kg must be positive; a massless frame is a weld of its parent's",
            b.mass
        )));
    }
    if !finite3(&b.mass_center) || !b.inertia.iter().all(|x| x.is_finite()) {
        return Err(bad("mass centre and inertia must be finite numbers".into()));
    }
    let [xx, yy, zz, xy, xz, yz] = b.inertia;
    let m = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
    let eig = m.symmetric_eigenvalues();
    let min = eig.min();
    let max = eig.max().max(0.0);
    if min <= 1e-12 * max.max(1e-300) || min <= 0.0 {
        return Err(bad(format!(
            "inertia [xx, yy, zz, xy, xz, yz] = {:?} kg m^2 is singular or not positive definite (smallest principal moment {min:.3e}); the inertia about the mass centre must be positive definite",
            b.inertia
        )));
    }
    // Principal moments that violate the triangle inequality (no rigid body has them) are
    // used as given, as OpenSim does: the equations only need a positive definite inertia.
    Ok(())
}

fn build_joint(
    spec: &JointSpec,
    k: usize,
    parent: Option<usize>,
    child: usize,
    coordinates: &mut Vec<Coordinate>,
    coord_names: &mut HashMap<String, usize>,
) -> Result<Joint, ModelError> {
    let bad = |problem: String| ModelError::BadJoint {
        joint: spec.name.clone(),
        problem,
    };
    for f in [&spec.frame_in_parent, &spec.frame_in_child] {
        if !f.location_in_body.iter().all(|x| x.is_finite())
            || !f.rotation_in_body.iter().all(|x| x.is_finite())
        {
            return Err(bad("frame location and orientation must be finite".into()));
        }
    }
    let local = register_coordinates(spec, k, coordinates, coord_names)?;
    let expect = |n: usize, what: &str| -> Result<(), ModelError> {
        if spec.coordinates.len() != n {
            return Err(bad(format!(
                "a {what} joint has {n} coordinate(s), {} given",
                spec.coordinates.len()
            )));
        }
        Ok(())
    };
    let rot = |axis: [f64; 3], c: usize| -> Result<JointAxis, ModelError> {
        Ok(JointAxis {
            axis: unit(axis, &spec.name, "rotation")?,
            coordinate: Some(local[c]),
            function: Function::Linear {
                slope: 1.0,
                intercept: 0.0,
            },
        })
    };
    let (joint_type, rotations, translations) = match &spec.kind {
        JointKindSpec::Weld => {
            expect(0, "weld")?;
            (JointType::Weld, vec![], vec![])
        }
        JointKindSpec::Revolute { axis } => {
            expect(1, "revolute")?;
            (JointType::Revolute, vec![rot(*axis, 0)?], vec![])
        }
        JointKindSpec::Universal { axes } => {
            expect(2, "universal")?;
            (
                JointType::Universal,
                vec![rot(axes[0], 0)?, rot(axes[1], 1)?],
                vec![],
            )
        }
        JointKindSpec::Spherical { axes } => {
            expect(3, "spherical")?;
            let r = (0..3).map(|i| rot(axes[i], i)).collect::<Result<_, _>>()?;
            (JointType::Spherical, r, vec![])
        }
        JointKindSpec::Free { axes } => {
            expect(6, "free")?;
            let r = (0..3).map(|i| rot(axes[i], i)).collect::<Result<_, _>>()?;
            let t = (0..3)
                .map(|i| {
                    let mut a = [0.0; 3];
                    a[i] = 1.0;
                    JointAxis {
                        axis: Vector3::from(a),
                        coordinate: Some(local[3 + i]),
                        function: Function::Linear {
                            slope: 1.0,
                            intercept: 0.0,
                        },
                    }
                })
                .collect();
            (JointType::Free, r, t)
        }
        JointKindSpec::General {
            rotations,
            translations,
        } => {
            if rotations.len() > 3 || translations.len() > 3 {
                return Err(bad(format!(
                    "a general joint has at most 3 rotations and 3 translations ({} and {} given)",
                    rotations.len(),
                    translations.len()
                )));
            }
            let conv = |a: &AxisSpec, what: &str| general_axis(spec, &local, a, what);
            let r = rotations
                .iter()
                .map(|a| conv(a, "rotation"))
                .collect::<Result<Vec<_>, _>>()?;
            let t = translations
                .iter()
                .map(|a| conv(a, "translation"))
                .collect::<Result<Vec<_>, _>>()?;
            (JointType::General, r, t)
        }
    };
    // Coordinate kinds inferred from use, unless given.
    for (p, c) in spec.coordinates.iter().enumerate() {
        let idx = local[p];
        let in_rot = rotations.iter().any(|a| a.coordinate == Some(idx));
        let in_trans = translations.iter().any(|a| a.coordinate == Some(idx));
        if !in_rot && !in_trans {
            return Err(bad(format!(
                "coordinate '{}' moves nothing; use it in a rotation or translation, or remove it",
                c.name
            )));
        }
        if c.kind.is_none() {
            coordinates[idx].kind = if in_rot {
                CoordinateKind::Rotational
            } else {
                CoordinateKind::Translational
            };
        }
    }
    if local.len() > 6 {
        return Err(bad("a joint has at most 6 coordinates".into()));
    }
    Ok(Joint {
        name: spec.name.clone(),
        joint_type,
        parent,
        child,
        frame_in_parent: spec.frame_in_parent,
        frame_in_child: spec.frame_in_child,
        rotations,
        translations,
        coordinates: local,
    })
}

fn build_load(
    l: &ExternalLoadSpec,
    body_pos: &HashMap<&str, usize>,
    new_index: &[usize],
) -> Result<ExternalLoad, ModelError> {
    let bad = |problem: String| ModelError::BadLoad {
        load: l.name.clone(),
        problem,
    };
    let frame = |name: &str, role: &str| -> Result<ExpressedIn, ModelError> {
        if name == GROUND {
            return Ok(ExpressedIn::Ground);
        }
        body_pos
            .get(name)
            .map(|&i| ExpressedIn::Body(new_index[i]))
            .ok_or_else(|| {
                bad(format!(
                    "{role} '{name}' is neither ground nor a body of the model"
                ))
            })
    };
    let applied_to = match frame(&l.applied_to, "applied_to")? {
        ExpressedIn::Body(i) => i,
        ExpressedIn::Ground => return Err(bad("a load cannot be applied to ground".into())),
    };
    let n = l.times.len();
    if n == 0 {
        return Err(bad("has no samples".into()));
    }
    if l.force.len() != n || l.point.len() != n || !(l.torque.is_empty() || l.torque.len() == n) {
        return Err(bad(format!(
            "{} times but {} forces, {} points, {} torques",
            n,
            l.force.len(),
            l.point.len(),
            l.torque.len()
        )));
    }
    for w in 1..n {
        if l.times[w].is_nan() || l.times[w] <= l.times[w - 1] {
            return Err(bad(format!(
                "times must increase strictly (sample {} at t = {} s after t = {} s)",
                w + 1,
                l.times[w],
                l.times[w - 1]
            )));
        }
    }
    for i in 0..n {
        let ok = l.times[i].is_finite()
            && finite3(&l.force[i])
            && finite3(&l.point[i])
            && (l.torque.is_empty() || finite3(&l.torque[i]));
        if !ok {
            return Err(bad(format!(
                "sample {} (t = {} s) has a value that is not a finite number",
                i + 1,
                l.times[i]
            )));
        }
    }
    Ok(ExternalLoad {
        name: l.name.clone(),
        applied_to,
        force_expressed_in: frame(&l.force_expressed_in, "force_expressed_in")?,
        point_expressed_in: frame(&l.point_expressed_in, "point_expressed_in")?,
        torque_expressed_in: frame(&l.torque_expressed_in, "torque_expressed_in")?,
        times: l.times.clone(),
        force: l.force.iter().map(|v| Vector3::from(*v)).collect(),
        point: l.point.iter().map(|v| Vector3::from(*v)).collect(),
        torque: l.torque.iter().map(|v| Vector3::from(*v)).collect(),
    })
}

/// Validates the builder's wrap objects and muscle wraps (`body_of`: a body name's index,
/// `Some(None)` for ground).
fn check_wraps(
    builder: &ModelBuilder,
    body_of: &dyn Fn(&str) -> Option<Option<usize>>,
    muscles: &[Muscle],
) -> Result<(Vec<WrapObject>, Vec<Vec<PathWrap>>), ModelError> {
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
            WrapShape::Ellipsoid { radii } => (radii[0].min(radii[1]).min(radii[2]), 0.0),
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
            rotation_in_body: xyz_body_fixed(Vector3::from(o.xyz_body_rotation)),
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

/// Validates the builder's couplers against the model's coordinates.
fn check_couplers(
    specs: &[CouplerSpec],
    coordinates: &[Coordinate],
) -> Result<Vec<CoordinateCoupler>, ModelError> {
    let mut out: Vec<CoordinateCoupler> = Vec::with_capacity(specs.len());
    for s in specs {
        let bad = |problem: String| ModelError::Other(format!("coupler '{}': {problem}", s.name));
        let find = |name: &str| {
            coordinates
                .iter()
                .position(|c| c.name == name)
                .ok_or_else(|| bad(format!("'{name}' is not a coordinate of the model")))
        };
        let (d, i) = (find(&s.dependent)?, find(&s.independent)?);
        if d == i {
            return Err(bad(format!("couples '{}' to itself", s.dependent)));
        }
        if out.iter().any(|k| k.dependent == d) {
            return Err(bad(format!(
                "'{}' is already the dependent coordinate of another coupler",
                s.dependent
            )));
        }
        if out.iter().any(|k| k.dependent == i)
            || specs.iter().any(|o| o.independent == s.dependent)
        {
            return Err(bad(format!(
                "chains of couplers are not supported ('{}' or '{}' is dependent on another coupler)",
                s.dependent, s.independent
            )));
        }
        if coordinates[d].locked_value.is_some() {
            return Err(bad(format!(
                "its dependent coordinate '{}' is locked",
                s.dependent
            )));
        }
        if coordinates[d].balanced_by == BalancedBy::Muscles {
            return Err(bad(format!(
                "its dependent coordinate '{}' is balanced by muscles; the coupler carries it (balance it by the joint)",
                s.dependent
            )));
        }
        out.push(CoordinateCoupler {
            name: s.name.clone(),
            dependent: d,
            independent: i,
            function: s.function.clone(),
        });
    }
    Ok(out)
}

/// Registers a joint's coordinates (joint `k`) in the model's, each name once; their indices.
fn register_coordinates(
    spec: &JointSpec,
    k: usize,
    coordinates: &mut Vec<Coordinate>,
    coord_names: &mut HashMap<String, usize>,
) -> Result<Vec<usize>, ModelError> {
    let mut local: Vec<usize> = Vec::with_capacity(spec.coordinates.len());
    for c in &spec.coordinates {
        if coord_names.contains_key(&c.name) {
            return Err(ModelError::Duplicate {
                what: "coordinate",
                name: c.name.clone(),
            });
        }
        if let Some(v) = c.locked_value {
            if !v.is_finite() {
                return Err(ModelError::BadJoint {
                    joint: spec.name.clone(),
                    problem: format!("coordinate '{}': locked value must be finite", c.name),
                });
            }
        }
        let idx = coordinates.len();
        coord_names.insert(c.name.clone(), idx);
        coordinates.push(Coordinate {
            name: c.name.clone(),
            joint: k,
            kind: c.kind.unwrap_or(CoordinateKind::Rotational),
            balanced_by: c.balanced_by,
            locked_value: c.locked_value,
        });
        local.push(idx);
    }
    Ok(local)
}

/// A rotation or translation axis of a general joint (`local`: the model's indices of the
/// joint's coordinates).
fn general_axis(
    spec: &JointSpec,
    local: &[usize],
    a: &AxisSpec,
    what: &str,
) -> Result<JointAxis, ModelError> {
    let bad = |problem: String| ModelError::BadJoint {
        joint: spec.name.clone(),
        problem,
    };
    let coordinate = match &a.coordinate {
        None => None,
        Some(name) => {
            let pos = spec.coordinates.iter().position(|c| &c.name == name);
            match pos {
                Some(p) => Some(local[p]),
                None => {
                    return Err(bad(format!(
                        "{what} uses coordinate '{name}', which is not one of this joint's coordinates ({})",
                        spec.coordinates.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ")
                    )))
                }
            }
        }
    };
    if !finite_function(&a.function) {
        return Err(bad(format!(
            "{what} about axis {:?}: function {:?} has a parameter that is not a finite number; give finite numbers",
            a.axis, a.function
        )));
    }
    Ok(JointAxis {
        axis: unit(a.axis, &spec.name, what)?,
        coordinate,
        function: a.function.clone(),
    })
}

/// Point `pi` (0-based) of a strand of muscle `m`: on a body of the model, finite, with its
/// condition and moving components on coordinates of the model.
fn check_path_point(
    m: &MuscleSpec,
    pi: usize,
    spec: &PathPointSpec,
    body_pos: &HashMap<&str, usize>,
    new_index: &[usize],
    coord_names: &HashMap<String, usize>,
) -> Result<PathPoint, ModelError> {
    let bad = |problem: String| ModelError::BadMuscle {
        muscle: m.name.clone(),
        problem,
    };
    let (body, loc) = (&spec.body, &spec.location);
    if !finite3(loc) {
        return Err(bad(format!(
            "point {} has a location that is not finite",
            pi + 1
        )));
    }
    let b = if body == GROUND {
        None
    } else {
        Some(
            new_index[*body_pos.get(body.as_str()).ok_or_else(|| {
                bad(format!(
                    "point {} is on '{body}', which is neither ground nor a body of the model",
                    pi + 1
                ))
            })?],
        )
    };
    let coordinate = |name: &str, what: &str| {
        coord_names.get(name).copied().ok_or_else(|| {
            bad(format!(
                "point {}: {what} coordinate '{name}' is not a coordinate of the model",
                pi + 1
            ))
        })
    };
    let condition = match &spec.condition {
        None => None,
        Some(c) => {
            if c.min.is_nan() || c.max.is_nan() || c.min > c.max {
                return Err(bad(format!(
                    "point {}: condition range [{}, {}] is empty",
                    pi + 1,
                    c.min,
                    c.max
                )));
            }
            Some(PointCondition {
                coordinate: coordinate(&c.coordinate, "condition")?,
                min: c.min,
                max: c.max,
            })
        }
    };
    let mut moving: [Option<MovingComponent>; 3] = [None, None, None];
    for (k, mv) in spec.moving.iter().enumerate() {
        if let Some(mv) = mv {
            if !finite_function(&mv.function) {
                return Err(bad(format!(
                    "point {}: the moving {} function has a parameter that is not finite",
                    pi + 1,
                    ["x", "y", "z"][k]
                )));
            }
            moving[k] = Some(MovingComponent {
                coordinate: coordinate(&mv.coordinate, "moving")?,
                function: mv.function.clone(),
            });
        }
    }
    Ok(PathPoint {
        body: b,
        location_in_body: Vector3::from(*loc),
        condition,
        moving,
    })
}

/// Validates the builder's markers: unique names, known bodies, finite locations.
fn check_markers(
    specs: &[MarkerSpec],
    body_of: &dyn Fn(&str) -> Option<Option<usize>>,
) -> Result<Vec<Marker>, ModelError> {
    let mut names: HashMap<&str, ()> = HashMap::new();
    let mut out = Vec::with_capacity(specs.len());
    for s in specs {
        let bad = |problem: String| ModelError::Other(format!("marker '{}': {problem}", s.name));
        if s.name.trim().is_empty() {
            return Err(ModelError::Other("a marker needs a name".into()));
        }
        if names.insert(&s.name, ()).is_some() {
            return Err(ModelError::Duplicate {
                what: "marker",
                name: s.name.clone(),
            });
        }
        let body = body_of(&s.body).ok_or_else(|| {
            bad(format!(
                "is on '{}', which is not a body of the model (or {GROUND})",
                s.body
            ))
        })?;
        if !s.location.iter().all(|v| v.is_finite()) {
            return Err(bad(format!("location {:?} m must be finite", s.location)));
        }
        out.push(Marker {
            name: s.name.clone(),
            body,
            location_in_body: Vector3::from(s.location),
            fixed: s.fixed,
        });
    }
    Ok(out)
}

/// An actuator's optimal force (N or N m) must be positive and its control limits an interval.
fn check_actuator_strength(
    optimal_force: f64,
    min_control: f64,
    max_control: f64,
) -> Result<(), String> {
    if !(optimal_force.is_finite() && optimal_force > 0.0) {
        return Err(format!("optimal_force {optimal_force} must be positive"));
    }
    if min_control.is_nan() || max_control.is_nan() || min_control > max_control {
        return Err(format!(
            "control limits [{min_control}, {max_control}] are not an interval"
        ));
    }
    Ok(())
}
