//! Joint reactions against opensim-core's JointReaction standards.
//!
//! The models `tests/models/SinglePin.toml` and `tests/models/DoublePendulum3D.toml` transcribe
//! opensim-core's test models `SinglePin.osim` and `DoublePendulum3D.osim` (Apache-2.0). The
//! motions are the states files of OpenSim forward simulations of those models
//! (`*_states.sto`: coordinates in rad, plus speed columns), read in place from
//! `<workspace>/../shared/data/osc-Analyze-tests/`; the test is skipped, with a message, where
//! that folder is absent.
//!
//! **The pipeline** (what `myoforce inverse-dynamics` does): we drive the coordinates with the
//! coordinate columns only, take speeds and accelerations from the default quintic spline
//! (`drivers::prepare`), run inverse dynamics and compare every column of the standard
//! (`std_*_JointReaction_ReactionLoads.sto`: force, moment and point of the load the joint
//! applies to its child, expressed in the frame the setup file names) with ours at the same
//! times, to the case's `pipeline_bound` of the column's peak absolute value (1e-4).
//!
//! **Where OpenSim's numbers come from**: its JointReaction analysis sets the states (q, u) and
//! realizes the system to accelerations, i.e. its accelerations are *forward dynamics* at those
//! states (these models have no force but gravity). SinglePin's setup reads the states file
//! (q and u as integrated); DoublePendulum3D's reads the same coordinates from a `.mot` file
//! and takes u from OpenSim's quintic GCV spline, as we do. Our accelerations are the second
//! derivative of the quintic spline through the sampled q. In the interior both agree to the
//! spline's differencing error (3e-7 of the peaks from 0.2 s to 2.8 s). At the two ends
//! they do not: the natural spline imposes q''' = q'''' = 0 there, which the pendulums do not
//! satisfy (at t = 0 they start from rest, so q''' = 0 holds and only q'''' = 0 is wrong; at
//! t = 3 s both are wrong), and the resulting error decays by a factor ~2.3 per knot into the
//! trial: worst column 1.2e-3 (SinglePin) and 4.1e-3 (DoublePendulum3D) of its peak at the
//! first frame, 1.4e-1 and 7.8e-2 at the last. We therefore leave out [`END_FRAMES`] frames at
//! each end of the pipeline comparison (16 of 301 frames); the test prints the per-frame
//! errors there.
//!
//! Both states files end with the same state twice, at t = 2.99999999999998 and 3.0 s; we keep
//! the first. Left in, a knot interval of 2e-14 s whose values differ by rounding makes the
//! interpolating spline's derivatives explode over the last ~0.3 s (reactions of 1e16 N).
//!
//! **The engine at every frame**: to show that those end frames differ only by the spline's
//! accelerations, a second comparison uses OpenSim's own kind of accelerations: the
//! forward-dynamics q_dd at each frame's (q, u), obtained from our inverse dynamics alone
//! (the generalized forces are affine in q_dd, tau = M q_dd + h, so M and h come from 1 + n
//! runs and q_dd = -M^-1 h for the passive motion), u being what OpenSim used (the states
//! file's speeds for SinglePin, the spline's for DoublePendulum3D). Those reactions must match
//! the standard at *every* frame, ends included, to the case's `engine_bound`.
//!
//! Each bound is about 10x above the agreement measured (stated at the case) or, where that
//! would be looser, the 1e-4 held before; each comparison is recorded
//! (`myoforce_testkit::agreement`) with the frames and columns it compared.

use myoforce::model::Model;
use myoforce::signal::drivers::{self, CoordinateSeries, DriverOptions, Drivers};
use myoforce::{analysis::inverse_dynamics, loads, Workspace};
use myoforce_io::storage::Storage;
use myoforce_io::{model_toml, motion, results};
use nalgebra::{DMatrix, DVector, Vector3};
use std::path::{Path, PathBuf};

/// Frames left out at each end of the trial in the pipeline comparison (0.08 s of 3 s): where
/// the natural quintic spline's end conditions make its accelerations differ from the forward
/// dynamics OpenSim used (see the module comment). The worst kept frame is then at 4.2e-5 of
/// the peak (SinglePin, t = 2.92 s); the forward-dynamics comparison keeps every frame.
const END_FRAMES: usize = 8;

