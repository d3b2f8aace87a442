//! OpenSim `ExternalLoads` files: `ExternalForce` entries over a Storage data file, into the
//! engine's [`ExternalLoadSpec`]s.
//!
//! OpenSim's rules, followed as written:
//!
//! - The data file is the `ExternalLoads` element's `datafile`, a path relative to the XML
//!   file's folder; a caller may give another (OpenSim's tools allow it).
//! - An identifier is a column prefix: the force, point and torque are the columns whose labels
//!   begin with `force_identifier`, `point_identifier`, `torque_identifier`, in file order;
//!   there must be exactly three (OpenSim's `Storage::getColumnIndicesForIdentifier`).
//! - The force and the torque are expressed in `force_expressed_in_body`, the point in
//!   `point_expressed_in_body`; a frame that is not a body of the model is taken as ground
//!   (OpenSim warns and does the same). Without a point identifier the force acts at the
//!   applied body's origin.
//! - Identifiers are used as the file writes them, even when they look wrong: the
//!   JointReaction tutorial's `right_foot` takes its torque from `left_foot_torque_` (OpenSim
//!   does the same). The report notes every identifier that two forces share.
//! - A torque identifier whose columns are absent: OpenSim stops; here the load has no free
//!   torque and the report says so.
//!
//! Not converted (and reported): `external_loads_model_kinematics_file` (OpenSim uses it to
//! re-express points given in ground on the applied bodies), disabled forces, and other
//! force types (e.g. `PrescribedForce`).

use crate::convert::Unconverted;
use crate::xml::{child, name_of, read_text, Xml};
use crate::OsimError;
use myoforce::model::ExternalLoadSpec;
use myoforce_io::storage::Storage;
use std::path::{Path, PathBuf};

/// One `ExternalForce` as written.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalForce {
    pub name: String,
    pub applied_to_body: String,
    pub force_expressed_in_body: String,
    pub point_expressed_in_body: String,
    pub force_identifier: String,
    pub point_identifier: String,
    pub torque_identifier: String,
    pub data_source_name: String,
    pub disabled: bool,
    pub line: u32,
}

/// An `ExternalLoads` file as written.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalLoadsFile {
    pub source: PathBuf,
    pub name: String,
    /// the data file, resolved relative to the XML file's folder
    pub datafile: Option<PathBuf>,
    pub forces: Vec<ExternalForce>,
    pub kinematics_file: Option<String>,
    pub kinematics_lowpass_hz: Option<f64>,
    /// other entries, by type and name
    pub others: Vec<(String, String)>,
}

/// What the conversion of an ExternalLoads file left out or did with a caveat: the same
/// report as a model's.
pub type LoadsReport = crate::convert::ConversionReport;

/// Reads an ExternalLoads file (no data yet).
pub fn read_external_loads(path: &Path) -> Result<ExternalLoadsFile, OsimError> {
    let text = read_text(path)?;
    parse_external_loads(&text, path)
}

