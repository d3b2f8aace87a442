//! `myoforce scale SETUP.xml [--model FILE] [--markers FILE] [--out DIR]`: OpenSim's ScaleTool
//! from its setup file (`myoforce_osim::scale`): the scale factors (measurements and manual
//! scales in the setup's order), the scaled model with its masses brought to the subject's
//! mass, marker placement on the static trial. Writes the applied scale set (OpenSim's
//! ScaleSet `.xml`), the scaled model in the TOML model format and as an OpenSim `.osim` (the
//! generic model's XML edited in place: `myoforce_osim::scaled_osim`) and the static pose
//! (`.mot`).

use anyhow::{bail, Context, Result};
use clap::Args;
use myoforce_io::storage::write_atomic;
use myoforce_osim::markers::read_marker_set;
use myoforce_osim::scale::{self, frame_range};
use myoforce_osim::scale_setup::{
    read_scale_setup, MarkerPlacerSetup, ModelScalerSetup, ScaleSetup,
};
use myoforce_osim::scaled_osim;
use myoforce_osim::tree::OsimModel;
use myoforce_osim::ConversionOptions;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Args, Debug, Clone)]
pub struct ScaleArgs {
    /// an OpenSim ScaleTool setup file (.xml)
    pub setup: PathBuf,
    /// the generic model (.osim); overrides the setup's GenericModelMaker model_file
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// the static trial (.trc); overrides the setup's marker files
    #[arg(long)]
    pub markers: Option<PathBuf>,
    /// output folder (default: the setup's folder)
    #[arg(long)]
    pub out: Option<PathBuf>,
}

fn engine(osim: &OsimModel, muscles: bool) -> Result<myoforce::Model> {
    let options = ConversionOptions {
        muscles,
        coordinate_actuators: muscles,
    };
    let (builder, _) = myoforce_osim::convert(osim, &options)?;
    builder
        .build()
        .with_context(|| format!("{}: building the model", osim.source.display()))
}

fn file_name(p: &Option<PathBuf>, default: String) -> PathBuf {
    p.as_ref()
        .and_then(|p| p.file_name().map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from(default))
}

/// The scaled model as an `.osim`: the generic model's XML with the scaled values.
fn scaled_osim_text(
    generic_text: &str,
    generic_path: &Path,
    scaled: &OsimModel,
    factors: &[(String, [f64; 3])],
    length_ratios: &[(String, f64)],
    name: &str,
    notes: &mut Vec<String>,
) -> Result<Option<String>> {
    let written = scaled_osim::scaled_osim(&scaled_osim::ScaledOsim {
        generic_text,
        generic_path,
        scaled,
        factors,
        length_ratios,
        name,
    })?;
    let Some((text, more)) = written else {
        notes.push(format!(
            "{}: an OpenSim 3 (or older) file: the scaled model is written as TOML only; open and save the model in OpenSim 4 to have the scaled .osim too",
            generic_path.display()
        ));
        return Ok(None);
    };
    notes.extend(more);
    Ok(Some(text))
}

/// A static pose: the scaled model it was placed on, its coordinates, its time (s).
type StaticPose = (myoforce::Model, Vec<f64>, f64);

