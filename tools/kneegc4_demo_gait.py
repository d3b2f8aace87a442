#!/usr/bin/env python3
"""The built-in limb's demo gait: one measured gait cycle of the Knee Grand Challenge's subject
JW (jw_ngait_og3, right leg) mapped onto the dissertation's four-segment left limb.

Writes models/demo_gait_{HSR,PFL,KWR,IBL}.mot (joint angles) and models/demo_grf_*.mot (the
ground reaction on the left foot) from ../shared/data/kneeGC4-AnyBody, reproducibly:

    python3 tools/kneegc4_demo_gait.py [--myoforce target/release/myoforce] [--out models]

Steps (every choice fixed before any hip force was computed; models/README.md gives the
reasons):
1. JW's joint angles: the knee-gc4 study's own preparation, run as its commands
   (`myoforce c3d`, `myoforce scale`, `myoforce ik`): gait2392 scaled to JW on the quiet
   standing of jw_2legsquat1, then IK of og3's markers (models/studies/knee-gc4.toml).
2. The cycle: the one complete right-leg cycle of og3 with its stance on a plate, from the
   right heel strike on plate 2 to the next one on plate 3 (vertical force above 20 N, the
   study's threshold); the IK's own frames (120 Hz) inside it, time from 0.
3. Coordinates low-passed at 6 Hz (4th-order zero-lag Butterworth over the whole trial, then
   cut), as the knee study's baseline (OpenSim's gait2392 inverse dynamics example).
4. Mapping, mirrored (JW's measured side is the right, the limb is a left one; the lab's
   lateral axis is reversed): the hip's three angles as they are (both models flex, adduct
   and rotate in the same order about the same anatomical axes); knee_flexion =
   -knee_angle_r; ankle_flexion = ankle_angle_r; pelvis tilt, list and rotation negated
   (the limb's pelvis axes point the other way after the mirror); knee and ankle
   ad-/abduction and rotation 0 (gait2392 has no such knee coordinate and its subtalar axis
   is none of the limb's axes; the limb balances them by the joint).
5. The pelvis (the limb's origin is midway between the hip centres): JW's hip-centre midpoint
   in the lab, mirrored, scaled by the ratio of leg lengths (thigh + shank of the subject,
   Tab A.1, to JW's femur + tibia in the scaled gait2392), the start moved to x = y = 0.
6. The ground reaction: the plates under JW's right foot (they are never loaded together),
   taken at the motion's times, mirrored, force and free torque scaled by the subject's body
   weight over JW's 645 N (the plates' median in the standing trials); the centre of pressure
   placed relative to the limb's ankle centre as it lay relative to JW's ankle centre (gait2392
   forward kinematics), that offset scaled by the leg-length ratio.
Python 3 and numpy only.
"""

import argparse
import math
import os
import subprocess
import sys
import tomllib

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(REPO, "models"))
import generate_demo as gd  # noqa: E402  (the limb's subjects and forward kinematics)

DATA = os.path.join(os.environ.get("MYOFORCE_SHARED_DATA", os.path.join(REPO, "..", "shared", "data")),
                    "kneeGC4-AnyBody")
STUDY = os.path.join(REPO, "models", "studies", "knee-gc4")
JW_BW_N = 645.0
THRESHOLD_N = 20.0
CUTOFF_HZ = 6.0
DEG = math.pi / 180.0
# gait2392 ground (x forward, y up, z right) -> the limb's lab (x forward, y left, z up),
# mirrored: JW's right becomes the limb's left (det = -1)
MIRROR = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])


def read_storage(path):
    lines = open(path).read().split("\n")
    i = lines.index("endheader")
    head = lines[i + 1].split("\t")
    data = np.array([[float(x) for x in ln.split("\t")] for ln in lines[i + 2:] if ln.strip()])
    return {h: data[:, k] for k, h in enumerate(head)}


