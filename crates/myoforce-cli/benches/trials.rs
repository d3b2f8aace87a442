//! Whole-trial benchmarks: the built-in lower limb (47 muscle elements of Tab A.6) over its
//! 201-frame gait cycle, every criterion of the dissertation's Tab 3.3, and classic inverse
//! dynamics; the OpenSim gait2392 Static Optimization case of ../shared/data (skipped with a
//! message where absent). The recruitment alone (every frame's problem built beforehand,
//! solved in sequence with the previous frame's solution as the warm start, as the trial
//! loop does) separates it from the mechanics. The process's peak resident memory is
//! printed at the end.

use criterion::{criterion_group, criterion_main, Criterion as Bench};
use myoforce::drivers::{self, DriverOptions};
use myoforce::optimization::{self, Shift};
use myoforce::recruit::{
    self, Criterion, Design, Problem, RecruitSettings, RecruitWorkspace, Scaling, Solution,
};
use myoforce::{
    equilibrium, inverse_dynamics, kinematics, loads, muscles, reactions, reduce, Workspace,
};
use myoforce_io::{builtin, model_toml, motion};
use std::path::Path;

/// The seven rows of Tab 3.3.
pub fn tab_3_3() -> Vec<(&'static str, Criterion, Design)> {
    vec![
        (
            "polynomial p=1, forces",
            Criterion::Polynomial { p: 1.0 },
            Design::Force,
        ),
        (
            "polynomial p=1, activities",
            Criterion::Polynomial { p: 1.0 },
            Design::Activation,
        ),
        (
            "polynomial p=2, activities",
            Criterion::Polynomial { p: 2.0 },
            Design::Activation,
        ),
        (
            "polynomial p=3, activities",
            Criterion::Polynomial { p: 3.0 },
            Design::Activation,
        ),
        (
            "soft saturation p=2, activities",
            Criterion::SoftSaturation { p: 2.0 },
            Design::Activation,
        ),
        (
            "soft saturation p=3, activities",
            Criterion::SoftSaturation { p: 3.0 },
            Design::Activation,
        ),
        (
            "min/max, activities",
            Criterion::MinMax { eps: 1e-3 },
            Design::Activation,
        ),
    ]
}

fn demo_trial() -> (myoforce::Model, drivers::Drivers, loads::LoadTable) {
    let builder = builtin::lower_limb("HSR").expect("built-in model");
    let model = model_toml::build(&builder, Path::new("builtin:HSR")).expect("valid model");
    let table = builtin::demo_motion("HSR").expect("demo motion");
    let series = motion::coordinate_series(&model, &table, true);
    let d = drivers::prepare(&model, &series, &DriverOptions::default()).expect("drivers");
    let l = loads::sample(&model, &d.times).expect("loads");
    (model, d, l)
}

/// Every frame's recruitment problem of a trial (the trial loop's mechanics, then
/// `build_problem`).
fn problems(
    model: &myoforce::Model,
    d: &drivers::Drivers,
    l: &loads::LoadTable,
    settings: &RecruitSettings,
) -> Vec<Problem> {
    let mut ws = Workspace::new(model);
    let shift = vec![0.0; model.muscles.len()];
    let n_dof = ws.dropped_rows.len();
    let mut out = Vec::new();
    for f in 0..d.n_frames() {
        d.frame(f, &mut ws.q, &mut ws.qd, &mut ws.qdd);
        if kinematics::analyse(model, &mut ws).is_err() {
            continue;
        }
        equilibrium::right_hand_side(model, l.frame(f), &mut ws);
        reactions::resultant(&mut ws);
        muscles::columns(model, &mut ws);
        if reduce::reduce(model, &mut ws).is_err() {
            continue;
        }
        let mut p = Problem::new(n_dof, model.muscles.len(), model.n_actuators());
        if recruit::build_problem(model, &ws, settings, &shift, &mut p).is_ok() {
            out.push(p);
        }
    }
    out
}

/// Solves `problems` in sequence, each from the previous one's solution, as the trial loop.
fn recruit_all(
    criterion: &Criterion,
    problems: &[Problem],
    rws: &mut RecruitWorkspace,
    sol: &mut [Solution; 2],
) {
    for (f, p) in problems.iter().enumerate() {
        let (a, b) = sol.split_at_mut(1);
        let (prev, cur) = if f % 2 == 0 {
            (&b[0], &mut a[0])
        } else {
            (&a[0], &mut b[0])
        };
        let previous = (f > 0).then_some(prev);
        if let Ok(path) = recruit::solve_into(criterion, p, previous, rws, cur) {
            if path != recruit::Path::DualNewton {
                recruit::polish_in(p, cur, rws);
            }
        }
    }
}

