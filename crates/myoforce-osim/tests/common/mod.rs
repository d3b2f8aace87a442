//! Where the tests find their inputs: ../shared/data in place, and OpenSim 4.6's results made
//! on this machine by `tools/opensim_references.py` (into `target/opensim-references`, or the
//! folder in MYOFORCE_OPENSIM_REFERENCES).

use std::path::{Path, PathBuf};

pub mod paths;

/// The shared data folder and OpenSim's result `name`, or `None` (with a printed message
/// saying what is missing) where either is absent.
pub fn data_and_reference(name: &str) -> Option<(PathBuf, PathBuf)> {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = here.join("../../../shared/data");
    let path = references().join(name);
    if !root.is_dir() || !path.exists() {
        println!(
            "SKIPPED: needs {} and OpenSim 4.6's {} (run `python3 tools/opensim_references.py` with `pip install opensim numpy`)",
            root.display(),
            path.display()
        );
        return None;
    }
    Some((root, path))
}

/// The folder of OpenSim's results made on this machine.
pub fn references() -> PathBuf {
    std::env::var_os("MYOFORCE_OPENSIM_REFERENCES")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/opensim-references")
        })
}

/// The shared data folder, or `None` (with a printed message) where it is absent.
#[allow(dead_code)]
pub fn data_root() -> Option<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data");
    if root.is_dir() {
        Some(root)
    } else {
        println!("SKIPPED: {} is absent", root.display());
        None
    }
}