/// Times closer than this are the same sample (the states files repeat t = 3 s as
/// 2.99999999999998 and 3.0 with the same state).
const SAME_TIME: f64 = 1e-9;

/// `<workspace>/../shared/data/osc-Analyze-tests`, `None` (after a message, or a failure
/// under `MYOFORCE_STRICT=1`) where it is absent.
fn data_dir() -> Option<PathBuf> {
    myoforce_testkit::data("osc-Analyze-tests")
}

fn models_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models")
}

/// The frame a standard's column is expressed in (the setup file's `express_in_frame`).
#[derive(Debug, Clone, Copy)]
enum In {
    /// `..._in_ground_...`: ours `J_on_C_in_ground_...`
    Ground,
    /// `..._in_<child>_...`: ours `J_on_C_in_C_...`
    Child,
    /// `..._in_<child>_offset_...`: the joint frame on the child (OpenSim 4 names the 3.x
    /// joint's child frame `<joint>/<child>_offset`), computed from ours `J_on_C_in_C_...` with
    /// the model's `frame_in_child`: vectors rotated into it, the point measured from its origin
    ChildJointFrame,
}

/// One reaction of the setup file: joint, the body it is applied on (always the child here),
/// the frame, and the frame's name as the standard spells it.
struct Reaction {
    joint: &'static str,
    child: &'static str,
    frame: In,
    frame_name: &'static str,
}

/// Which speeds OpenSim's analysis used.
#[derive(Clone, Copy)]
enum Speeds {
    /// the states file's `<coordinate>_u` columns (`states_file` in the setup)
    StatesFile,
    /// the quintic spline of the coordinates (`coordinates_file` in the setup)
    Spline,
}

struct Case {
    model: &'static str,
    states: &'static str,
    standard: &'static str,
    reactions: &'static [Reaction],
    speeds: Speeds,
    /// the pipeline's bound (of each column's scale), between the end frames
    pipeline_bound: f64,
    /// the bound with forward-dynamics accelerations, every frame
    engine_bound: f64,
}

const COMPONENTS: [&str; 9] = ["fx", "fy", "fz", "mx", "my", "mz", "px", "py", "pz"];

/// `SinglePin_Setup_JointReaction.xml`: states_file SinglePin_states.sto; joint_names pin1 pin1
/// pin1, apply_on_bodies child, express_in_frame rod1 pin1/rod1_offset ground.
const SINGLE_PIN: Case = Case {
    model: "SinglePin.toml",
    states: "SinglePin_states.sto",
    standard: "std_SinglePin_JointReaction_ReactionLoads.sto",
    reactions: &[
        Reaction {
            joint: "pin1",
            child: "rod1",
            frame: In::Child,
            frame_name: "rod1",
        },
        Reaction {
            joint: "pin1",
            child: "rod1",
            frame: In::ChildJointFrame,
            frame_name: "rod1_offset",
        },
        Reaction {
            joint: "pin1",
            child: "rod1",
            frame: In::Ground,
            frame_name: "ground",
        },
    ],
    speeds: Speeds::StatesFile,
    // measured 4.24e-5 (pin1_on_rod1_in_rod1_fx at t = 2.92 s; 1e-4 is 2.4x, not looser than
    // before)
    pipeline_bound: 1e-4,
    // measured 6.85e-10 (pin1_on_rod1_in_rod1_fx)
    engine_bound: 7e-9,
};

/// `DoublePendulum3D_Setup_JointReaction.xml`: coordinates_file
/// DoublePendulum3D_states_degrees.mot (the coordinates of DoublePendulum3D_states.sto in
/// degrees; speeds by differentiation); joint_names pin1 pin2, apply_on_bodies child,
/// express_in_frame rod1 rod2 (each joint in its child).
const DOUBLE_PENDULUM_3D: Case = Case {
    model: "DoublePendulum3D.toml",
    states: "DoublePendulum3D_states.sto",
    standard: "std_DoublePendulum3D_JointReaction_ReactionLoads.sto",
    reactions: &[
        Reaction {
            joint: "pin1",
            child: "rod1",
            frame: In::Child,
            frame_name: "rod1",
        },
        Reaction {
            joint: "pin2",
            child: "rod2",
            frame: In::Child,
            frame_name: "rod2",
        },
    ],
    speeds: Speeds::Spline,
    // measured 2.46e-5 (pin2_on_rod2_in_rod2_fz at t = 2.92 s; 1e-4 is 4x, not looser than
    // before)
    pipeline_bound: 1e-4,
    // measured 7.85e-13 (pin1_on_rod1_in_rod1_my at t = 3 s)
    engine_bound: 8e-12,
};