/// Parses ExternalLoads XML; `path` names it and anchors the data file.
pub fn parse_external_loads(text: &str, path: &Path) -> Result<ExternalLoadsFile, OsimError> {
    let xml = Xml::parse(text, path)?;
    let root = xml.doc.root_element();
    let el = if root.tag_name().name() == "ExternalLoads" {
        root
    } else {
        child(root, "ExternalLoads").ok_or_else(|| {
            xml.err(
                root,
                "has no <ExternalLoads>; is this an OpenSim external loads file? (a model or setup file cannot be used here)",
            )
        })?
    };
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let datafile = xml
        .text(el, "datafile")
        .filter(|t| !t.is_empty() && *t != "Unassigned")
        .map(|t| dir.join(t));
    let mut forces = Vec::new();
    let mut others = Vec::new();
    let entries: Vec<_> = child(el, "objects")
        .map(|o| crate::xml::elements(o).collect())
        .unwrap_or_default();
    for f in entries {
        if f.tag_name().name() != "ExternalForce" {
            others.push((f.tag_name().name().to_string(), name_of(f).to_string()));
            continue;
        }
        let text = |tag: &str| xml.text(f, tag).unwrap_or("").to_string();
        let name = name_of(f).to_string();
        let applied_to_body = text("applied_to_body");
        if applied_to_body.is_empty() {
            return Err(xml.err(
                f,
                "has no <applied_to_body>; name the body the force acts on",
            ));
        }
        let or_ground = |s: String| {
            if s.is_empty() {
                "ground".to_string()
            } else {
                s
            }
        };
        let disabled =
            xml.bool_or(f, "isDisabled", false)? || !xml.bool_or(f, "appliesForce", true)?;
        let ef = ExternalForce {
            name,
            applied_to_body,
            force_expressed_in_body: or_ground(text("force_expressed_in_body")),
            point_expressed_in_body: or_ground(text("point_expressed_in_body")),
            force_identifier: text("force_identifier"),
            point_identifier: text("point_identifier"),
            torque_identifier: text("torque_identifier"),
            data_source_name: text("data_source_name"),
            disabled,
            line: xml.line(f),
        };
        if ef.force_identifier.is_empty() && ef.torque_identifier.is_empty() {
            return Err(xml.err(
                f,
                "has neither <force_identifier> nor <torque_identifier>; name the data columns' prefix",
            ));
        }
        forces.push(ef);
    }
    Ok(ExternalLoadsFile {
        source: path.to_path_buf(),
        name: name_of(el).to_string(),
        datafile,
        forces,
        kinematics_file: xml
            .text(el, "external_loads_model_kinematics_file")
            .filter(|t| !t.is_empty() && *t != "Unassigned")
            .map(|t| t.to_string()),
        kinematics_lowpass_hz: xml.opt_f64(el, "lowpass_cutoff_frequency_for_load_kinematics")?,
        others,
    })
}

/// The columns whose labels begin with `identifier`, in file order (OpenSim's rule).
fn columns<'s>(data: &'s Storage, identifier: &str) -> Vec<(&'s str, &'s [f64])> {
    if identifier.is_empty() {
        return Vec::new();
    }
    data.labels
        .iter()
        .zip(&data.columns)
        .filter(|(l, _)| l.starts_with(identifier))
        .map(|(l, c)| (l.as_str(), c.as_slice()))
        .collect()
}

/// An error in an `<ExternalForce>` of `file`, at its line.
fn force_error(file: &ExternalLoadsFile, f: &ExternalForce, problem: String) -> OsimError {
    OsimError::Element {
        path: file.source.clone(),
        line: f.line,
        element: format!("<ExternalForce name=\"{}\">", f.name),
        problem,
    }
}

/// The loads of a file over a data table, for a model with bodies `bodies`.
pub fn external_load_specs(
    file: &ExternalLoadsFile,
    data: &Storage,
    data_name: &str,
    bodies: &[String],
) -> Result<(Vec<ExternalLoadSpec>, LoadsReport), OsimError> {
    let mut report = unread_parts_report(file, data);
    let mut out = Vec::new();
    for f in &file.forces {
        if f.disabled {
            report.unconverted.push(Unconverted {
                component: format!("ExternalForce '{}'", f.name),
                reason: "disabled in the file".into(),
            });
            continue;
        }
        out.push(force_spec(file, f, data, data_name, bodies, &mut report)?);
    }
    note_shared_identifiers(file, &mut report);
    Ok((out, report))
}

/// The report of a loads file before its forces: the data's warnings, and the parts of the
/// file not read (the load kinematics file, elements other than ExternalForce).
fn unread_parts_report(file: &ExternalLoadsFile, data: &Storage) -> LoadsReport {
    let mut report = LoadsReport {
        source: file.source.display().to_string(),
        notes: data.warnings.clone(),
        ..Default::default()
    };
    if let Some(k) = &file.kinematics_file {
        report.unconverted.push(Unconverted {
            component: format!("external_loads_model_kinematics_file '{k}'"),
            reason: "OpenSim re-expresses points given in ground on the applied bodies with these kinematics; here points stay as the data give them".into(),
        });
    }
    for (t, n) in &file.others {
        report.unconverted.push(Unconverted {
            component: format!("{t} '{n}'"),
            reason: "only ExternalForce entries are read".into(),
        });
    }
    report
}