def run(cmd):
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def prepare(myoforce, work):
    """The knee study's preparation (models/studies/knee-gc4.toml): scale, then IK of og3."""
    static = os.path.join(work, "static")
    og3 = os.path.join(work, "og3")
    run([myoforce, "c3d", os.path.join(DATA, "jw_2legsquat1", "jw_2legsquat1.c3d"),
         "--out", static, "--axes=-y,z,-x"])
    run([myoforce, "scale", os.path.join(STUDY, "jw_scale_setup.xml"),
         "--markers", os.path.join(static, "jw_2legsquat1.trc"), "--out", static])
    run([myoforce, "c3d", os.path.join(DATA, "jw_ngait_og3", "jw_ngait_og3.c3d"),
         "--out", og3, "--axes=-x,z,y"])
    model = os.path.join(static, "JW_scaled.toml")
    run([myoforce, "ik", "--model", model, "--markers", os.path.join(og3, "jw_ngait_og3.trc"),
         "--weights", os.path.join(STUDY, "jw_ik_tasks.xml"), "--out", og3])
    return (model, read_storage(os.path.join(og3, "jw_ngait_og3_ik.mot")),
            read_storage(os.path.join(og3, "jw_ngait_og3_grf.mot")))


def butter_lowpass_filtfilt(x, fc, fs):
    """2nd-order Butterworth (bilinear, prewarped) forward and backward: 4th order, zero lag;
    ends padded by odd reflection over one second."""
    w = math.tan(math.pi * fc / fs)
    k = 1.0 + math.sqrt(2.0) * w + w * w
    b = np.array([w * w, 2 * w * w, w * w]) / k
    a = np.array([1.0, 2 * (w * w - 1) / k, (1 - math.sqrt(2.0) * w + w * w) / k])
    n = min(len(x) - 1, int(fs))
    xp = np.concatenate([2 * x[0] - x[n:0:-1], x, 2 * x[-1] - x[-2:-n - 2:-1]])

    def one_pass(u):
        y = np.empty_like(u)
        y[0] = y[1] = u[0]
        for i in range(2, len(u)):
            y[i] = b[0] * u[i] + b[1] * u[i - 1] + b[2] * u[i - 2] - a[1] * y[i - 1] - a[2] * y[i - 2]
        return y

    y = one_pass(one_pass(xp)[::-1])[::-1]
    return y[n:n + len(x)]


def natural_spline(xk, yk):
    """OpenSim's SimmSpline (a natural cubic spline) through the knots."""
    xk, yk = np.asarray(xk, float), np.asarray(yk, float)
    n = len(xk)
    h = np.diff(xk)
    A = np.zeros((n, n))
    r = np.zeros(n)
    A[0, 0] = A[-1, -1] = 1.0
    for i in range(1, n - 1):
        A[i, i - 1], A[i, i], A[i, i + 1] = h[i - 1], 2 * (h[i - 1] + h[i]), h[i]
        r[i] = 6 * ((yk[i + 1] - yk[i]) / h[i] - (yk[i] - yk[i - 1]) / h[i - 1])
    m = np.linalg.solve(A, r)

    def f(x):
        i = np.clip(np.searchsorted(xk, x) - 1, 0, n - 2)
        t0, t1 = x - xk[i], xk[i + 1] - x
        return (m[i] * t1**3 + m[i + 1] * t0**3) / (6 * h[i]) + \
            (yk[i] / h[i] - m[i] * h[i] / 6) * t1 + (yk[i + 1] / h[i] - m[i + 1] * h[i] / 6) * t0
    return f


