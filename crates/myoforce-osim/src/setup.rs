//! The fields of an OpenSim tool setup file (`InverseDynamicsTool`, `AnalyzeTool`) that say
//! what a run used: model, coordinates or states, external loads, time range, coordinate
//! filter, force set files, results directory, and an AnalyzeTool's analyses
//! (StaticOptimization and JointReaction with their settings; any other analysis by its class
//! and name, so that a runner can report it). Paths are resolved relative to the setup file's
//! folder, as OpenSim does.

use crate::xml::{child, elements, name_of, read_text, set_objects, Xml};
use crate::OsimError;
use roxmltree::Node;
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
    /// AnalyzeTool: a states file (instead of coordinates)
    pub states_file: Option<PathBuf>,
    /// AnalyzeTool: a speeds file beside the coordinates
    pub speeds_file: Option<PathBuf>,
    /// where the tool writes its results (`results_directory`, default: the setup's folder)
    pub results_directory: Option<PathBuf>,
    /// InverseDynamicsTool: the generalized forces' file name, in the results directory
    pub output_gen_force_file: Option<String>,
    /// AnalyzeTool: the analyses of its AnalysisSet, in the file's order
    pub analyses: Vec<AnalysisSetup>,
}

/// One analysis of an AnalyzeTool's AnalysisSet.
#[derive(Debug, Clone, PartialEq)]
pub enum AnalysisSetup {
    StaticOptimization(StaticOptimizationSetup),
    JointReaction(JointReactionSetup),
    /// an analysis no runner here does: its class, name and line in the setup file
    Other {
        class: String,
        name: String,
        line: u32,
    },
}

/// What a StaticOptimization's properties say, with OpenSim's defaults where absent.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticOptimizationSetup {
    pub name: String,
    /// `on` (default true)
    pub on: bool,
    /// s (default: unbounded)
    pub start_time: f64,
    pub end_time: f64,
    /// analyse every n-th state (default 1)
    pub step_interval: usize,
    /// default true
    pub use_model_force_set: bool,
    /// the exponent p of sum a^p (default 2)
    pub activation_exponent: f64,
    /// default true
    pub use_muscle_physiology: bool,
    /// OpenSim's optimizer settings, accepted (this solver has its own tolerances)
    pub optimizer_convergence_criterion: Option<f64>,
    pub optimizer_max_iterations: Option<f64>,
}

/// What a JointReaction's properties say, with OpenSim's defaults where absent.
#[derive(Debug, Clone, PartialEq)]
pub struct JointReactionSetup {
    pub name: String,
    pub on: bool,
    pub start_time: f64,
    pub end_time: f64,
    pub step_interval: usize,
    /// actuator forces to apply (a Static Optimization's `_force.sto`), relative to the setup
    pub forces_file: Option<PathBuf>,
    /// joint names, or `ALL` (default)
    pub joint_names: Vec<String>,
    /// `child` (default) or `parent`: one entry for all joints or one per joint
    pub apply_on_bodies: Vec<String>,
    /// `ground` (default), `child`, `parent` or a body's name: one entry or one per joint
    pub express_in_frame: Vec<String>,
}

/// The tool a setup file holds (`InverseKinematicsTool`, `ScaleTool`, `AnalyzeTool`, ...): its
/// first element under `OpenSimDocument`.
pub fn tool_name(path: &Path) -> Result<String, OsimError> {
    let text = read_text(path)?;
    let xml = Xml::parse(&text, path)?;
    let root = xml.doc.root_element();
    let tool = if root.tag_name().name() == "OpenSimDocument" {
        elements(root).next().unwrap_or(root)
    } else {
        root
    };
    Ok(tool.tag_name().name().to_string())
}

/// Reads a setup file.
pub fn read_tool_setup(path: &Path) -> Result<ToolSetup, OsimError> {
    let text = read_text(path)?;
    parse_tool_setup(&text, path)
}

/// Parses setup text; `path` names it in errors and its relative paths are relative to its
/// folder.
pub fn parse_tool_setup(text: &str, path: &Path) -> Result<ToolSetup, OsimError> {
    let xml = Xml::parse(text, path)?;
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
        states_file: file("states_file"),
        speeds_file: file("speeds_file"),
        results_directory: file("results_directory"),
        output_gen_force_file: xml
            .text(tool, "output_gen_force_file")
            .filter(|t| !t.is_empty() && *t != "Unassigned")
            .map(|t| t.to_string()),
        analyses: set_objects(tool, "AnalysisSet")
            .into_iter()
            .map(|a| analysis(&xml, a, &dir))
            .collect::<Result<_, _>>()?,
    })
}

/// The words of child `tag` (whitespace separated; empty when absent).
fn words(xml: &Xml, node: Node, tag: &str) -> Vec<String> {
    xml.text(node, tag)
        .unwrap_or("")
        .split_whitespace()
        .map(|s| s.to_string())
        .collect()
}

/// An analysis's time window and step: OpenSim's defaults (unbounded, every state).
fn window(xml: &Xml, a: Node) -> Result<(f64, f64, usize), OsimError> {
    let start = xml.opt_f64(a, "start_time")?.unwrap_or(f64::NEG_INFINITY);
    let end = xml.opt_f64(a, "end_time")?.unwrap_or(f64::INFINITY);
    let step = xml.opt_f64(a, "step_interval")?.unwrap_or(1.0);
    if !(step >= 1.0 && step.fract() == 0.0) {
        // OpenSim clamps values below 1 to 1
        if step < 1.0 {
            return Ok((start, end, 1));
        }
        return Err(xml.err(
            a,
            format!("<step_interval> is {step}; give a whole number of states"),
        ));
    }
    Ok((start, end, step as usize))
}

fn analysis(xml: &Xml, a: Node, dir: &Path) -> Result<AnalysisSetup, OsimError> {
    let name = name_of(a).to_string();
    let on = xml.bool_or(a, "on", true)?;
    Ok(match a.tag_name().name() {
        "StaticOptimization" => {
            let (start_time, end_time, step_interval) = window(xml, a)?;
            AnalysisSetup::StaticOptimization(StaticOptimizationSetup {
                name,
                on,
                start_time,
                end_time,
                step_interval,
                use_model_force_set: xml.bool_or(a, "use_model_force_set", true)?,
                activation_exponent: xml.opt_f64(a, "activation_exponent")?.unwrap_or(2.0),
                use_muscle_physiology: xml.bool_or(a, "use_muscle_physiology", true)?,
                optimizer_convergence_criterion: xml
                    .opt_f64(a, "optimizer_convergence_criterion")?,
                optimizer_max_iterations: xml.opt_f64(a, "optimizer_max_iterations")?,
            })
        }
        "JointReaction" => {
            let (start_time, end_time, step_interval) = window(xml, a)?;
            let or = |v: Vec<String>, d: &str| if v.is_empty() { vec![d.to_string()] } else { v };
            AnalysisSetup::JointReaction(JointReactionSetup {
                name,
                on,
                start_time,
                end_time,
                step_interval,
                forces_file: xml
                    .text(a, "forces_file")
                    .filter(|t| !t.is_empty() && *t != "Unassigned")
                    .map(|t| dir.join(t.replace('\\', "/"))),
                joint_names: or(words(xml, a, "joint_names"), "ALL"),
                apply_on_bodies: or(words(xml, a, "apply_on_bodies"), "child"),
                express_in_frame: or(words(xml, a, "express_in_frame"), "ground"),
            })
        }
        class => AnalysisSetup::Other {
            class: class.to_string(),
            name,
            line: xml.line(a),
        },
    })
}
