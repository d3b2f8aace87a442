//! A muscle's physiology in the model file: the `[muscle.physiology]` table, with OpenSim's
//! class and property names, every property optional with OpenSim 4.6's default (the class's
//! constructor); f_iso is the muscle's `max_force`.
//!
//! ```toml
//! [muscle.physiology]
//! class = "Millard2012EquilibriumMuscle"   # or Thelen2003Muscle, Millard2012AccelerationMuscle,
//!                                          # DeGrooteFregly2016Muscle
//! optimal_fiber_length = 0.109             # m
//! tendon_slack_length = 0.326              # m
//! pennation_angle_at_optimal = 0.0         # rad
//! max_contraction_velocity = 10.0          # optimal fiber lengths per second
//! fiber_damping = 0.1
//! [muscle.physiology.active_force_length]  # Millard2012: ActiveForceLengthCurve's properties
//! minimum_value = 0.0
//! [muscle.physiology.force_velocity]       # Millard2012: ForceVelocityCurve's properties
//! eccentric_slope_near_vmax = 0.15
//! ```

use myoforce::physiology::opensim_properties::{Part, PropertySource};
use myoforce::physiology::{MuscleClass, PhysiologySpec};
use serde::Deserialize;
use std::fmt::Write;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PhysiologyToml {
    class: String,
    optimal_fiber_length: Option<f64>,
    tendon_slack_length: Option<f64>,
    pennation_angle_at_optimal: Option<f64>,
    max_contraction_velocity: Option<f64>,
    maximum_pennation_angle: Option<f64>,
    // Thelen2003Muscle
    #[serde(rename = "KshapeActive")]
    kshape_active: Option<f64>,
    #[serde(rename = "Af")]
    af: Option<f64>,
    #[serde(rename = "Flen")]
    flen: Option<f64>,
    fv_linear_extrap_threshold: Option<f64>,
    #[serde(rename = "FmaxTendonStrain")]
    fmax_tendon_strain: Option<f64>,
    #[serde(rename = "FmaxMuscleStrain")]
    fmax_muscle_strain: Option<f64>,
    #[serde(rename = "KshapePassive")]
    kshape_passive: Option<f64>,
    // Millard2012 and DeGrooteFregly2016
    fiber_damping: Option<f64>,
    ignore_tendon_compliance: Option<bool>,
    active_force_length: Option<ActiveForceLengthToml>,
    force_velocity: Option<ForceVelocityToml>,
    active_force_width_scale: Option<f64>,
    passive_fiber_strain_at_one_norm_force: Option<f64>,
    tendon_strain_at_one_norm_force: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ActiveForceLengthToml {
    min_norm_active_fiber_length: Option<f64>,
    transition_norm_fiber_length: Option<f64>,
    max_norm_active_fiber_length: Option<f64>,
    shallow_ascending_slope: Option<f64>,
    minimum_value: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ForceVelocityToml {
    concentric_slope_at_vmax: Option<f64>,
    concentric_slope_near_vmax: Option<f64>,
    isometric_slope: Option<f64>,
    eccentric_slope_at_vmax: Option<f64>,
    eccentric_slope_near_vmax: Option<f64>,
    max_eccentric_velocity_force_multiplier: Option<f64>,
    concentric_curviness: Option<f64>,
    eccentric_curviness: Option<f64>,
}

const CLASSES: &str = "Thelen2003Muscle, Millard2012EquilibriumMuscle, Millard2012AccelerationMuscle or DeGrooteFregly2016Muscle";

impl PhysiologyToml {
    /// The keys given that class `class` does not have.
    fn foreign_keys(&self, class: &str) -> Vec<&'static str> {
        let thelen = class == "Thelen2003Muscle";
        let millard = class.starts_with("Millard2012");
        let degroote = class == "DeGrooteFregly2016Muscle";
        let keys: [(&'static str, bool, bool); 15] = [
            (
                "maximum_pennation_angle",
                self.maximum_pennation_angle.is_some(),
                thelen || class == "Millard2012EquilibriumMuscle",
            ),
            ("KshapeActive", self.kshape_active.is_some(), thelen),
            ("Af", self.af.is_some(), thelen),
            ("Flen", self.flen.is_some(), thelen),
            (
                "fv_linear_extrap_threshold",
                self.fv_linear_extrap_threshold.is_some(),
                thelen,
            ),
            (
                "FmaxTendonStrain",
                self.fmax_tendon_strain.is_some(),
                thelen,
            ),
            (
                "FmaxMuscleStrain",
                self.fmax_muscle_strain.is_some(),
                thelen,
            ),
            ("KshapePassive", self.kshape_passive.is_some(), thelen),
            (
                "fiber_damping",
                self.fiber_damping.is_some(),
                millard || degroote,
            ),
            (
                "ignore_tendon_compliance",
                self.ignore_tendon_compliance.is_some(),
                class == "Millard2012EquilibriumMuscle",
            ),
            (
                "active_force_length",
                self.active_force_length.is_some(),
                millard,
            ),
            ("force_velocity", self.force_velocity.is_some(), millard),
            (
                "active_force_width_scale",
                self.active_force_width_scale.is_some(),
                degroote,
            ),
            (
                "passive_fiber_strain_at_one_norm_force",
                self.passive_fiber_strain_at_one_norm_force.is_some(),
                degroote,
            ),
            (
                "tendon_strain_at_one_norm_force",
                self.tendon_strain_at_one_norm_force.is_some(),
                degroote,
            ),
        ];
        keys.iter()
            .filter(|(_, given, own)| *given && !own)
            .map(|(k, _, _)| *k)
            .collect()
    }

    /// The physiology, f_iso = `max_force` (N).
    pub(crate) fn spec(self, max_force: Option<f64>) -> Result<PhysiologySpec, String> {
        let Some(max_isometric_force) = max_force else {
            return Err("a muscle with [muscle.physiology] needs its max_force (N), OpenSim's max_isometric_force".into());
        };
        let foreign = self.foreign_keys(&self.class);
        if !foreign.is_empty() {
            return Err(format!(
                "physiology class {} has no {}; remove it",
                self.class,
                foreign.join(", ")
            ));
        }
        let source = &mut Table {
            table: &self,
            max_isometric_force,
        };
        match PhysiologySpec::from_opensim(&self.class, source) {
            Ok(Some(spec)) => Ok(spec),
            Ok(None) => Err(format!(
                "physiology class '{}' is not one myoforce knows; use {CLASSES}",
                self.class
            )),
            Err(never) => match never {},
        }
    }
}

/// The `[muscle.physiology]` table by OpenSim's property names.
struct Table<'a> {
    table: &'a PhysiologyToml,
    max_isometric_force: f64,
}

impl PropertySource for Table<'_> {
    type Error = std::convert::Infallible;

    fn number(&mut self, part: Part, name: &'static str) -> Result<Option<f64>, Self::Error> {
        let t = self.table;
        Ok(match part {
            Part::Muscle => match name {
                "max_isometric_force" => Some(self.max_isometric_force),
                "optimal_fiber_length" => t.optimal_fiber_length,
                "tendon_slack_length" => t.tendon_slack_length,
                "pennation_angle_at_optimal" => t.pennation_angle_at_optimal,
                "max_contraction_velocity" => t.max_contraction_velocity,
                "maximum_pennation_angle" => t.maximum_pennation_angle,
                "KshapeActive" => t.kshape_active,
                "Af" => t.af,
                "Flen" => t.flen,
                "fv_linear_extrap_threshold" => t.fv_linear_extrap_threshold,
                "FmaxTendonStrain" => t.fmax_tendon_strain,
                "FmaxMuscleStrain" => t.fmax_muscle_strain,
                "KshapePassive" => t.kshape_passive,
                "fiber_damping" => t.fiber_damping,
                "active_force_width_scale" => t.active_force_width_scale,
                "passive_fiber_strain_at_one_norm_force" => {
                    t.passive_fiber_strain_at_one_norm_force
                }
                "tendon_strain_at_one_norm_force" => t.tendon_strain_at_one_norm_force,
                _ => None,
            },
            Part::ActiveForceLengthCurve => {
                t.active_force_length.as_ref().and_then(|c| match name {
                    "min_norm_active_fiber_length" => c.min_norm_active_fiber_length,
                    "transition_norm_fiber_length" => c.transition_norm_fiber_length,
                    "max_norm_active_fiber_length" => c.max_norm_active_fiber_length,
                    "shallow_ascending_slope" => c.shallow_ascending_slope,
                    "minimum_value" => c.minimum_value,
                    _ => None,
                })
            }
            Part::ForceVelocityCurve => t.force_velocity.as_ref().and_then(|c| match name {
                "concentric_slope_at_vmax" => c.concentric_slope_at_vmax,
                "concentric_slope_near_vmax" => c.concentric_slope_near_vmax,
                "isometric_slope" => c.isometric_slope,
                "eccentric_slope_at_vmax" => c.eccentric_slope_at_vmax,
                "eccentric_slope_near_vmax" => c.eccentric_slope_near_vmax,
                "max_eccentric_velocity_force_multiplier" => {
                    c.max_eccentric_velocity_force_multiplier
                }
                "concentric_curviness" => c.concentric_curviness,
                "eccentric_curviness" => c.eccentric_curviness,
                _ => None,
            }),
        })
    }

    fn flag(&mut self, name: &'static str, default: bool) -> Result<bool, Self::Error> {
        Ok(match name {
            "ignore_tendon_compliance" => self.table.ignore_tendon_compliance,
            _ => None,
        }
        .unwrap_or(default))
    }
}

