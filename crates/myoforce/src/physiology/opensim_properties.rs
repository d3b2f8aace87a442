//! A muscle's physiology from OpenSim's property names, with OpenSim 4.6's defaults (each
//! class's constructor) for what the file leaves out: the one table of names and defaults the
//! .osim reader and the TOML model reader share.

use super::millard::{ActiveForceLengthParams, ForceVelocityParams};
use super::spec::{MuscleClass, MuscleProperties, PhysiologySpec};
use super::thelen::Thelen2003Curves;

/// Where a property sits in OpenSim's muscle element.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// the muscle element itself
    Muscle,
    /// its `ActiveForceLengthCurve` (Millard2012)
    ActiveForceLengthCurve,
    /// its `ForceVelocityCurve` (Millard2012)
    ForceVelocityCurve,
}

/// A file's physiology properties, looked up by OpenSim's names.
pub trait PropertySource {
    type Error;
    /// The number `name` of `part`; `None` where the file leaves it out.
    fn number(&mut self, part: Part, name: &'static str) -> Result<Option<f64>, Self::Error>;
    /// The flag `name` of the muscle, `default` where the file leaves it out.
    fn flag(&mut self, name: &'static str, default: bool) -> Result<bool, Self::Error>;
}

/// The classes [`PhysiologySpec::from_opensim`] reads, by OpenSim's names.
pub const CLASS_NAMES: [&str; 4] = [
    "Thelen2003Muscle",
    "Millard2012EquilibriumMuscle",
    "Millard2012AccelerationMuscle",
    "DeGrooteFregly2016Muscle",
];

/// OpenSim's default `maximum_pennation_angle` (rad).
fn default_maximum_pennation_angle() -> f64 {
    0.1f64.acos()
}

impl PhysiologySpec {
    /// The physiology of a muscle of OpenSim class `class` whose properties `source` holds,
    /// OpenSim 4.6's defaults for the rest; `None` for a class without physiology here.
    /// The class's own properties are read first, then those every muscle has.
    pub fn from_opensim<S: PropertySource>(
        class: &str,
        source: &mut S,
    ) -> Result<Option<PhysiologySpec>, S::Error> {
        let class = match class {
            "Thelen2003Muscle" => thelen(source)?,
            "Millard2012EquilibriumMuscle" => MuscleClass::Millard2012Equilibrium {
                active_force_length: active_force_length(
                    source,
                    ActiveForceLengthParams::default(),
                )?,
                force_velocity: force_velocity(source)?,
                maximum_pennation_angle: number(
                    source,
                    "maximum_pennation_angle",
                    default_maximum_pennation_angle(),
                )?,
                fiber_damping: number(source, "fiber_damping", 0.1)?,
                ignore_tendon_compliance: source.flag("ignore_tendon_compliance", false)?,
            },
            "Millard2012AccelerationMuscle" => MuscleClass::Millard2012Acceleration {
                // its constructor lets the force-length curve reach 0
                active_force_length: active_force_length(
                    source,
                    ActiveForceLengthParams {
                        minimum_value: 0.0,
                        ..Default::default()
                    },
                )?,
                force_velocity: force_velocity(source)?,
                fiber_damping: number(source, "fiber_damping", 0.01)?,
            },
            "DeGrooteFregly2016Muscle" => MuscleClass::DeGrooteFregly2016 {
                active_force_width_scale: number(source, "active_force_width_scale", 1.0)?,
                fiber_damping: number(source, "fiber_damping", 0.0)?,
                passive_fiber_strain_at_one_norm_force: number(
                    source,
                    "passive_fiber_strain_at_one_norm_force",
                    0.6,
                )?,
                tendon_strain_at_one_norm_force: number(
                    source,
                    "tendon_strain_at_one_norm_force",
                    0.049,
                )?,
            },
            _ => return Ok(None),
        };
        Ok(Some(PhysiologySpec {
            properties: MuscleProperties {
                max_isometric_force: number(source, "max_isometric_force", 1000.0)?,
                optimal_fiber_length: number(source, "optimal_fiber_length", 0.1)?,
                tendon_slack_length: number(source, "tendon_slack_length", 0.2)?,
                pennation_angle_at_optimal: number(source, "pennation_angle_at_optimal", 0.0)?,
                max_contraction_velocity: number(source, "max_contraction_velocity", 10.0)?,
            },
            class,
        }))
    }
}

/// The muscle's number `name`, `default` where the file leaves it out.
fn number<S: PropertySource>(
    source: &mut S,
    name: &'static str,
    default: f64,
) -> Result<f64, S::Error> {
    Ok(source.number(Part::Muscle, name)?.unwrap_or(default))
}

fn thelen<S: PropertySource>(source: &mut S) -> Result<MuscleClass, S::Error> {
    let d = Thelen2003Curves::default();
    Ok(MuscleClass::Thelen2003 {
        curves: Thelen2003Curves {
            kshape_active: number(source, "KshapeActive", d.kshape_active)?,
            af: number(source, "Af", d.af)?,
            flen: number(source, "Flen", d.flen)?,
            fv_linear_extrap_threshold: number(
                source,
                "fv_linear_extrap_threshold",
                d.fv_linear_extrap_threshold,
            )?,
        },
        maximum_pennation_angle: number(
            source,
            "maximum_pennation_angle",
            default_maximum_pennation_angle(),
        )?,
        fmax_tendon_strain: number(source, "FmaxTendonStrain", 0.04)?,
        fmax_muscle_strain: number(source, "FmaxMuscleStrain", 0.6)?,
        kshape_passive: number(source, "KshapePassive", 5.0)?,
    })
}

fn active_force_length<S: PropertySource>(
    source: &mut S,
    d: ActiveForceLengthParams,
) -> Result<ActiveForceLengthParams, S::Error> {
    let mut num = |name: &'static str, default: f64| -> Result<f64, S::Error> {
        Ok(source
            .number(Part::ActiveForceLengthCurve, name)?
            .unwrap_or(default))
    };
    Ok(ActiveForceLengthParams {
        min_norm_active_fiber_length: num(
            "min_norm_active_fiber_length",
            d.min_norm_active_fiber_length,
        )?,
        transition_norm_fiber_length: num(
            "transition_norm_fiber_length",
            d.transition_norm_fiber_length,
        )?,
        max_norm_active_fiber_length: num(
            "max_norm_active_fiber_length",
            d.max_norm_active_fiber_length,
        )?,
        shallow_ascending_slope: num("shallow_ascending_slope", d.shallow_ascending_slope)?,
        minimum_value: num("minimum_value", d.minimum_value)?,
    })
}

fn force_velocity<S: PropertySource>(source: &mut S) -> Result<ForceVelocityParams, S::Error> {
    let d = ForceVelocityParams::default();
    let mut num = |name: &'static str, default: f64| -> Result<f64, S::Error> {
        Ok(source
            .number(Part::ForceVelocityCurve, name)?
            .unwrap_or(default))
    };
    Ok(ForceVelocityParams {
        concentric_slope_at_vmax: num("concentric_slope_at_vmax", d.concentric_slope_at_vmax)?,
        concentric_slope_near_vmax: num(
            "concentric_slope_near_vmax",
            d.concentric_slope_near_vmax,
        )?,
        isometric_slope: num("isometric_slope", d.isometric_slope)?,
        eccentric_slope_at_vmax: num("eccentric_slope_at_vmax", d.eccentric_slope_at_vmax)?,
        eccentric_slope_near_vmax: num("eccentric_slope_near_vmax", d.eccentric_slope_near_vmax)?,
        max_eccentric_velocity_force_multiplier: num(
            "max_eccentric_velocity_force_multiplier",
            d.max_eccentric_velocity_force_multiplier,
        )?,
        concentric_curviness: num("concentric_curviness", d.concentric_curviness)?,
        eccentric_curviness: num("eccentric_curviness", d.eccentric_curviness)?,
    })
}