def jw_geometry(model_toml):
    """From the scaled gait2392: the hip centre in the pelvis, the knee's translation splines,
    the ankle in the tibia (gait2392 frames, m)."""
    with open(model_toml, "rb") as fh:
        model = tomllib.load(fh)
    joints = {j["name"]: j for j in model["joint"]}
    knee = joints["knee_r"]
    splines = [natural_spline(t["function"]["x"], t["function"]["y"]) for t in knee["translation"]]
    assert [t["axis"] for t in knee["translation"]] == [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    return dict(hip=np.array(joints["hip_r"]["location_in_parent"]), knee=splines,
                ankle=np.array(joints["ankle_r"]["location_in_parent"]))


def jw_kinematics(q, geo):
    """gait2392's pelvis, hip and knee (lab frame of the IK, x forward, y up, z right): the
    hip-centre midpoint, the right ankle centre and the right hip centre, (n,3) each."""
    rot = gd.rot
    Rp = gd.mm(gd.mm(rot([0, 0, 1], q["pelvis_tilt"] * DEG), rot([1, 0, 0], q["pelvis_list"] * DEG)),
               rot([0, 1, 0], q["pelvis_rotation"] * DEG))
    pp = np.stack([q["pelvis_tx"], q["pelvis_ty"], q["pelvis_tz"]], axis=1)
    mid = pp + gd.mv(Rp, geo["hip"] * np.array([1.0, 1.0, 0.0]))
    hip = pp + gd.mv(Rp, geo["hip"])
    Rf = gd.mm(gd.mm(gd.mm(Rp, rot([0, 0, 1], q["hip_flexion_r"] * DEG)),
                     rot([1, 0, 0], q["hip_adduction_r"] * DEG)),
               rot([0, 1, 0], q["hip_rotation_r"] * DEG))
    qk = q["knee_angle_r"] * DEG
    knee = hip + gd.mv(Rf, np.stack([geo["knee"][0](qk), geo["knee"][1](qk), 0 * qk], axis=1))
    Rt = gd.mm(Rf, rot([0, 0, 1], qk))
    ankle = knee + gd.mv(Rt, geo["ankle"])
    return mid, ankle, hip


def heel_strikes(grf):
    """Times of the right foot's first contact on plate 2 and on plate 3."""
    t = grf["time"]
    out = []
    for plate in ("plate2_calcn_r", "plate3_calcn_r"):
        on = np.nonzero(grf[plate + "_force_vy"] > THRESHOLD_N)[0]
        out.append(t[on[0]])
    return out


def right_foot_load(grf, times):
    """Force, centre of pressure and free torque of the right-foot plates at `times` (the
    plates' samples at those instants; gait2392 lab frame)."""
    idx = np.searchsorted(grf["time"], times - 1e-9)
    F = np.zeros((len(times), 3))
    P = np.zeros((len(times), 3))
    T = np.zeros((len(times), 3))
    for plate in ("plate2_calcn_r", "plate3_calcn_r"):
        f = np.stack([grf[f"{plate}_force_v{c}"][idx] for c in "xyz"], axis=1)
        loaded = f[:, 1] > 0.0
        assert not (loaded & (F[:, 1] > 0.0)).any(), "two plates under the right foot at once"
        F[loaded] = f[loaded]
        P[loaded] = np.stack([grf[f"{plate}_force_p{c}"][idx] for c in "xyz"], axis=1)[loaded]
        T[loaded] = np.stack([grf[f"{plate}_torque_{c}"][idx] for c in "xyz"], axis=1)[loaded]
    return F, P, T


def gait2392_cycle(geo, ik, hs1, hs2, load_at):
    """One right-leg cycle of a gait2392 walk from its heel strike hs1 to the next hs2 (s),
    mirrored into the limb's lab: the limb angles (deg), JW's hip-centre midpoint, right hip
    and right ankle centres, and the right foot's load (`load_at(times)` gives force, centre
    of pressure and free torque in the IK's lab)."""
    t_all = ik["time"]
    fs = 1.0 / np.median(np.diff(t_all))
    q = {k: butter_lowpass_filtfilt(v, CUTOFF_HZ, fs) for k, v in ik.items() if k != "time"}
    sel = (t_all >= hs1 - 1e-9) & (t_all <= hs2 + 1e-9)
    times = t_all[sel]
    q = {k: v[sel] for k, v in q.items()}
    mid, ankle, hip = jw_kinematics(q, geo)
    F, P, T = load_at(times)
    zero = 0 * times
    angles = {
        "pelvis_tilt": -q["pelvis_tilt"], "pelvis_list": -q["pelvis_list"],
        "pelvis_rotation": -q["pelvis_rotation"],
        "hip_flexion": q["hip_flexion_r"], "hip_adduction": q["hip_adduction_r"],
        "hip_rotation": q["hip_rotation_r"],
        "knee_flexion": -q["knee_angle_r"], "knee_adduction": zero, "knee_rotation": zero,
        "ankle_flexion": q["ankle_angle_r"], "ankle_adduction": zero, "ankle_rotation": zero,
    }
    return dict(times=times, fs=fs, angles=angles, mid=mid @ MIRROR.T, ankle=ankle @ MIRROR.T,
                hip=hip @ MIRROR.T, F=F @ MIRROR.T, P=P @ MIRROR.T,
                T=-(T @ MIRROR.T),          # an axial vector under a reflection
                stance=F[:, 1] > 0.0,
                leg=abs(geo["knee"][1](0.0)) + np.linalg.norm(geo["ankle"]))


def keep_hip_to_ankle(angles, pel, geo, target):
    """Hip and knee flexion re-solved per frame (Gauss-Newton, least squares) so that the
    limb's hip-to-ankle vector is `target`, ankle flexion so that the foot's long axis keeps
    its pitch; the other angles as they are (deg)."""
    def fk(a):
        qr = {c: a[c] * DEG for c in a}
        qr.update(pelvis_tx=pel[:, 0], pelvis_ty=pel[:, 1], pelvis_tz=pel[:, 2])
        return gd.forward_kinematics(qr, geo)

    def leg(a):
        r = fk(a)
        return r["foot"][1] - r["thigh"][1]

    a = {c: v.copy() for c, v in angles.items()}
    pitch = fk(a)["foot"][0][:, 2, 1]
    h = 0.01
    for _ in range(8):
        e = leg(a) - target
        jac = np.stack([(leg({**a, c: a[c] + h}) - target - e) / h
                        for c in ("hip_flexion", "knee_flexion")], axis=2)
        dx = np.stack([np.linalg.lstsq(jac[i], -e[i], rcond=None)[0] for i in range(len(e))])
        a["hip_flexion"] = a["hip_flexion"] + dx[:, 0]
        a["knee_flexion"] = a["knee_flexion"] + dx[:, 1]
    for _ in range(6):
        e = fk(a)["foot"][0][:, 2, 1] - pitch
        d = (fk({**a, "ankle_flexion": a["ankle_flexion"] + h})["foot"][0][:, 2, 1] - pitch - e) / h
        a["ankle_flexion"] = a["ankle_flexion"] - e / d
    return a, np.abs(leg(a) - target).max()


def limb_trial(cyc, name, body_weight_n, hip_to_ankle=False):
    """The cycle on subject `name`'s limb: its motion and load columns (gd's storage layouts),
    the limb's ankle centre, the leg-length ratio k and the force factor f. `hip_to_ankle`:
    keep the walker's hip-to-ankle vector (x k) in place of its hip and knee angles."""
    S = gd.SUBJECTS[name]
    k = (S["L_thigh"] + S["L_shank"]) / cyc["leg"]
    f = S["mass"] * gd.G / body_weight_n
    origin = cyc["mid"][0] * np.array([1.0, 1.0, 0.0])
    pel = k * (cyc["mid"] - origin)
    geo = gd.subject_geometry(name)
    angles = cyc["angles"]
    if hip_to_ankle:
        angles, _ = keep_hip_to_ankle(angles, pel, geo, k * (cyc["ankle"] - cyc["hip"]))
    qr = {c: angles[c] * DEG for c in angles}
    qr.update(pelvis_tx=pel[:, 0], pelvis_ty=pel[:, 1], pelvis_tz=pel[:, 2])
    ankle_limb = gd.forward_kinematics(qr, geo)["foot"][1]
    cop = ankle_limb + k * (cyc["P"] - cyc["ankle"])
    cop[~cyc["stance"]] = 0.0
    t0 = cyc["times"] - cyc["times"][0]
    cols = gd.storage_columns_motion()
    trans = {"pelvis_tx": pel[:, 0], "pelvis_ty": pel[:, 1], "pelvis_tz": pel[:, 2]}
    motion = np.column_stack([t0] + [angles[c] if c in angles else trans[c] for c in cols[1:]])
    load = np.column_stack([t0, f * cyc["F"], cop, f * k * cyc["T"]])
    return cols, motion, load, ankle_limb, k, f


def write_trial(out, name, cols, motion, load, grf_file=None):
    gd.write_storage(os.path.join(out, f"demo_gait_{name}.mot"), f"demo_gait_{name}", cols,
                     motion, True)
    gd.write_storage(os.path.join(out, grf_file or f"demo_grf_{name}.mot"), f"demo_grf_{name}",
                     gd.GRF_COLUMNS, load, False)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--myoforce", default=os.path.join(REPO, "target", "release", "myoforce"))
    ap.add_argument("--out", default=os.path.join(REPO, "models"))
    ap.add_argument("--work", default=os.path.join(REPO, "target", "tmp", "kneegc4_demo_gait"))
    args = ap.parse_args()
    model, ik, grf = prepare(args.myoforce, args.work)
    geo = jw_geometry(model)
    hs1, hs2 = heel_strikes(grf)
    cyc = gait2392_cycle(geo, ik, hs1, hs2, lambda times: right_foot_load(grf, times))
    times, stance = cyc["times"], cyc["stance"]
    toe_off = (np.nonzero(stance)[0][-1] + 1) / len(times)
    print(f"og3 right-leg cycle: heel strikes {hs1:.4f} s (plate 2) and {hs2:.4f} s (plate 3), "
          f"{len(times)} frames of {1 / cyc['fs']:.5f} s, stance {stance.sum()} frames "
          f"(toe-off at {100 * toe_off:.1f} %); JW leg length {cyc['leg']:.4f} m")
    # check of the mapping: the limb with JW's own segment lengths puts its ankle where
    # gait2392 puts JW's, mirrored (the rest is gait2392's knee translation, about 1 cm)
    angles, mid_b = cyc["angles"], cyc["mid"]
    qc = {c: angles[c] * DEG for c in angles}
    qc.update(pelvis_tx=mid_b[:, 0], pelvis_ty=mid_b[:, 1], pelvis_tz=mid_b[:, 2])
    jw_limb = dict(w=2 * abs(geo["hip"][2]), L_thigh=abs(geo["knee"][1](0.0)),
                   L_shank=np.linalg.norm(geo["ankle"]))
    off = np.abs(gd.forward_kinematics(qc, jw_limb)["foot"][1] - cyc["ankle"]).max(axis=0)
    print("mapping check: the limb with JW's lengths, ankle centre off gait2392's by at most "
          f"{1000 * off[0]:.1f}, {1000 * off[1]:.1f}, {1000 * off[2]:.1f} mm (lab x, y, z)")
    for name in gd.ORDER:
        cols, motion, load, ankle_limb, k, f = limb_trial(cyc, name, JW_BW_N)
        write_trial(args.out, name, cols, motion, load)
        bw = gd.SUBJECTS[name]["mass"] * gd.G
        print(f"{name}: leg-length ratio {k:.4f}, force factor {f:.4f}; peak vertical GRF "
              f"{(f * cyc['F'][:, 2]).max() / bw:.3f} BW; lowest limb ankle in stance "
              f"{ankle_limb[stance, 2].min():.4f} m "
              f"(JW's x k: {k * cyc['ankle'][stance, 2].min():.4f} m)")


if __name__ == "__main__":
    main()