pub fn run(args: &ScaleArgs) -> Result<()> {
    let started = Instant::now();
    let setup = read_scale_setup(&args.setup)?;
    let (model_path, mut osim) = generic_model(args, &setup)?;
    let out = args.out.clone().unwrap_or_else(|| {
        setup
            .source
            .parent()
            .unwrap_or(Path::new("."))
            .to_path_buf()
    });
    let name = if setup.name.is_empty() {
        "scaled".to_string()
    } else {
        setup.name.clone()
    };
    let mut notes = Vec::new();
    let model = engine(&osim, false)?;
    // the static trial: --markers, or the ModelScaler's (then the MarkerPlacer's) marker_file
    let scaler_markers = args
        .markers
        .clone()
        .or_else(|| setup.scaler.as_ref().and_then(|s| s.marker_file.clone()));
    let scaler_table = scaler_markers
        .as_deref()
        .map(|p| crate::ik::load_markers(p, None))
        .transpose()?;
    let scaler_frames = scaler_table.as_ref().map(crate::ik::frames);
    let factors = scale::scale_factors(&setup, &model, &osim, scaler_frames.as_ref(), &mut notes)?;
    let generic = Generic {
        text: myoforce_osim::xml::read_text(&model_path)?,
        path: model_path,
    };
    let mut ratios = Vec::new();
    if let Some(s) = setup.scaler.as_ref().filter(|s| s.apply) {
        let placing = setup.placer.as_ref().is_some_and(|p| p.apply);
        ratios = scale_bodies(
            &setup, s, placing, &mut osim, &factors, &generic, &name, &out, &mut notes,
        )?;
    }
    let mut pose = None;
    if let Some(p) = setup.placer.as_ref().filter(|p| p.apply) {
        pose = Some(place_markers(args, &setup, p, &mut osim, &mut notes)?);
    }
    let osim_path = out.join(file_name(
        &final_model_file(&setup),
        format!("{name}_scaled.osim"),
    ));
    let osim_text = scaled_osim_text(
        &generic.text,
        &generic.path,
        &osim,
        &factors.bodies,
        &ratios,
        &name,
        &mut notes,
    )?;
    if let Some(text) = &osim_text {
        write_atomic(&osim_path, text.as_bytes())
            .with_context(|| format!("writing {}", osim_path.display()))?;
    }
    notes.sort();
    notes.dedup();
    for n in &notes {
        eprintln!("note: {n}");
    }
    let toml_path = write_scaled_toml(&osim, &out, &name)?;
    if let (Some(pose), Some(p)) = (pose, setup.placer.as_ref()) {
        write_static_pose(pose, p, &out, &name)?;
    }
    println!(
        "scale: {} bodies scaled ({}), total mass {:.3} kg; model {} and {}; {:.3} s",
        factors
            .bodies
            .iter()
            .filter(|(_, s)| *s != [1.0; 3])
            .count(),
        factors
            .measurements
            .iter()
            .map(|(n, f)| match f {
                Some(f) => format!("{n} {f:.5}"),
                None => format!("{n} unused"),
            })
            .collect::<Vec<_>>()
            .join(", "),
        osim.bodies.iter().map(|b| b.mass).sum::<f64>(),
        toml_path.display(),
        if osim_text.is_some() {
            osim_path.display().to_string()
        } else {
            "no .osim (an OpenSim 3 file)".into()
        },
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The generic model's file and its text, which the scaled `.osim` is edited from.
struct Generic {
    path: PathBuf,
    text: String,
}

/// The generic model (--model, or the GenericModelMaker's model_file) read, with the
/// setup's marker set in place of its own where the setup names one.
fn generic_model(args: &ScaleArgs, setup: &ScaleSetup) -> Result<(PathBuf, OsimModel)> {
    let model_path = args
        .model
        .clone()
        .or_else(|| setup.model_file.clone())
        .context("no generic model: give --model FILE.osim (or a GenericModelMaker model_file)")?;
    if !model_path.is_file() {
        bail!(
            "{}: the generic model {} does not exist; give it with --model FILE.osim",
            setup.source.display(),
            model_path.display()
        );
    }
    let mut osim = myoforce_osim::read_model(&model_path)?;
    if let Some(ms) = &setup.marker_set_file {
        osim.update_marker_set(&read_marker_set(ms)?, ms)?;
    }
    Ok((model_path, osim))
}

/// The ModelScaler's step: the bodies scaled by `factors` (masses to the subject's), the
/// muscles' lengths with them; writes the model before marker placement where markers are
/// placed after (the ModelScaler's output_model_file) and the applied scale set. The muscles'
/// length ratios.
#[allow(clippy::too_many_arguments)]
fn scale_bodies(
    setup: &ScaleSetup,
    s: &ModelScalerSetup,
    placing: bool,
    osim: &mut OsimModel,
    factors: &scale::ScaleFactors,
    generic: &Generic,
    name: &str,
    out: &Path,
    notes: &mut Vec<String>,
) -> Result<Vec<(String, f64)>> {
    let before = scale::default_pose_lengths(osim)?;
    scale::scale_model(
        osim,
        &factors.bodies,
        s.preserve_mass_distribution,
        setup.mass,
    );
    let ratios = scale::scale_muscle_lengths(osim, &before)?;
    // the model before marker placement, where markers are placed after
    if let (Some(f), true) = (&s.output_model_file, placing) {
        let text = scaled_osim_text(
            &generic.text,
            &generic.path,
            osim,
            &factors.bodies,
            &ratios,
            name,
            notes,
        )?;
        if let Some(text) = text {
            let path = out.join(file_name(&Some(f.clone()), String::new()));
            write_atomic(&path, text.as_bytes())
                .with_context(|| format!("writing {}", path.display()))?;
        }
    }
    let scale_file = out.join(file_name(
        &s.output_scale_file,
        format!("{name}_scaleSet_applied.xml"),
    ));
    write_atomic(
        &scale_file,
        scale::scale_set_xml(&factors.bodies).as_bytes(),
    )
    .with_context(|| format!("writing {}", scale_file.display()))?;
    Ok(ratios)
}

/// The MarkerPlacer's step: the static pose over its time range of the static trial, the
/// model's markers moved onto the data there.
fn place_markers(
    args: &ScaleArgs,
    setup: &ScaleSetup,
    p: &MarkerPlacerSetup,
    osim: &mut OsimModel,
    notes: &mut Vec<String>,
) -> Result<StaticPose> {
    if !p.tasks.iter().any(
        |t| matches!(t, myoforce_osim::ik_setup::IkTask::Marker { weight, .. } if *weight > 0.0),
    ) {
        bail!(
            "{}: the MarkerPlacer's IKTaskSet tracks no marker, so the static pose would stay the model's default pose and every marker would be moved onto the data from there; list the markers (IKMarkerTask, weight > 0) in the MarkerPlacer",
            setup.source.display()
        );
    }
    let path = args
        .markers
        .clone()
        .or_else(|| p.marker_file.clone())
        .context("marker placement needs the static trial: give --markers FILE.trc (or the MarkerPlacer's marker_file)")?;
    let table = crate::ik::load_markers(&path, None)?;
    let data = crate::ik::frames(&table);
    let [t0, t1] = p
        .time_range
        .context("the MarkerPlacer's time_range is not given")?;
    let (first, last) = (
        table.times[0],
        *table.times.last().unwrap_or(&table.times[0]),
    );
    let frames = frame_range(&table.times, t0.max(first), t1.min(last));
    let scaled = engine(osim, false)?;
    let coordinate_table = p
        .coordinate_file
        .as_ref()
        .map(|f| myoforce_io::storage::Storage::read(f))
        .transpose()?;
    let coordinates = match (&coordinate_table, &p.coordinate_file) {
        (Some(table), Some(path)) => Some(scale::PlacerCoordinates {
            table,
            path,
            time: t0.max(first),
        }),
        _ => None,
    };
    let q = scale::place_markers(
        osim,
        &scaled,
        &p.tasks,
        &data,
        frames,
        &path,
        coordinates.as_ref(),
        notes,
    )?;
    Ok((scaled, q, table.times[0]))
}

/// The scaled model's output_model_file: the MarkerPlacer's (the ModelScaler's where no
/// markers are placed).
fn final_model_file(setup: &ScaleSetup) -> Option<PathBuf> {
    setup
        .placer
        .as_ref()
        .filter(|p| p.apply)
        .map(|p| p.output_model_file.clone())
        .unwrap_or_else(|| {
            setup
                .scaler
                .as_ref()
                .and_then(|s| s.output_model_file.clone())
        })
}

/// Writes the scaled model in the TOML model format (`OUT/NAME_scaled.toml`, with its loads
/// file beside it); its path.
fn write_scaled_toml(osim: &OsimModel, out: &Path, name: &str) -> Result<PathBuf> {
    let (builder, _) = myoforce_osim::convert(osim, &ConversionOptions::default())?;
    let toml_path = out.join(format!("{name}_scaled.toml"));
    let (text, files) = myoforce_io::model_toml::write_model_with_loads(
        &builder,
        &format!("{name}_scaled_loads.sto"),
    );
    write_atomic(&toml_path, text.as_bytes())
        .with_context(|| format!("writing {}", toml_path.display()))?;
    for (f, contents) in files {
        write_atomic(&out.join(&f), contents.as_bytes())?;
    }
    Ok(toml_path)
}

/// Writes the static pose as a motion (the MarkerPlacer's output_motion_file).
fn write_static_pose(
    (m, q, t): StaticPose,
    p: &MarkerPlacerSetup,
    out: &Path,
    name: &str,
) -> Result<()> {
    let results = myoforce_osim::ik::IkResults {
        times: vec![t],
        q,
        squared_errors: Vec::new(),
        marker_positions: Vec::new(),
        observed_markers: Vec::new(),
        solutions: Vec::new(),
    };
    let motion = out.join(file_name(
        &p.output_motion_file,
        format!("{name}_static_pose.mot"),
    ));
    write_atomic(
        &motion,
        myoforce_osim::ik::motion_table(&m, &results)
            .to_text()
            .as_bytes(),
    )?;
    Ok(())
}

/// `myoforce opensim SETUP.xml` with a ScaleTool setup: `scale SETUP.xml`.
pub fn run_setup(setup: &Path, out: Option<&Path>) -> Result<()> {
    run(&ScaleArgs {
        setup: setup.to_path_buf(),
        model: None,
        markers: None,
        out: out.map(Path::to_path_buf),
    })
}
