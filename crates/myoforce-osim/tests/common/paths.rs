//! The muscle-path comparisons' common setup: a model of ../shared/data converted, and
//! OpenSim's table of its muscle lengths (`<muscle>_length`) and moment arms at the poses of
//! the table's rows.
#![allow(dead_code)]

use myoforce::{kinematics, muscles, Model, Workspace};
use myoforce_io::storage::Storage;
use myoforce_osim::{load_model, ConversionOptions};

/// A converted model and OpenSim's path table of it.
pub struct PathCase {
    pub model: Model,
    pub reference: Storage,
    /// the muscles the table has a length column of
    pub muscle_names: Vec<String>,
}

/// The model `osim` (under the shared data folder) and OpenSim's table `reference`, `None`
/// with a printed message where either is absent.
pub fn path_case(reference: &str, osim: &str) -> Option<PathCase> {
    let (root, path) = super::data_and_reference(reference)?;
    let reference = Storage::read(&path).unwrap();
    let (builder, _, _) = load_model(&root.join(osim), &ConversionOptions::default()).unwrap();
    let model = builder.build().unwrap();
    let muscle_names = reference
        .labels
        .iter()
        .filter_map(|l| l.strip_suffix("_length").map(str::to_string))
        .collect();
    Some(PathCase {
        model,
        reference,
        muscle_names,
    })
}

impl PathCase {
    /// A workspace for the model and a buffer of one moment arm per actuator.
    pub fn workspace(&self) -> (Workspace, Vec<f64>) {
        (
            Workspace::new(&self.model),
            vec![0.0; self.model.n_actuators()],
        )
    }

    /// The pose of the table's row `row` at rest (coordinates it lacks at 0), its kinematics
    /// and muscle paths computed into `ws`.
    pub fn pose(&self, ws: &mut Workspace, row: usize) {
        for (c, coord) in self.model.coordinates.iter().enumerate() {
            ws.q[c] = self.reference.column(&coord.name).map_or(0.0, |v| v[row]);
            ws.qd[c] = 0.0;
            ws.qdd[c] = 0.0;
        }
        kinematics::analyse(&self.model, ws).unwrap();
        muscles::columns(&self.model, ws);
    }
}
