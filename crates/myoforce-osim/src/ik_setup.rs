//! OpenSim's InverseKinematicsTool setup file and its `IKTaskSet` (also the task set of
//! ScaleTool's MarkerPlacer): which markers and coordinates to track, with what weights, over
//! which time range, into which files. Paths are relative to the setup file's folder, as
//! OpenSim reads them.

use crate::xml::{child, elements, name_of, read_text, set_objects, Xml};
use crate::OsimError;
use roxmltree::Node;
use std::path::{Path, PathBuf};

/// Where a coordinate task's target comes from (OpenSim's `value_type`).
#[derive(Debug, Clone, PartialEq)]
pub enum CoordinateValue {
    /// the coordinate's default value in the model
    Default,
    /// rad or m, as written (OpenSim takes the task's `value` in the model's units: radians)
    Manual(f64),
    /// the setup's coordinate file, the column of the coordinate's name (`ik::coordinate_targets`)
    FromFile,
}

/// One task of an `IKTaskSet`.
#[derive(Debug, Clone, PartialEq)]
pub enum IkTask {
    Marker {
        name: String,
        weight: f64,
        line: u32,
    },
    Coordinate {
        name: String,
        weight: f64,
        value: CoordinateValue,
        line: u32,
    },
}

/// An InverseKinematicsTool setup.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSetup {
    pub source: PathBuf,
    /// the tool's name: OpenSim names the marker error file `NAME_ik_marker_errors.sto`
    pub name: String,
    pub model_file: Option<PathBuf>,
    pub marker_file: Option<PathBuf>,
    pub coordinate_file: Option<PathBuf>,
    /// s
    pub time_range: Option<[f64; 2]>,
    pub results_directory: PathBuf,
    pub output_motion_file: Option<PathBuf>,
    pub report_errors: bool,
    pub report_marker_locations: bool,
    /// `None`: infinite (constraints enforced exactly)
    pub constraint_weight: Option<f64>,
    pub accuracy: f64,
    /// the applied tasks, in the file's order
    pub tasks: Vec<IkTask>,
}

/// The applied tasks of the `IKTaskSet` under `node` (tasks with `<apply>false</apply>` are
/// left out, as OpenSim does).
pub fn read_task_set(xml: &Xml, node: Node) -> Result<Vec<IkTask>, OsimError> {
    let mut out = Vec::new();
    for t in set_objects(node, "IKTaskSet") {
        if !xml.bool_or(t, "apply", true)? {
            continue;
        }
        let name = name_of(t).trim().to_string();
        if name.is_empty() {
            return Err(xml.err(t, "a task needs the name of its marker or coordinate"));
        }
        let weight = xml.opt_f64(t, "weight")?.unwrap_or(1.0);
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(xml.err(
                t,
                format!("weight {weight} must be finite and not negative"),
            ));
        }
        let line = xml.line(t);
        match t.tag_name().name() {
            "IKMarkerTask" => out.push(IkTask::Marker { name, weight, line }),
            "IKCoordinateTask" => {
                let kind = xml.text(t, "value_type").unwrap_or("default_value");
                let value = match kind {
                    "default_value" => CoordinateValue::Default,
                    "manual_value" => CoordinateValue::Manual(xml.opt_f64(t, "value")?.unwrap_or(0.0)),
                    "from_file" => CoordinateValue::FromFile,
                    other => {
                        return Err(xml.err(
                            t,
                            format!("value_type '{other}' is not one of default_value, manual_value, from_file"),
                        ))
                    }
                };
                out.push(IkTask::Coordinate {
                    name,
                    weight,
                    value,
                    line,
                });
            }
            other => {
                return Err(xml.err(
                    t,
                    format!("'{other}' is not an IK task (IKMarkerTask, IKCoordinateTask)"),
                ))
            }
        }
    }
    Ok(out)
}

/// A file property relative to `dir`; empty and `Unassigned` are none.
pub(crate) fn file_of(xml: &Xml, node: Node, tag: &str, dir: &Path) -> Option<PathBuf> {
    xml.text(node, tag)
        .map(str::trim)
        .filter(|t| !t.is_empty() && *t != "Unassigned")
        .map(|t| dir.join(t.replace('\\', "/")))
}

