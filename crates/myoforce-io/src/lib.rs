//! File formats of myoforce, apart from the engine: the project's TOML model format, OpenSim
//! Storage files (`.sto`, `.mot`) for motions, loads and results, and the result files of a
//! run (`joint_reactions.sto`, `generalized_forces.sto`, `summary.json`).

pub mod builtin;
pub mod c3d;
pub mod csv_table;
pub mod force_plates;
pub mod grf;
pub mod markers;
pub mod model_toml;
pub mod motion;
pub mod results;
pub mod results_folder;
pub mod storage;
pub mod trc;
mod wrap_toml;
