//! Muscle physiology of recruitment: a muscle's strength at a frame, as OpenSim 4.6's Static
//! Optimization computes it with `use_muscle_physiology` (StaticOptimizationTarget's
//! `calcInextensibleTendonActiveFiberForce(s, 1)`).
//!
//! The tendon is rigid at its slack length; the fiber length follows from the path length
//! through the fixed-width pennation model ([`pennation`]), the fiber velocity is the path's
//! lengthening speed times cos(pennation); the strength is f_iso times the class's active
//! force-length and force-velocity multipliers at activation 1 (times cos(pennation) for the
//! classes that project the fiber force on the tendon). Passive fiber force and damping are
//! not part of it: Static Optimization overrides the muscle's force with activation x
//! strength, so the force is linear in activation and bounded by the strength (the f_max of
//! Eqn 2.17 at this frame).
//!
//! Classes: Thelen2003Muscle ([`thelen`]), Millard2012EquilibriumMuscle and
//! Millard2012AccelerationMuscle ([`millard`], [`bezier`]), DeGrooteFregly2016Muscle
//! ([`degroote`]).

pub mod bezier;
pub mod degroote;
pub mod millard;
pub mod opensim_properties;
pub mod pennation;
pub mod spec;
pub mod thelen;

use bezier::SegmentedQuintic;
use millard::{ActiveForceLengthParams, ForceVelocityParams};
use pennation::{FixedWidthPennation, SIGNIFICANT_REAL};
pub use spec::{MuscleClass, MuscleProperties, PhysiologySpec};
use thelen::Thelen2003Curves;

/// Why a muscle's physiology parameters make no muscle.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct PhysiologyError(pub String);

/// The curves of a class, built once.
#[derive(Debug, Clone, PartialEq)]
enum Curves {
    Thelen2003(Thelen2003Curves),
    Millard2012 {
        active_force_length: SegmentedQuintic,
        force_velocity: SegmentedQuintic,
        /// m, the shortest fiber that develops force
        minimum_fiber_length: f64,
        /// the equilibrium model's pennation angle of the force projection
        equilibrium: bool,
    },
    DeGrooteFregly2016 {
        width_scale: f64,
    },
}

/// A muscle's physiology, ready to evaluate: the strength at a path length and speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Physiology {
    spec: PhysiologySpec,
    pennation: FixedWidthPennation,
    curves: Curves,
}

impl Physiology {
    /// Checks the parameters as OpenSim does and builds the curves.
    pub fn new(spec: PhysiologySpec) -> Result<Physiology, PhysiologyError> {
        let p = spec.properties;
        let bad = |s: String| Err(PhysiologyError(s));
        if !(p.max_isometric_force.is_finite() && p.max_isometric_force > 0.0) {
            return bad(format!(
                "max_isometric_force {} N must be positive",
                p.max_isometric_force
            ));
        }
        if !(p.optimal_fiber_length.is_finite() && p.optimal_fiber_length > 0.0) {
            return bad(format!(
                "optimal_fiber_length {} m must be positive",
                p.optimal_fiber_length
            ));
        }
        if !(p.tendon_slack_length.is_finite() && p.tendon_slack_length >= 0.0) {
            return bad(format!(
                "tendon_slack_length {} m must not be negative",
                p.tendon_slack_length
            ));
        }
        if !(p.max_contraction_velocity.is_finite() && p.max_contraction_velocity > 0.0) {
            return bad(format!(
                "max_contraction_velocity {} optimal fiber lengths per second must be positive",
                p.max_contraction_velocity
            ));
        }
        let alpha = p.pennation_angle_at_optimal;
        if !(0.0..=std::f64::consts::FRAC_PI_2 - SIGNIFICANT_REAL).contains(&alpha) {
            return bad(format!(
                "pennation_angle_at_optimal {alpha} rad must lie in [0, pi/2)"
            ));
        }
        let max_angle = match &spec.class {
            MuscleClass::Thelen2003 {
                maximum_pennation_angle,
                ..
            }
            | MuscleClass::Millard2012Equilibrium {
                maximum_pennation_angle,
                ..
            } => *maximum_pennation_angle,
            MuscleClass::Millard2012Acceleration { .. }
            | MuscleClass::DeGrooteFregly2016 { .. } => std::f64::consts::FRAC_PI_2,
        };
        if !(0.0..=std::f64::consts::FRAC_PI_2).contains(&max_angle) {
            return bad(format!(
                "maximum_pennation_angle {max_angle} rad must lie in [0, pi/2]"
            ));
        }
        let pennation = FixedWidthPennation::new(p.optimal_fiber_length, alpha, max_angle);
        let curve_err = |e: bezier::CurveError| PhysiologyError(e.0);
        let curves = match &spec.class {
            MuscleClass::Thelen2003 { curves, .. } => {
                let c = curves;
                if !(c.kshape_active > 0.0 && c.af > 0.0 && c.flen > 1.0) {
                    return bad(format!(
                        "KshapeActive {} and Af {} must be positive and Flen {} above 1",
                        c.kshape_active, c.af, c.flen
                    ));
                }
                if !(c.fv_linear_extrap_threshold > 0.0 && c.fv_linear_extrap_threshold <= 1.0) {
                    return bad(format!(
                        "fv_linear_extrap_threshold {} must lie in (0, 1]",
                        c.fv_linear_extrap_threshold
                    ));
                }
                Curves::Thelen2003(*c)
            }
            MuscleClass::Millard2012Equilibrium { .. }
            | MuscleClass::Millard2012Acceleration { .. } => {
                let equilibrium = matches!(spec.class, MuscleClass::Millard2012Equilibrium { .. });
                let (active_force_length, force_velocity) = millard_effective_curves(&spec.class);
                let (active_force_length, force_velocity) = (&active_force_length, &force_velocity);
                let minimum_fiber_length = if equilibrium {
                    let active =
                        active_force_length.min_norm_active_fiber_length * p.optimal_fiber_length;
                    SIGNIFICANT_REAL.max(active.max(pennation.minimum_fiber_length))
                } else {
                    pennation.minimum_fiber_length
                };
                Curves::Millard2012 {
                    active_force_length: millard::active_force_length_curve(active_force_length)
                        .map_err(curve_err)?,
                    force_velocity: millard::force_velocity_curve(force_velocity)
                        .map_err(curve_err)?,
                    minimum_fiber_length,
                    equilibrium,
                }
            }
            MuscleClass::DeGrooteFregly2016 {
                active_force_width_scale,
                ..
            } => {
                if active_force_width_scale.is_nan() || *active_force_width_scale < 1.0 {
                    return bad(format!(
                        "active_force_width_scale {active_force_width_scale} must be at least 1"
                    ));
                }
                Curves::DeGrooteFregly2016 {
                    width_scale: *active_force_width_scale,
                }
            }
        };
        Ok(Physiology {
            spec,
            pennation,
            curves,
        })
    }