fn bench_recruitment(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    criterion: Criterion,
    problems: &[Problem],
) {
    let mut rws = RecruitWorkspace::default();
    let mut sol = [Solution::default(), Solution::default()];
    group.bench_function(name, |b| {
        b.iter(|| recruit_all(&criterion, problems, &mut rws, &mut sol))
    });
}

fn bench_trials(c: &mut Bench) {
    let (model, d, l) = demo_trial();
    let mut ws = Workspace::new(&model);
    let mut group = c.benchmark_group("lower limb, 201 frames");
    group.sample_size(10);
    group.bench_function("inverse dynamics", |b| {
        b.iter(|| inverse_dynamics::run(&model, &d, &l, &mut ws))
    });
    if !model.muscles.is_empty() {
        let shift = Shift::none(model.muscles.len());
        for (name, criterion, design) in tab_3_3() {
            let settings = RecruitSettings {
                criterion,
                design,
                scaling: Scaling::Unit,
            };
            group.bench_function(name, |b| {
                b.iter(|| optimization::run(&model, &d, &l, &settings, &shift, &mut ws))
            });
        }
        for (name, criterion) in [
            (
                "recruitment only, polynomial p=2",
                Criterion::Polynomial { p: 2.0 },
            ),
            (
                "recruitment only, polynomial p=3",
                Criterion::Polynomial { p: 3.0 },
            ),
            (
                "recruitment only, soft saturation p=2",
                Criterion::SoftSaturation { p: 2.0 },
            ),
        ] {
            let settings = RecruitSettings {
                criterion,
                ..Default::default()
            };
            let problems = problems(&model, &d, &l, &settings);
            bench_recruitment(&mut group, name, criterion, &problems);
        }
    }
    group.finish();
}

/// The JointReactionTutorial's gait2392 trial (92 muscles, 23 DOF, weak pelvis residuals,
/// 0.5-1.999 s, every 10th frame): the case `tools/side_by_side.py` times against OpenSim.
fn gait2392_trial() -> Option<(myoforce::Model, drivers::Drivers, loads::LoadTable)> {
    let d = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/osm-JointReactionTutorial-gait2392");
    if !d.is_dir() {
        println!("gait2392 benchmark skipped: {} is absent", d.display());
        return None;
    }
    let (mut builder, _, _) = myoforce_osim::load_model(
        &d.join("subject01_simbody_adjusted_StaticOp.osim"),
        &myoforce_osim::ConversionOptions::default(),
    )
    .ok()?;
    let (actuators, _) =
        myoforce_osim::read_actuators(&d.join("gait2392_SO_weak_Residual_Actuators.xml")).ok()?;
    actuators.add_to(&mut builder);
    let bodies: Vec<String> = builder.bodies.iter().map(|b| b.name.clone()).collect();
    let (specs, _) =
        myoforce_osim::load_external_loads(&d.join("foot_floor_loads.xml"), None, &bodies).ok()?;
    let skeleton = builder.build().ok()?;
    let path = d.join("subject01_walk1_Kinematics.sto");
    let table = myoforce_io::storage::Storage::read(&path).ok()?;
    let series = motion::coordinate_series(&skeleton, &table, motion::in_degrees(&table, &path));
    let opts = DriverOptions {
        from: Some(0.5),
        to: Some(1.999),
        step: Some(10),
        ..Default::default()
    };
    let dr = drivers::prepare(&skeleton, &series, &opts).ok()?;
    for l in specs {
        builder.external_load(myoforce_osim::loads::resample_like_opensim(&l, &dr.times).ok()?);
    }
    let model = builder.build().ok()?;
    let l = loads::sample(&model, &dr.times).ok()?;
    Some((model, dr, l))
}

fn bench_gait2392(c: &mut Bench) {
    let Some((model, d, l)) = gait2392_trial() else {
        return;
    };
    let mut ws = Workspace::new(&model);
    let shift = Shift::none(model.muscles.len());
    let settings = RecruitSettings::default();
    let mut group = c.benchmark_group("gait2392, 151 frames");
    group.sample_size(10);
    group.bench_function("quadratic, activations", |b| {
        b.iter(|| optimization::run(&model, &d, &l, &settings, &shift, &mut ws))
    });
    let problems = problems(&model, &d, &l, &settings);
    bench_recruitment(
        &mut group,
        "recruitment only, quadratic",
        settings.criterion,
        &problems,
    );
    group.finish();
}

/// Peak resident memory of this process (Linux: VmHWM of /proc/self/status).
fn report_peak_memory(_: &mut Bench) {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    match status.lines().find(|l| l.starts_with("VmHWM:")) {
        Some(line) => println!(
            "peak resident memory of the benchmark process: {}",
            line[6..].trim()
        ),
        None => println!("peak resident memory: not available on this system"),
    }
}

criterion_group!(benches, bench_trials, bench_gait2392, report_peak_memory);
criterion_main!(benches);