/// The tool element of a setup file, checked to be `tag`.
pub(crate) fn tool_node<'a, 'i>(xml: &'a Xml<'i>, tag: &str) -> Result<Node<'a, 'i>, OsimError> {
    let root = xml.doc.root_element();
    let tool = if root.tag_name().name() == "OpenSimDocument" {
        elements(root).next().unwrap_or(root)
    } else {
        root
    };
    if tool.tag_name().name() != tag {
        return Err(xml.err(
            tool,
            format!(
                "is not an <{tag}> setup (the file holds <{}>)",
                tool.tag_name().name()
            ),
        ));
    }
    Ok(tool)
}

/// Reads an InverseKinematicsTool setup file.
pub fn read_ik_setup(path: &Path) -> Result<IkSetup, OsimError> {
    let text = read_text(path)?;
    parse_ik_setup(&text, path)
}

/// Parses InverseKinematicsTool setup text; `path` names it in errors and its relative
/// paths are relative to its folder.
pub fn parse_ik_setup(text: &str, path: &Path) -> Result<IkSetup, OsimError> {
    let xml = Xml::parse(text, path)?;
    let tool = tool_node(&xml, "InverseKinematicsTool")?;
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let time_range = match xml.numbers(tool, "time_range")? {
        Some(v) if v.len() == 2 => Some([v[0], v[1]]),
        Some(_) => return Err(xml.err(tool, "time_range needs two numbers: start and end (s)")),
        None => None,
    };
    let constraint_weight = match xml.text(tool, "constraint_weight") {
        None => None,
        Some(_) => xml
            .opt_f64(tool, "constraint_weight")?
            .filter(|w| w.is_finite()),
    };
    let results_directory = match xml.text(tool, "results_directory").map(str::trim) {
        Some(d) if !d.is_empty() => dir.join(d),
        _ => dir.clone(),
    };
    Ok(IkSetup {
        source: path.to_path_buf(),
        name: name_of(tool).to_string(),
        model_file: file_of(&xml, tool, "model_file", &dir),
        marker_file: file_of(&xml, tool, "marker_file", &dir),
        coordinate_file: file_of(&xml, tool, "coordinate_file", &dir),
        time_range,
        results_directory,
        output_motion_file: file_of(&xml, tool, "output_motion_file", &dir),
        report_errors: xml.bool_or(tool, "report_errors", true)?,
        report_marker_locations: xml.bool_or(tool, "report_marker_locations", false)?,
        constraint_weight,
        accuracy: xml.opt_f64(tool, "accuracy")?.unwrap_or(1e-5),
        tasks: match child(tool, "IKTaskSet") {
            Some(_) => read_task_set(&xml, tool)?,
            None => Vec::new(),
        },
    })
}

/// The applied tasks of a file holding an `IKTaskSet`: an IK setup, a ScaleTool setup's
/// MarkerPlacer, or `<OpenSimDocument><IKTaskSet>`.
pub fn read_task_set_file(path: &Path) -> Result<Vec<IkTask>, OsimError> {
    let text = read_text(path)?;
    parse_task_set_file(&text, path)
}

/// Parses the text of a file holding an `IKTaskSet`; `path` names it in errors.
pub fn parse_task_set_file(text: &str, path: &Path) -> Result<Vec<IkTask>, OsimError> {
    let xml = Xml::parse(text, path)?;
    let root = xml.doc.root_element();
    for node in root.descendants().filter(|n| n.is_element()) {
        if child(node, "IKTaskSet").is_some() {
            return read_task_set(&xml, node);
        }
    }
    if root.tag_name().name() == "IKTaskSet" {
        if let Some(doc) = root.parent() {
            return read_task_set(&xml, doc);
        }
    }
    Err(xml.err(
        root,
        "has no <IKTaskSet>; give a file with the markers' and coordinates' weights (IKMarkerTask, IKCoordinateTask)",
    ))
}