/// One enabled `<ExternalForce>` over the data: its bodies checked against the model's, its
/// force, point and torque columns read (three each), notes on what OpenSim assumes.
fn force_spec(
    file: &ExternalLoadsFile,
    f: &ExternalForce,
    data: &Storage,
    data_name: &str,
    bodies: &[String],
    report: &mut LoadsReport,
) -> Result<ExternalLoadSpec, OsimError> {
    let known = |b: &str| b == "ground" || bodies.iter().any(|x| x == b);
    if !bodies.iter().any(|x| x == &f.applied_to_body) {
        return Err(force_error(
            file,
            f,
            format!(
                "applied_to_body '{}' is not a body of the model (bodies: {})",
                f.applied_to_body,
                bodies.join(", ")
            ),
        ));
    }
    // OpenSim warns and takes ground for a frame it cannot find; a force read in the
    // wrong frame changes every result, so an unknown one is an error here
    if !known(&f.force_expressed_in_body) {
        return Err(force_error(
            file,
            f,
            format!(
                "force_expressed_in_body '{}' is not a body of the model (bodies: ground, {}); name the frame the force data are in",
                f.force_expressed_in_body,
                bodies.join(", ")
            ),
        ));
    }
    let force_in = f.force_expressed_in_body.clone();
    let n = data.times.len();
    let triple = |what: &str, id: &str| -> Result<Vec<[f64; 3]>, OsimError> {
        let cols = three_columns(file, f, data, data_name, what, id)?;
        Ok((0..n)
            .map(|i| [cols[0].1[i], cols[1].1[i], cols[2].1[i]])
            .collect())
    };
    let (force, point, point_in) = if f.force_identifier.is_empty() {
        (
            vec![[0.0; 3]; n],
            vec![[0.0; 3]; n],
            f.applied_to_body.clone(),
        )
    } else {
        let force = triple("force", &f.force_identifier)?;
        if f.point_identifier.is_empty() {
            report.notes.push(format!(
                "ExternalForce '{}' has no point identifier: it acts at the origin of '{}' (as in OpenSim)",
                f.name, f.applied_to_body
            ));
            (force, vec![[0.0; 3]; n], f.applied_to_body.clone())
        } else {
            let point = triple("point", &f.point_identifier)?;
            let point_in = if known(&f.point_expressed_in_body) {
                f.point_expressed_in_body.clone()
            } else {
                report.notes.push(format!(
                    "ExternalForce '{}': point_expressed_in_body '{}' is not a body of the model; ground is assumed (as OpenSim does)",
                    f.name, f.point_expressed_in_body
                ));
                "ground".into()
            };
            (force, point, point_in)
        }
    };
    let torque = if f.torque_identifier.is_empty() {
        Vec::new()
    } else {
        // OpenSim stops at an identifier no column begins with, torque as force
        triple("torque", &f.torque_identifier)?
    };
    Ok(ExternalLoadSpec {
        name: f.name.clone(),
        applied_to: f.applied_to_body.clone(),
        force_expressed_in: force_in.clone(),
        point_expressed_in: point_in,
        torque_expressed_in: force_in,
        times: data.times.clone(),
        force,
        point,
        torque,
    })
}

/// The three columns of `data` whose labels begin with `id` (the force's `what` identifier),
/// or an error naming the columns it matches where they are not three.
fn three_columns<'s>(
    file: &ExternalLoadsFile,
    f: &ExternalForce,
    data: &'s Storage,
    data_name: &str,
    what: &str,
    id: &str,
) -> Result<Vec<(&'s str, &'s [f64])>, OsimError> {
    let cols = columns(data, id);
    if cols.len() != 3 {
        return Err(force_error(
            file,
            f,
            format!(
                "{what} identifier '{id}' matches {} column(s) of {data_name} ({}); it must be the common prefix of exactly three columns",
                cols.len(),
                cols.iter().map(|c| c.0).collect::<Vec<_>>().join(", ")
            ),
        ));
    }
    Ok(cols)
}

