//! A muscle's physiology parameters from its .osim element, with OpenSim 4.6's defaults for
//! what the file leaves out (`myoforce::physiology::opensim_properties`), for the muscle
//! classes whose Static Optimization strength myoforce computes (myoforce::physiology).

use crate::xml::{child, Xml};
use crate::OsimError;
use myoforce::physiology::opensim_properties::{Part, PropertySource};
use myoforce::physiology::PhysiologySpec;
use roxmltree::Node;

/// The physiology of muscle element `f` of class `type_name`; `None` for classes without it.
pub fn read(xml: &Xml, f: Node, type_name: &str) -> Result<Option<PhysiologySpec>, OsimError> {
    PhysiologySpec::from_opensim(type_name, &mut Element { xml, muscle: f })
}

/// A muscle element and its curve children.
struct Element<'x, 'a, 'input> {
    xml: &'x Xml<'input>,
    muscle: Node<'a, 'input>,
}

impl PropertySource for Element<'_, '_, '_> {
    type Error = OsimError;

    fn number(&mut self, part: Part, name: &'static str) -> Result<Option<f64>, OsimError> {
        let node = match part {
            Part::Muscle => Some(self.muscle),
            Part::ActiveForceLengthCurve => child(self.muscle, "ActiveForceLengthCurve"),
            Part::ForceVelocityCurve => child(self.muscle, "ForceVelocityCurve"),
        };
        match node {
            Some(node) => self.xml.opt_f64(node, name),
            None => Ok(None),
        }
    }

    fn flag(&mut self, name: &'static str, default: bool) -> Result<bool, OsimError> {
        self.xml.bool_or(self.muscle, name, default)
    }
}
