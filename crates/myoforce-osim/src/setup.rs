//! The fields of an OpenSim tool setup file (`InverseDynamicsTool`, `AnalyzeTool`) that say
//! what a run used: model, coordinates, external loads, time range, coordinate filter. Paths
//! are resolved relative to the setup file's folder, as OpenSim does.

use crate::xml::{child, elements, name_of, read_text, Xml};
use crate::OsimError;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, PartialEq)]
pub struct ToolSetup {
    pub source: PathBuf,
    /// `InverseDynamicsTool`, `AnalyzeTool`, ...
    pub tool: String,
    pub name: String,
    pub model_file: Option<PathBuf>,
    pub coordinates_file: Option<PathBuf>,
    pub external_loads_file: Option<PathBuf>,
    /// s: `time_range`, or `initial_time` and `final_time`
    pub time_range: Option<[f64; 2]>,
    /// Hz; `None` when the file gives a negative value (no filter)
    pub lowpass_cutoff_hz: Option<f64>,
    pub forces_to_exclude: Vec<String>,
    /// AnalyzeTool: analyse every n-th frame
    pub step_interval: Option<usize>,
    pub force_set_files: Vec<PathBuf>,
    pub replace_force_set: Option<bool>,
}

/// Reads a setup file.
pub fn read_tool_setup(path: &Path) -> Result<ToolSetup, OsimError> {
    let text = read_text(path)?;
    let xml = Xml::parse(&text, path)?;
    let root = xml.doc.root_element();
    let tool = if root.tag_name().name() == "OpenSimDocument" {
        elements(root).next().ok_or_else(|| {
            xml.err(
                root,
                "is empty; a setup file holds one tool, e.g. <InverseDynamicsTool>",
            )
        })?
    } else {
        root
    };
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let file = |tag: &str| {
        xml.text(tool, tag)
            .filter(|t| !t.is_empty() && *t != "Unassigned")
            .map(|t| dir.join(t.replace('\\', "/")))
    };
    let time_range = match xml.numbers(tool, "time_range")? {
        Some(v) if v.len() == 2 => Some([v[0], v[1]]),
        _ => match (
            xml.opt_f64(tool, "initial_time")?,
            xml.opt_f64(tool, "final_time")?,
        ) {
            (Some(a), Some(b)) => Some([a, b]),
            _ => None,
        },
    };
    let lowpass_cutoff_hz = xml
        .opt_f64(tool, "lowpass_cutoff_frequency_for_coordinates")?
        .filter(|v| *v >= 0.0);
    let force_set_files = xml
        .text(tool, "force_set_files")
        .unwrap_or("")
        .split_whitespace()
        .map(|t| dir.join(t))
        .collect();
    let replace_force_set = match child(tool, "replace_force_set") {
        Some(_) => Some(xml.bool_or(tool, "replace_force_set", false)?),
        None => None,
    };
    Ok(ToolSetup {
        source: path.to_path_buf(),
        tool: tool.tag_name().name().to_string(),
        name: name_of(tool).to_string(),
        model_file: file("model_file"),
        coordinates_file: file("coordinates_file"),
        external_loads_file: file("external_loads_file"),
        time_range,
        lowpass_cutoff_hz,
        forces_to_exclude: xml
            .text(tool, "forces_to_exclude")
            .unwrap_or("")
            .split_whitespace()
            .map(|s| s.to_string())
            .collect(),
        step_interval: xml
            .opt_f64(tool, "step_interval")?
            .map(|v| v.max(1.0) as usize),
        force_set_files,
        replace_force_set,
    })
}
