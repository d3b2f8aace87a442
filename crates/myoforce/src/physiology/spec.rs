//! A muscle's physiology as a file gives it: the properties every muscle has and its class's
//! curve parameters (OpenSim's property names in the docs).

use super::millard::{ActiveForceLengthParams, ForceVelocityParams};
use super::thelen::Thelen2003Curves;

/// The properties every muscle class shares (OpenSim's Muscle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MuscleProperties {
    /// N, `max_isometric_force`
    pub max_isometric_force: f64,
    /// m, `optimal_fiber_length`
    pub optimal_fiber_length: f64,
    /// m, `tendon_slack_length`
    pub tendon_slack_length: f64,
    /// rad, `pennation_angle_at_optimal`
    pub pennation_angle_at_optimal: f64,
    /// optimal fiber lengths per second, `max_contraction_velocity`
    pub max_contraction_velocity: f64,
}

/// A muscle class and the parameters of its curves (OpenSim's property names in the docs).
#[derive(Debug, Clone, PartialEq)]
pub enum MuscleClass {
    Thelen2003 {
        curves: Thelen2003Curves,
        /// rad, `maximum_pennation_angle` (acos 0.1)
        maximum_pennation_angle: f64,
        /// passive and tendon properties, kept for the files; not part of the strength:
        /// `FmaxTendonStrain` (0.04), `FmaxMuscleStrain` (0.6), `KshapePassive` (5)
        fmax_tendon_strain: f64,
        fmax_muscle_strain: f64,
        kshape_passive: f64,
    },
    Millard2012Equilibrium {
        active_force_length: ActiveForceLengthParams,
        force_velocity: ForceVelocityParams,
        /// rad, `maximum_pennation_angle` (acos 0.1)
        maximum_pennation_angle: f64,
        /// `fiber_damping` (0.1): a passive force; below 0.001 the model is OpenSim's
        /// classic Hill model, which changes the curves (see [`millard_effective_curves`])
        fiber_damping: f64,
        /// `ignore_tendon_compliance` (false): with `fiber_damping`, selects the curves
        ignore_tendon_compliance: bool,
    },
    /// its pennation model allows angles up to pi/2
    Millard2012Acceleration {
        active_force_length: ActiveForceLengthParams,
        force_velocity: ForceVelocityParams,
        /// `fiber_damping` (0.01): a passive force, not part of the strength
        fiber_damping: f64,
    },
    DeGrooteFregly2016 {
        /// `active_force_width_scale` (1)
        active_force_width_scale: f64,
        /// `fiber_damping` (0): a passive force, not part of the strength
        fiber_damping: f64,
        /// `passive_fiber_strain_at_one_norm_force` (0.6), `tendon_strain_at_one_norm_force`
        /// (0.049): kept for the files, not part of the strength
        passive_fiber_strain_at_one_norm_force: f64,
        tendon_strain_at_one_norm_force: f64,
    },
}

impl MuscleClass {
    /// OpenSim's class name.
    pub fn opensim_name(&self) -> &'static str {
        match self {
            MuscleClass::Thelen2003 { .. } => "Thelen2003Muscle",
            MuscleClass::Millard2012Equilibrium { .. } => "Millard2012EquilibriumMuscle",
            MuscleClass::Millard2012Acceleration { .. } => "Millard2012AccelerationMuscle",
            MuscleClass::DeGrooteFregly2016 { .. } => "DeGrooteFregly2016Muscle",
        }
    }
}

/// A muscle's physiology as a file gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct PhysiologySpec {
    pub properties: MuscleProperties,
    pub class: MuscleClass,
}