/// Writes `[<table>.physiology]` with every property of `spec` (f_iso is the muscle's
/// `max_force`, written with the muscle).
pub(crate) fn write(out: &mut String, table: &str, spec: &PhysiologySpec, num: fn(f64) -> String) {
    let p = &spec.properties;
    let _ = writeln!(out, "\n[{table}.physiology]");
    let _ = writeln!(out, "class = \"{}\"", spec.class.opensim_name());
    let mut kv = |k: &str, v: f64| {
        let _ = writeln!(out, "{k} = {}", num(v));
    };
    kv("optimal_fiber_length", p.optimal_fiber_length);
    kv("tendon_slack_length", p.tendon_slack_length);
    kv("pennation_angle_at_optimal", p.pennation_angle_at_optimal);
    kv("max_contraction_velocity", p.max_contraction_velocity);
    let curves = match &spec.class {
        MuscleClass::Thelen2003 {
            curves,
            maximum_pennation_angle,
            fmax_tendon_strain,
            fmax_muscle_strain,
            kshape_passive,
        } => {
            kv("maximum_pennation_angle", *maximum_pennation_angle);
            kv("KshapeActive", curves.kshape_active);
            kv("Af", curves.af);
            kv("Flen", curves.flen);
            kv(
                "fv_linear_extrap_threshold",
                curves.fv_linear_extrap_threshold,
            );
            kv("FmaxTendonStrain", *fmax_tendon_strain);
            kv("FmaxMuscleStrain", *fmax_muscle_strain);
            kv("KshapePassive", *kshape_passive);
            None
        }
        MuscleClass::Millard2012Equilibrium {
            active_force_length,
            force_velocity,
            maximum_pennation_angle,
            fiber_damping,
            ignore_tendon_compliance,
        } => {
            kv("maximum_pennation_angle", *maximum_pennation_angle);
            kv("fiber_damping", *fiber_damping);
            let _ = writeln!(out, "ignore_tendon_compliance = {ignore_tendon_compliance}");
            Some((active_force_length, force_velocity))
        }
        MuscleClass::Millard2012Acceleration {
            active_force_length,
            force_velocity,
            fiber_damping,
        } => {
            kv("fiber_damping", *fiber_damping);
            Some((active_force_length, force_velocity))
        }
        MuscleClass::DeGrooteFregly2016 {
            active_force_width_scale,
            fiber_damping,
            passive_fiber_strain_at_one_norm_force,
            tendon_strain_at_one_norm_force,
        } => {
            kv("active_force_width_scale", *active_force_width_scale);
            kv("fiber_damping", *fiber_damping);
            kv(
                "passive_fiber_strain_at_one_norm_force",
                *passive_fiber_strain_at_one_norm_force,
            );
            kv(
                "tendon_strain_at_one_norm_force",
                *tendon_strain_at_one_norm_force,
            );
            None
        }
    };
    if let Some((fl, fv)) = curves {
        let _ = writeln!(out, "\n[{table}.physiology.active_force_length]");
        for (k, v) in [
            (
                "min_norm_active_fiber_length",
                fl.min_norm_active_fiber_length,
            ),
            (
                "transition_norm_fiber_length",
                fl.transition_norm_fiber_length,
            ),
            (
                "max_norm_active_fiber_length",
                fl.max_norm_active_fiber_length,
            ),
            ("shallow_ascending_slope", fl.shallow_ascending_slope),
            ("minimum_value", fl.minimum_value),
        ] {
            let _ = writeln!(out, "{k} = {}", num(v));
        }
        let _ = writeln!(out, "\n[{table}.physiology.force_velocity]");
        for (k, v) in [
            ("concentric_slope_at_vmax", fv.concentric_slope_at_vmax),
            ("concentric_slope_near_vmax", fv.concentric_slope_near_vmax),
            ("isometric_slope", fv.isometric_slope),
            ("eccentric_slope_at_vmax", fv.eccentric_slope_at_vmax),
            ("eccentric_slope_near_vmax", fv.eccentric_slope_near_vmax),
            (
                "max_eccentric_velocity_force_multiplier",
                fv.max_eccentric_velocity_force_multiplier,
            ),
            ("concentric_curviness", fv.concentric_curviness),
            ("eccentric_curviness", fv.eccentric_curviness),
        ] {
            let _ = writeln!(out, "{k} = {}", num(v));
        }
    }
}