    pub fn spec(&self) -> &PhysiologySpec {
        &self.spec
    }

    pub fn pennation(&self) -> &FixedWidthPennation {
        &self.pennation
    }

    /// N, the active fiber force along the tendon at activation 1 with a rigid tendon, for a
    /// path `path_length` m long lengthening at `lengthening_speed` m/s: the muscle's strength
    /// (f_max of Eqn 2.17) at that frame. 0 where the fiber is at or below its shortest length;
    /// NaN where Thelen's force-velocity iteration fails (OpenSim stops there).
    pub fn strength(&self, path_length: f64, lengthening_speed: f64) -> f64 {
        let p = &self.spec.properties;
        let pen = &self.pennation;
        let fiso = p.max_isometric_force;
        let l_opt = p.optimal_fiber_length;
        let v_max = l_opt * p.max_contraction_velocity;
        match &self.curves {
            Curves::Thelen2003(c) => {
                let l = pen.fiber_length(path_length, p.tendon_slack_length);
                if l <= pen.minimum_fiber_length {
                    return 0.0;
                }
                let phi = pen.angle(l);
                let v = pen.fiber_velocity(phi.cos(), lengthening_speed, 0.0);
                let fal = c.active_force_length(pen.clamp_fiber_length(l) / l_opt);
                match c.force_velocity(1.0, fal, v / v_max) {
                    Some(fv) => fiso * fal * fv * phi.cos(),
                    None => f64::NAN,
                }
            }
            Curves::Millard2012 {
                active_force_length,
                force_velocity,
                minimum_fiber_length,
                equilibrium,
            } => {
                let l = pen.fiber_length(path_length, p.tendon_slack_length);
                let phi = pen.angle(l);
                let v = pen.fiber_velocity(phi.cos(), lengthening_speed, 0.0);
                if *equilibrium {
                    if l <= *minimum_fiber_length {
                        return 0.0;
                    }
                    let l_n = l / l_opt;
                    let fal = active_force_length.value(l_n);
                    let fv = force_velocity.value(v / v_max);
                    // OpenSim 4.6 evaluates this projection's angle at the normalized length
                    let phi_projection = pen.angle(l_n);
                    fiso * (fal * fv) * phi_projection.cos()
                } else {
                    if l <= pen.minimum_fiber_length {
                        return 0.0;
                    }
                    let fal = active_force_length.value(pen.clamp_fiber_length(l) / l_opt);
                    let fv = force_velocity.value(v / v_max);
                    fiso * fal * fv * phi.cos()
                }
            }
            Curves::DeGrooteFregly2016 { width_scale } => {
                let along_tendon = path_length - p.tendon_slack_length;
                let l = (along_tendon * along_tendon + pen.height * pen.height).sqrt();
                let cos = along_tendon / l;
                let v = lengthening_speed * cos;
                let fal = degroote::active_force_length(l / l_opt, *width_scale);
                let fv = degroote::force_velocity(v / v_max);
                // OpenSim's rigid-tendon active fiber force: along the fiber, not projected
                fiso * (fal * fv)
            }
        }
    }
}