/// Notes the identifiers two forces share (e.g. the JointReaction tutorial's right_foot
/// torque).
fn note_shared_identifiers(file: &ExternalLoadsFile, report: &mut LoadsReport) {
    for (i, a) in file.forces.iter().enumerate() {
        for b in &file.forces[i + 1..] {
            for (what, x, y) in [
                ("force", &a.force_identifier, &b.force_identifier),
                ("point", &a.point_identifier, &b.point_identifier),
                ("torque", &a.torque_identifier, &b.torque_identifier),
            ] {
                if !x.is_empty() && x == y {
                    report.notes.push(format!(
                        "ExternalForces '{}' and '{}' both take their {what} from columns '{x}*'; used as written (OpenSim does the same): check the file if this is not intended",
                        a.name, b.name
                    ));
                }
            }
        }
    }
}

/// Reads an ExternalLoads file and its data (`datafile` overrides the file's own) into load
/// specs for a model with bodies `bodies`.
pub fn load_external_loads(
    path: &Path,
    datafile: Option<&Path>,
    bodies: &[String],
) -> Result<(Vec<ExternalLoadSpec>, LoadsReport), OsimError> {
    let file = read_external_loads(path)?;
    let data_path = match datafile {
        Some(p) => p.to_path_buf(),
        None => file
            .datafile
            .clone()
            .ok_or_else(|| OsimError::Unsupported {
                path: path.to_path_buf(),
                component: "ExternalLoads".into(),
                problem: "names no <datafile>; add it, or give the data file separately".into(),
            })?,
    };
    let data = Storage::read(&data_path).map_err(|e| match datafile {
        Some(_) => OsimError::from(e),
        None => OsimError::Storage(format!(
            "{}: its <datafile> '{}' cannot be used: {e}",
            path.display(),
            data_path.display()
        )),
    })?;
    external_load_specs(&file, &data, &data_path.display().to_string(), bodies)
}

/// A load's samples at `times`, interpolated as OpenSim's ExternalForce does: a natural cubic
/// spline through the data (its `GCVSpline` of degree 3 with zero error variance) for four or
/// more samples, piecewise linear for two or three, constant for one. The engine interpolates
/// loads linearly between their samples; giving it the samples at the analysed frames makes
/// its loads OpenSim's (for the gait trials here the difference is ~1e-4 of the peak
/// generalized forces, see the crate's inverse dynamics test).
pub fn resample_like_opensim(
    spec: &ExternalLoadSpec,
    times: &[f64],
) -> Result<ExternalLoadSpec, String> {
    let x = &spec.times;
    let n = x.len();
    if let (Some(&first), Some(&last)) = (x.first(), x.last()) {
        let tol = 1e-6 * (last - first).abs().max(1e-3);
        if let Some(&t) = times.iter().find(|&&t| t < first - tol || t > last + tol) {
            return Err(format!(
                "external load '{}' has data for t = {first} .. {last} s but the motion needs t = {t} s; give load data over the whole analysed range",
                spec.name
            ));
        }
    }
    let sample = |v: &[[f64; 3]]| -> Result<Vec<[f64; 3]>, String> {
        if v.is_empty() {
            return Ok(Vec::new());
        }
        let mut out = vec![[0.0; 3]; times.len()];
        for k in 0..3 {
            let y: Vec<f64> = v.iter().map(|p| p[k]).collect();
            let value: Box<dyn Fn(f64) -> f64> = match n {
                0 => return Err(format!("external load '{}' has no samples", spec.name)),
                1 => Box::new(move |_| y[0]),
                2 | 3 => Box::new(move |t: f64| {
                    let s = if t <= x[1] { 0 } else { n - 2 };
                    y[s] + (y[s + 1] - y[s]) * (t - x[s]) / (x[s + 1] - x[s])
                }),
                _ => {
                    let f = myoforce::model::Function::natural_cubic_spline(x, &y)
                        .map_err(|e| format!("external load '{}': {e}", spec.name))?;
                    Box::new(move |t| f.value(t))
                }
            };
            for (o, &t) in out.iter_mut().zip(times) {
                o[k] = value(t);
            }
        }
        Ok(out)
    };
    Ok(ExternalLoadSpec {
        force: sample(&spec.force)?,
        point: sample(&spec.point)?,
        torque: sample(&spec.torque)?,
        times: times.to_vec(),
        ..spec.clone()
    })
}
