//! OpenSim's ScaleTool setup file: the subject's mass, the generic model and marker set
//! (GenericModelMaker), the measurements, manual scales and their order (ModelScaler) and the
//! marker placement (MarkerPlacer). Paths are relative to the setup file's folder.

use crate::ik_setup::{file_of, read_task_set, tool_node, IkTask};
use crate::xml::{child, name_of, read_text, set_objects, Xml};
use crate::OsimError;
use std::path::{Path, PathBuf};

/// One measurement: its marker pairs and the bodies and axes it scales.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    pub name: String,
    pub marker_pairs: Vec<[String; 2]>,
    /// (body, axes 0..3 it scales)
    pub bodies: Vec<(String, Vec<usize>)>,
    pub line: u32,
}

/// A manual scale: the body and its factors along x, y, z.
#[derive(Debug, Clone, PartialEq)]
pub struct ManualScale {
    pub body: String,
    pub factors: [f64; 3],
}

/// The scaling step (OpenSim's ModelScaler).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelScalerSetup {
    pub apply: bool,
    /// `measurements` and `manualScale`, in order
    pub order: Vec<String>,
    pub measurements: Vec<Measurement>,
    pub manual: Vec<ManualScale>,
    pub marker_file: Option<PathBuf>,
    pub time_range: Option<[f64; 2]>,
    pub preserve_mass_distribution: bool,
    pub output_model_file: Option<PathBuf>,
    pub output_scale_file: Option<PathBuf>,
}

/// The marker placement step (OpenSim's MarkerPlacer).
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerPlacerSetup {
    pub apply: bool,
    pub tasks: Vec<IkTask>,
    pub marker_file: Option<PathBuf>,
    /// the targets of the tasks with `value_type` `from_file` (at the time range's start)
    pub coordinate_file: Option<PathBuf>,
    pub time_range: Option<[f64; 2]>,
    pub output_model_file: Option<PathBuf>,
    pub output_marker_file: Option<PathBuf>,
    pub output_motion_file: Option<PathBuf>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ScaleSetup {
    pub source: PathBuf,
    pub name: String,
    /// kg; not positive: keep the model's total mass
    pub mass: f64,
    pub model_file: Option<PathBuf>,
    pub marker_set_file: Option<PathBuf>,
    pub scaler: Option<ModelScalerSetup>,
    pub placer: Option<MarkerPlacerSetup>,
}

fn time_range(xml: &Xml, node: roxmltree::Node) -> Result<Option<[f64; 2]>, OsimError> {
    match xml.numbers(node, "time_range")? {
        Some(v) if v.len() == 2 => Ok(Some([v[0], v[1]])),
        Some(_) => Err(xml.err(node, "time_range needs two numbers: start and end (s)")),
        None => Ok(None),
    }
}

fn axes(xml: &Xml, node: roxmltree::Node) -> Result<Vec<usize>, OsimError> {
    let mut out = Vec::new();
    for a in xml.text(node, "axes").unwrap_or("").split_whitespace() {
        out.push(match a {
            "x" | "X" => 0,
            "y" | "Y" => 1,
            "z" | "Z" => 2,
            other => return Err(xml.err(node, format!("axis '{other}' is not X, Y or Z"))),
        });
    }
    Ok(out)
}

fn measurement(xml: &Xml, m: roxmltree::Node) -> Result<Measurement, OsimError> {
    let mut marker_pairs = Vec::new();
    for p in set_objects(m, "MarkerPairSet") {
        let names: Vec<&str> = xml
            .text(p, "markers")
            .unwrap_or("")
            .split_whitespace()
            .collect();
        if names.len() != 2 {
            return Err(xml.err(
                p,
                format!("a marker pair names two markers, not {}", names.len()),
            ));
        }
        marker_pairs.push([names[0].to_string(), names[1].to_string()]);
    }
    let mut bodies = Vec::new();
    for b in set_objects(m, "BodyScaleSet") {
        bodies.push((name_of(b).trim().to_string(), axes(xml, b)?));
    }
    Ok(Measurement {
        name: name_of(m).to_string(),
        marker_pairs,
        bodies,
        line: xml.line(m),
    })
}

/// Reads a ScaleTool setup file.
pub fn read_scale_setup(path: &Path) -> Result<ScaleSetup, OsimError> {
    let text = read_text(path)?;
    parse_scale_setup(&text, path)
}

/// Parses ScaleTool setup text; `path` names it in errors and its relative paths are
/// relative to its folder.
pub fn parse_scale_setup(text: &str, path: &Path) -> Result<ScaleSetup, OsimError> {
    let xml = Xml::parse(text, path)?;
    let tool = tool_node(&xml, "ScaleTool")?;
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let (model_file, marker_set_file) = match child(tool, "GenericModelMaker") {
        Some(g) => (
            file_of(&xml, g, "model_file", &dir),
            file_of(&xml, g, "marker_set_file", &dir),
        ),
        None => (None, None),
    };
    let scaler = match child(tool, "ModelScaler") {
        None => None,
        Some(s) => {
            let mut measurements = Vec::new();
            for m in set_objects(s, "MeasurementSet") {
                if xml.bool_or(m, "apply", true)? {
                    measurements.push(measurement(&xml, m)?);
                }
            }
            let mut manual = Vec::new();
            for sc in set_objects(s, "ScaleSet") {
                if !xml.bool_or(sc, "apply", true)? {
                    continue;
                }
                let f = xml.numbers(sc, "scales")?.unwrap_or_default();
                if f.len() != 3 {
                    return Err(xml.err(sc, "<scales> needs three factors (x, y, z)"));
                }
                manual.push(ManualScale {
                    body: xml.text(sc, "segment").unwrap_or("").trim().to_string(),
                    factors: [f[0], f[1], f[2]],
                });
            }
            let order: Vec<String> = xml
                .text(s, "scaling_order")
                .unwrap_or("measurements")
                .split_whitespace()
                .map(str::to_string)
                .collect();
            for o in &order {
                if o != "measurements" && o != "manualScale" {
                    return Err(xml.err(
                        s,
                        format!("scaling_order '{o}' is not 'measurements' or 'manualScale'"),
                    ));
                }
            }
            Some(ModelScalerSetup {
                apply: xml.bool_or(s, "apply", true)?,
                order,
                measurements,
                manual,
                marker_file: file_of(&xml, s, "marker_file", &dir),
                time_range: time_range(&xml, s)?,
                preserve_mass_distribution: xml.bool_or(s, "preserve_mass_distribution", false)?,
                output_model_file: file_of(&xml, s, "output_model_file", &dir),
                output_scale_file: file_of(&xml, s, "output_scale_file", &dir),
            })
        }
    };
    let placer = match child(tool, "MarkerPlacer") {
        None => None,
        Some(p) => Some(MarkerPlacerSetup {
            apply: xml.bool_or(p, "apply", true)?,
            tasks: read_task_set(&xml, p)?,
            marker_file: file_of(&xml, p, "marker_file", &dir),
            coordinate_file: file_of(&xml, p, "coordinate_file", &dir),
            time_range: time_range(&xml, p)?,
            output_model_file: file_of(&xml, p, "output_model_file", &dir),
            output_marker_file: file_of(&xml, p, "output_marker_file", &dir),
            output_motion_file: file_of(&xml, p, "output_motion_file", &dir),
        }),
    };
    Ok(ScaleSetup {
        source: path.to_path_buf(),
        name: name_of(tool).to_string(),
        mass: xml.opt_f64(tool, "mass")?.unwrap_or(-1.0),
        model_file,
        marker_set_file,
        scaler,
        placer,
    })
}