/// Our reaction columns, by label, at our frames.
struct Ours {
    times: Vec<f64>,
    labels: Vec<String>,
    /// row-major
    values: Vec<f64>,
    /// frame-major generalized forces
    generalized_forces: Vec<f64>,
}

impl Ours {
    fn column(&self, label: &str) -> Vec<f64> {
        let n = self.labels.len();
        let c = self
            .labels
            .iter()
            .position(|l| l == label)
            .unwrap_or_else(|| panic!("our results have no column '{label}'"));
        (0..self.times.len())
            .map(|f| self.values[f * n + c])
            .collect()
    }

    fn triple(&self, prefix: &str, names: [&str; 3]) -> Vec<Vector3<f64>> {
        let [a, b, c] = names.map(|n| self.column(&format!("{prefix}_{n}")));
        (0..self.times.len())
            .map(|f| Vector3::new(a[f], b[f], c[f]))
            .collect()
    }
}

/// The states file's coordinates (rad), one sample per distinct time.
fn coordinates(model: &Model, table: &Storage, path: &Path) -> CoordinateSeries {
    assert!(
        table.in_degrees != Some(true),
        "{}: expected radians",
        path.display()
    );
    let series = motion::coordinate_series(model, table, false).unwrap();
    assert_eq!(
        series.columns.len(),
        model.coordinates.len(),
        "{}: a coordinate column is missing",
        path.display()
    );
    // Drop repeated samples (t = 2.99999999999998 and 3.0 hold the same state): a knot
    // interval of 2e-14 s would be differenced by the spline as if it were data.
    let mut keep = vec![0usize];
    for i in 1..series.times.len() {
        if series.times[i] - series.times[*keep.last().unwrap()] > SAME_TIME {
            keep.push(i);
        }
    }
    CoordinateSeries {
        times: keep.iter().map(|&i| series.times[i]).collect(),
        columns: series
            .columns
            .iter()
            .map(|(n, v)| (n.clone(), keep.iter().map(|&i| v[i]).collect()))
            .collect(),
    }
}

/// Inverse dynamics as the command runs it, from prepared drivers.
fn inverse_dynamics(model: &Model, d: &Drivers) -> Ours {
    let table = loads::sample(model, &d.times).unwrap_or_else(|e| panic!("{e}"));
    let mut ws = Workspace::new(model);
    let res = inverse_dynamics::run(model, d, &table, &mut ws);
    for (f, s) in res.status.iter().enumerate() {
        assert_eq!(
            *s,
            inverse_dynamics::FrameStatus::Solved,
            "{}: frame at t = {} s",
            model.name,
            res.times[f]
        );
    }
    let solved = vec![true; res.times.len()];
    let w = results::joint_reactions_table(model, &res.times, &res.joint_loads, &solved, 1.0);
    Ours {
        times: w.times,
        labels: w.labels,
        values: w.values,
        generalized_forces: res.generalized_forces,
    }
}

/// Forward-dynamics accelerations of the passive model at the drivers' (q, qd), from inverse
/// dynamics alone: tau(q_dd) = M q_dd + h is affine, so h = tau(0), M e_i = tau(e_i) - h, and
/// tau = 0 gives q_dd = -M^-1 h.
fn forward_dynamics_accelerations(model: &Model, d: &Drivers) -> Vec<f64> {
    let nc = d.n_coordinates;
    let nf = d.n_frames();
    let with_qdd = |unit: Option<usize>| {
        let mut e = d.clone();
        e.qdd.iter_mut().for_each(|x| *x = 0.0);
        if let Some(i) = unit {
            for f in 0..nf {
                e.qdd[f * nc + i] = 1.0;
            }
        }
        inverse_dynamics(model, &e).generalized_forces
    };
    let h = with_qdd(None);
    let columns: Vec<Vec<f64>> = (0..nc).map(|i| with_qdd(Some(i))).collect();
    let mut qdd = vec![0.0; nf * nc];
    for f in 0..nf {
        let m = DMatrix::from_fn(nc, nc, |r, c| columns[c][f * nc + r] - h[f * nc + r]);
        let rhs = -DVector::from_column_slice(&h[f * nc..(f + 1) * nc]);
        let x = m
            .lu()
            .solve(&rhs)
            .expect("the mass matrix is positive definite");
        qdd[f * nc..(f + 1) * nc].copy_from_slice(x.as_slice());
    }
    qdd
}