/// The curve parameters a Millard2012 muscle evaluates, as OpenSim 4.6 adjusts the file's
/// (Millard2012EquilibriumMuscle::extendFinalizeFromProperties): an elastic tendon without
/// fiber damping (the classic Hill model, `fiber_damping` < 0.001) raises the force-length
/// minimum to at least 0.1 and the force-velocity end slopes to at least half their near-vmax
/// slopes; otherwise (damped, or a rigid tendon) the minimum and the end slopes become 0.
/// Millard2012AccelerationMuscle evaluates its parameters as given.
pub fn millard_effective_curves(
    class: &MuscleClass,
) -> (ActiveForceLengthParams, ForceVelocityParams) {
    match class {
        MuscleClass::Millard2012Equilibrium {
            active_force_length,
            force_velocity,
            fiber_damping,
            ignore_tendon_compliance,
            ..
        } => {
            let (mut fl, mut fv) = (*active_force_length, *force_velocity);
            let damped = *fiber_damping >= 0.001;
            if !ignore_tendon_compliance && !damped {
                fl.minimum_value = fl.minimum_value.max(0.1);
                fv.concentric_slope_at_vmax = fv
                    .concentric_slope_at_vmax
                    .max(0.5 * fv.concentric_slope_near_vmax);
                fv.eccentric_slope_at_vmax = fv
                    .eccentric_slope_at_vmax
                    .max(0.5 * fv.eccentric_slope_near_vmax);
            } else {
                fl.minimum_value = fl.minimum_value.min(0.0);
                fv.concentric_slope_at_vmax = fv.concentric_slope_at_vmax.min(0.0);
                fv.eccentric_slope_at_vmax = fv.eccentric_slope_at_vmax.min(0.0);
            }
            (fl, fv)
        }
        MuscleClass::Millard2012Acceleration {
            active_force_length,
            force_velocity,
            ..
        } => (*active_force_length, *force_velocity),
        _ => (
            ActiveForceLengthParams::default(),
            ForceVelocityParams::default(),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn properties() -> MuscleProperties {
        MuscleProperties {
            max_isometric_force: 1000.0,
            optimal_fiber_length: 0.1,
            tendon_slack_length: 0.2,
            pennation_angle_at_optimal: 0.2,
            max_contraction_velocity: 10.0,
        }
    }

    fn classes() -> Vec<MuscleClass> {
        vec![
            MuscleClass::Thelen2003 {
                curves: Thelen2003Curves::default(),
                maximum_pennation_angle: 0.1f64.acos(),
                fmax_tendon_strain: 0.04,
                fmax_muscle_strain: 0.6,
                kshape_passive: 5.0,
            },
            MuscleClass::Millard2012Equilibrium {
                active_force_length: ActiveForceLengthParams::default(),
                force_velocity: ForceVelocityParams::default(),
                maximum_pennation_angle: 0.1f64.acos(),
                fiber_damping: 0.1,
                ignore_tendon_compliance: false,
            },
            MuscleClass::Millard2012Acceleration {
                active_force_length: ActiveForceLengthParams {
                    minimum_value: 0.0,
                    ..Default::default()
                },
                force_velocity: ForceVelocityParams::default(),
                fiber_damping: 0.01,
            },
            MuscleClass::DeGrooteFregly2016 {
                active_force_width_scale: 1.0,
                fiber_damping: 0.0,
                passive_fiber_strain_at_one_norm_force: 0.6,
                tendon_strain_at_one_norm_force: 0.049,
            },
        ]
    }

    #[test]
    fn isometric_at_optimal_length_is_the_projected_isometric_force() {
        for class in classes() {
            let name = class.opensim_name();
            let m = Physiology::new(PhysiologySpec {
                properties: properties(),
                class,
            })
            .unwrap();
            // the path length that puts the fiber at its optimal length
            let h = 0.1 * 0.2f64.sin();
            let along = (0.1f64 * 0.1 - h * h).sqrt();
            let f = m.strength(0.2 + along, 0.0);
            let expected = match name {
                "DeGrooteFregly2016Muscle" => 1000.0,
                // the equilibrium model's projection angle at l_N = 1 m: asin(h / 1)
                "Millard2012EquilibriumMuscle" => 1000.0 * (h / 1.0).asin().cos(),
                _ => 1000.0 * 0.2f64.cos(),
            };
            assert!(
                (f - expected).abs() < 1e-6 * expected,
                "{name}: {f} vs {expected}"
            );
            // shortening lowers the strength, lengthening raises it
            assert!(m.strength(0.2 + along, -0.3) < f, "{name}");
            assert!(m.strength(0.2 + along, 0.3) > f, "{name}");
            // a slack fiber develops no force (DeGroote's curve has no cut-off but is tiny)
            assert!(m.strength(0.2, 0.0) < 0.05 * f, "{name}");
        }
    }

    #[test]
    fn bad_parameters_are_refused_with_their_name() {
        let mut p = properties();
        p.optimal_fiber_length = 0.0;
        let e = Physiology::new(PhysiologySpec {
            properties: p,
            class: classes().remove(0),
        })
        .unwrap_err();
        assert!(e.0.contains("optimal_fiber_length"), "{e}");
    }
}