/// Per column: name, max |ours - standard| / scale, scale, time of the worst row.
type Report = Vec<(String, f64, f64, f64)>;

/// Compares every standard column with ours, leaving out `skip` frames at each end of ours.
/// Also returns, for every frame of ours (none left out), its worst column's error / scale.
fn compare(
    case: &Case,
    model: &Model,
    std: &Storage,
    ours: &Ours,
    skip: usize,
) -> (Report, Vec<f64>) {
    // Our frame for every standard row (same time).
    let rows: Vec<usize> = std
        .times
        .iter()
        .map(|&t| {
            ours.times
                .iter()
                .position(|&s| (s - t).abs() <= SAME_TIME)
                .unwrap_or_else(|| panic!("{}: no frame of ours at t = {t} s", case.model))
        })
        .collect();
    let n_ours = ours.times.len();
    let compared = |f: usize| f >= skip && f + skip < n_ours;

    let mut report = Vec::new();
    let mut per_frame = vec![0.0f64; n_ours];
    for r in case.reactions {
        let k = model.joint_index(r.joint).expect("joint of the model");
        let joint = &model.joints[k];
        assert_eq!(
            model.bodies[joint.child].name, r.child,
            "apply_on_bodies: child"
        );
        let prefix = |frame: &str| format!("{}_on_{}_in_{}", r.joint, r.child, frame);
        let ours_frame = match r.frame {
            In::Ground => prefix("ground"),
            In::Child | In::ChildJointFrame => prefix(r.child),
        };
        let mut f = ours.triple(&ours_frame, ["fx", "fy", "fz"]);
        let mut m = ours.triple(&ours_frame, ["mx", "my", "mz"]);
        let mut p = ours.triple(&ours_frame, ["px", "py", "pz"]);
        if let In::ChildJointFrame = r.frame {
            // The moment is about the joint centre in both frames; only the basis and, for
            // the point, the origin change.
            let frame = &joint.frame_in_child;
            let rt = frame.rotation_in_body.transpose();
            for v in f.iter_mut().chain(m.iter_mut()) {
                *v = rt * *v;
            }
            for v in p.iter_mut() {
                *v = rt * (*v - frame.location_in_body);
            }
        }
        let std_col = |c: &str| {
            std.column(&format!("{}_{}", prefix(r.frame_name), c))
                .unwrap()
        };
        let peak_of = |c: &str| std_col(c).iter().fold(0.0f64, |a, v| a.max(v.abs()));
        // Scales for columns that OpenSim reports as zero up to rounding (the moment about a
        // pin's own axis, out-of-plane loads of a planar motion; their standard values are
        // ~1e-16): a force column against the joint's peak force, a moment column against
        // that force times the distance from the joint centre to the child's mass centre
        // (the lever of the joint's force about it), a point column against 1 m.
        let peak_force = ["fx", "fy", "fz"]
            .iter()
            .map(|c| peak_of(c))
            .fold(0.0, f64::max);
        let lever = (joint.frame_in_child.location_in_body
            - model.bodies[joint.child].mass_center_in_body)
            .norm();
        let lever = if lever > 0.0 { lever } else { 1.0 };
        for (i, c) in COMPONENTS.iter().enumerate() {
            let v = match i / 3 {
                0 => &f,
                1 => &m,
                _ => &p,
            };
            let theirs = std_col(c);
            let peak = peak_of(c);
            let floor = match i / 3 {
                0 => peak_force,
                1 => peak_force * lever,
                _ => 1.0,
            };
            let scale = if peak > 1e-9 * floor { peak } else { floor };
            let (mut worst, mut at) = (-1.0f64, f64::NAN);
            for (row, &fo) in rows.iter().enumerate() {
                let e = (v[fo][i % 3] - theirs[row]).abs();
                per_frame[fo] = per_frame[fo].max(e / scale);
                if !compared(fo) {
                    continue;
                }
                if e > worst {
                    worst = e;
                    at = std.times[row];
                }
            }
            report.push((
                format!("{}_{}", prefix(r.frame_name), c),
                worst / scale,
                scale,
                at,
            ));
        }
    }
    (report, per_frame)
}

fn print_report(title: &str, report: &Report) {
    println!("{title}; max |ours - standard| / scale per column:");
    for (name, rel, scale, at) in report {
        println!("  {name:<38} {rel:9.2e}  (scale {scale:.4e}, worst at t = {at:.2} s)");
    }
}

fn failures(report: &Report, bound: f64) -> Vec<String> {
    report
        .iter()
        .filter(|r| r.1.is_nan() || r.1 > bound)
        .map(|r| format!("{} at {:.2e} (t = {} s)", r.0, r.1, r.3))
        .collect()
}

fn check(case: &Case) {
    let Some(dir) = data_dir() else {
        return;
    };
    let model_path = models_dir().join(case.model);
    let builder = model_toml::read_model(&model_path).unwrap_or_else(|e| panic!("{e}"));
    let model = model_toml::build(&builder, &model_path).unwrap_or_else(|e| panic!("{e}"));
    let states_path = dir.join(case.states);
    let states = Storage::read(&states_path).unwrap_or_else(|e| panic!("{e}"));
    let series = coordinates(&model, &states, &states_path);
    let std = Storage::read(&dir.join(case.standard)).unwrap_or_else(|e| panic!("{e}"));
    check_standard_columns(case, &std);

    // 1. The pipeline: coordinates only, quintic-spline derivatives (the defaults).
    let d = drivers::prepare(&model, &series, &DriverOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let ours = inverse_dynamics(&model, &d);
    print_spline_speeds(&model, &states, &d);
    let pipeline = pipeline_report(case, &model, &std, &ours);
    let n = ours.times.len();

    // 2. The engine at every frame, with forward-dynamics accelerations as OpenSim's.
    let fd = forward_dynamics_drivers(case, &model, &states, &d);
    let ours_fd = inverse_dynamics(&model, &fd);
    let residual = ours_fd
        .generalized_forces
        .iter()
        .fold(0.0f64, |a, x| a.max(x.abs()));
    assert!(
        residual < 1e-9,
        "forward-dynamics accelerations leave generalized forces of {residual:e}"
    );
    let (engine, _) = compare(case, &model, &std, &ours_fd, 0);
    print_report(
        &format!(
            "{} vs {} (forward-dynamics accelerations, u from the {}, all {} frames)",
            model.name,
            case.standard,
            match case.speeds {
                Speeds::StatesFile => "states file",
                Speeds::Spline => "spline",
            },
            n
        ),
        &engine,
    );
    check_bounds(case, &model, &std, &pipeline, &engine, n);
}

/// Every standard column is one of the setup's reactions: nothing goes unchecked.
fn check_standard_columns(case: &Case, std: &Storage) {
    let mut want: Vec<String> = case
        .reactions
        .iter()
        .flat_map(|r| {
            COMPONENTS
                .iter()
                .map(move |c| format!("{}_on_{}_in_{}_{}", r.joint, r.child, r.frame_name, c))
        })
        .collect();
    want.sort();
    let mut got = std.labels.clone();
    got.sort();
    assert_eq!(got, want, "{}: the standard's columns", case.standard);
}

/// Diagnostic: the spline's speeds against the speeds the forward simulation integrated.
fn print_spline_speeds(model: &Model, states: &Storage, d: &Drivers) {
    let nc = model.coordinates.len();
    for (c, coord) in model.coordinates.iter().enumerate() {
        let u = states
            .column(&format!("{}_u", coord.name))
            .expect("speed column");
        let (mut worst, mut peak, mut at) = (0.0f64, 0.0f64, 0.0);
        for (f, &t) in d.times.iter().enumerate() {
            let i = states
                .times
                .iter()
                .position(|&s| (s - t).abs() <= SAME_TIME)
                .unwrap();
            let e = (d.qd[f * nc + c] - u[i]).abs();
            peak = peak.max(u[i].abs());
            if e > worst {
                worst = e;
                at = t;
            }
        }
        println!(
            "{}: spline speed of {} vs the states file's {}_u: max {:.2e} of peak, at t = {:.2} s",
            model.name,
            coord.name,
            coord.name,
            worst / peak,
            at
        );
    }
}

/// The pipeline's comparison with the standard (end frames left out), printed with the worst
/// column per frame near the ends and the worst frame between them.
fn pipeline_report(case: &Case, model: &Model, std: &Storage, ours: &Ours) -> Report {
    let (pipeline, per_frame) = compare(case, model, std, ours, END_FRAMES);
    let n = per_frame.len();
    let show: Vec<String> = per_frame
        .iter()
        .enumerate()
        .filter(|(f, _)| *f < END_FRAMES + 1 || f + END_FRAMES + 1 >= n)
        .map(|(f, e)| format!("t={:.2}: {e:.1e}", ours.times[f]))
        .collect();
    println!(
        "{}: pipeline, worst column per frame near the ends: {}",
        model.name,
        show.join(", ")
    );
    let interior = per_frame[END_FRAMES..n - END_FRAMES]
        .iter()
        .fold(0.0f64, |a, &e| a.max(e));
    println!(
        "{}: pipeline, worst frame between the {} end frames: {interior:.2e}",
        model.name, END_FRAMES
    );
    print_report(
        &format!(
            "{} vs {} (pipeline: spline derivatives, {} of {} frames, {} left out at each end)",
            model.name,
            case.standard,
            n - 2 * END_FRAMES,
            n,
            END_FRAMES
        ),
        &pipeline,
    );
    pipeline
}

/// The drivers with OpenSim's kind of accelerations: q_dd from forward dynamics, u from the
/// states file where the case says so.
fn forward_dynamics_drivers(case: &Case, model: &Model, states: &Storage, d: &Drivers) -> Drivers {
    let nc = model.coordinates.len();
    let mut fd = d.clone();
    if let Speeds::StatesFile = case.speeds {
        for (c, coord) in model.coordinates.iter().enumerate() {
            let u = states.column(&format!("{}_u", coord.name)).unwrap();
            for (f, &t) in d.times.iter().enumerate() {
                let i = states
                    .times
                    .iter()
                    .position(|&s| (s - t).abs() <= SAME_TIME)
                    .unwrap();
                fd.qd[f * nc + c] = u[i];
            }
        }
    }
    fd.qdd = forward_dynamics_accelerations(model, &fd);
    fd
}

/// The frames of ours against the standard's, and both comparisons within their bounds (each
/// recorded with its frames and columns).
fn check_bounds(
    case: &Case,
    model: &Model,
    std: &Storage,
    pipeline: &Report,
    engine: &Report,
    n: usize,
) {
    // every frame of ours is a time of the standard (which repeats its last state, as the
    // states files do) and every time of the standard a frame of ours (`compare`)
    let distinct = 1 + std
        .times
        .windows(2)
        .filter(|w| (w[1] - w[0]).abs() > SAME_TIME)
        .count();
    assert_eq!(distinct, n, "{}: frames, ours and the standard", case.model);
    let columns = case.reactions.len() * COMPONENTS.len();
    assert_eq!((pipeline.len(), engine.len()), (columns, columns));
    for (what, report, frames, bound) in [
        (
            "pipeline, end frames left out",
            pipeline,
            n - 2 * END_FRAMES,
            case.pipeline_bound,
        ),
        (
            "forward-dynamics accelerations",
            engine,
            n,
            case.engine_bound,
        ),
    ] {
        myoforce_testkit::agreement(
            &format!("JR {} vs {} ({what})", model.name, case.standard),
            "of scale",
            myoforce_testkit::worst_of(report.iter().map(|r| r.1)),
            bound,
            frames,
            report.len(),
        );
    }
    let mut bad = failures(pipeline, case.pipeline_bound);
    bad.extend(
        failures(engine, case.engine_bound)
            .into_iter()
            .map(|s| format!("{s} (FD)")),
    );
    assert!(
        bad.is_empty(),
        "{}: columns beyond their bounds: {bad:?}",
        case.model
    );
}

#[test]
fn single_pin_joint_reactions_match_opensim() {
    check(&SINGLE_PIN);
}

#[test]
fn double_pendulum_3d_joint_reactions_match_opensim() {
    check(&DOUBLE_PENDULUM_3D);
}
