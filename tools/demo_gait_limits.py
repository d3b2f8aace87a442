#!/usr/bin/env python3
"""What sets the built-in limb's peak hip contact force on the measured demo walk: the walk's
joint moments against a healthy walker's, and the mapping onto the limb's proportions.

    python3 tools/demo_gait_limits.py [--myoforce target/release/myoforce] [--work DIR]

Two gait2392 walks, each mapped onto the four limbs by tools/kneegc4_demo_gait.py's mapping
(the built-in demo gait is `og3`, angles, byte for byte):
- og3: JW's walk (Knee Grand Challenge, total knee replacement), as the built-in demo;
- subject01: OpenSim's gait2392 example walk (subject01_walk1, healthy, 72.6 kg, body weight
  taken as the model's mass x g), the right-leg cycle from the heel strike at 0.617 s to the
  next (20 N threshold), its GRF interpolated at the IK's 60 Hz frames;
and two mappings: `angles` (the built-in one: JW's hip, knee and ankle angles on the limb)
and `hip-ankle` (hip and knee flexion re-solved so that the limb's hip-to-ankle vector is the
walker's x the leg-length ratio, the foot's pitch kept; measured only, not adopted).
Per walk it prints the walker's own inverse-dynamics moments (N m/kg; og3: `myoforce
inverse-dynamics` of the knee-gc4 study's model and IK, 6 Hz; subject01: OpenSim's
std_subject01_InverseDynamics.sto), per variant and subject the limb's moments divided by
the leg-length ratio k (equal to the walker's if the mapping kept them) and the p = 2 peak hip
contact force (`myoforce run --criterion polynomial:2`, muscle activities) in the first and
second half of stance. Files and summary.json go to --work (target/tmp/demo_gait_limits).
Python 3 and numpy only.
"""

import argparse
import json
import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import kneegc4_demo_gait as kg  # noqa: E402
gd = kg.gd
SHARED = os.path.join(os.environ.get("MYOFORCE_SHARED_DATA",
                                     os.path.join(REPO, "..", "shared", "data")))
S01 = os.path.join(SHARED, "osc-ID-tests")
S01_MASS_KG = 72.6  # subject01.osim's bodies
# (label, limb coordinate, sign): the positive side of each moment of the table
MOMENTS = [("hip ext", "hip_flexion", -1), ("hip flex", "hip_flexion", 1),
           ("hip abd", "hip_adduction", -1), ("knee ext", "knee_flexion", -1),
           ("ankle DF", "ankle_flexion", 1), ("ankle PF", "ankle_flexion", -1)]
# the walker's gait2392 coordinate and its sign against the limb's
GAIT2392 = {"hip_flexion": ("hip_flexion_r", 1), "hip_adduction": ("hip_adduction_r", 1),
            "knee_flexion": ("knee_angle_r", -1), "ankle_flexion": ("ankle_angle_r", 1)}


def read_table(path):
    """An OpenSim Storage or .mot with any padding around its fields."""
    lines = open(path).read().split("\n")
    i = next(n for n, ln in enumerate(lines) if ln.strip() == "endheader")
    head = [h.strip() for h in lines[i + 1].split("\t") if h.strip()]
    data = np.array([[float(x) for x in ln.split()] for ln in lines[i + 2:] if ln.strip()])
    return {h: data[:, k] for k, h in enumerate(head)}


def subject01_cycle(myoforce, work):
    model = os.path.join(work, "subject01.toml")
    kg.run([myoforce, "convert", "--model", os.path.join(S01, "subject01.osim"), "--out", model])
    ik = read_table(os.path.join(S01, "subject01_walk1_ik.mot"))
    grf = read_table(os.path.join(S01, "subject01_walk1_grf.mot"))
    tg, fy = grf["time"], grf["ground_force_vy"]
    on = np.nonzero((fy[1:] > kg.THRESHOLD_N) & (fy[:-1] <= kg.THRESHOLD_N))[0] + 1
    hs1, hs2 = [tg[i] for i in on if tg[i] > ik["time"][0]][:2]

    def load_at(times):
        cols = [[f"ground_force_v{c}" for c in "xyz"], [f"ground_force_p{c}" for c in "xyz"],
                [f"ground_torque_{c}" for c in "xyz"]]
        F, P, T = (np.stack([np.interp(times, tg, grf[c]) for c in cs], axis=1) for cs in cols)
        off = F[:, 1] <= kg.THRESHOLD_N
        F[off] = 0.0
        T[off] = 0.0
        return F, P, T
    cyc = kg.gait2392_cycle(kg.jw_geometry(model), ik, hs1, hs2, load_at)
    ref = read_table(os.path.join(S01, "std_subject01_InverseDynamics.sto"))
    own = {c: (ref["time"], s * ref[f"{g}_moment"] / S01_MASS_KG)
           for c, (g, s) in GAIT2392.items()}
    return cyc, S01_MASS_KG * gd.G, own, (hs1, hs2)


def og3_cycle(myoforce, work):
    model, ik, grf = kg.prepare(myoforce, work)
    hs1, hs2 = kg.heel_strikes(grf)
    cyc = kg.gait2392_cycle(kg.jw_geometry(model), ik, hs1, hs2,
                            lambda times: kg.right_foot_load(grf, times))
    og3 = os.path.join(work, "og3")
    kg.run([myoforce, "inverse-dynamics", "--model", model,
            "--motion", os.path.join(og3, "jw_ngait_og3_ik.mot"),
            "--external-loads", os.path.join(og3, "jw_ngait_og3_grf.xml"),
            "--lowpass", str(kg.CUTOFF_HZ), "--filter", "butterworth",
            "--out", os.path.join(work, "id_JW")])
    ref = read_table(os.path.join(work, "id_JW", "generalized_forces.sto"))
    mass = 66.7  # the knee-gc4 study's scaled model (jw_scale_setup.xml)
    own = {c: (ref["time"], s * ref[g] / mass) for c, (g, s) in GAIT2392.items()}
    return cyc, kg.JW_BW_N, own, (hs1, hs2)


def stance_peaks(pc, value):
    """Largest value in stance (before toe-off) and where (% of the cycle)."""
    i = int(np.argmax(value))
    return value[i], pc[i]


def limb_run(myoforce, out, name, cols, motion, load):
    """Write the trial, a model of the built-in limb reading its load, run p = 2 and ID."""
    grf_file = f"grf_{name}.mot"
    kg.write_trial(out, name, cols, motion, load, grf_file)
    model = os.path.join(out, f"lower_limb_{name}.toml")
    kg.run([myoforce, "convert", "--model", f"builtin:{name}", "--out", model])
    text = open(model).read().replace(f'data = "lower_limb_{name}_loads.sto"',
                                      f'data = "{grf_file}"')
    for part in ("f", "p", "t"):
        names = [f"ground_force_v{c}" if part == "f" else
                 f"ground_force_p{c}" if part == "p" else f"ground_torque_{c}" for c in "xyz"]
        text = text.replace(", ".join(f'"grf_{part}{c}"' for c in "xyz"),
                            ", ".join(f'"{n}"' for n in names))
    assert grf_file in text and "grf_fx" not in text, "the model's load did not take the file"
    open(model, "w").write(text)
    motion_file = os.path.join(out, f"demo_gait_{name}.mot")
    kg.run([myoforce, "run", "--model", model, "--motion", motion_file,
            "--criterion", "polynomial:2", "--out", os.path.join(out, f"run_{name}")])
    kg.run([myoforce, "inverse-dynamics", "--model", model, "--motion", motion_file,
            "--out", os.path.join(out, f"id_{name}")])
    jr = read_table(os.path.join(out, f"run_{name}", "joint_reactions_BW.sto"))
    hip = np.sqrt(sum(jr[f"hip_on_thigh_in_ground_f{c}"] ** 2 for c in "xyz"))
    ids = read_table(os.path.join(out, f"id_{name}", "generalized_forces.sto"))
    return jr["time"], hip, ids


def same_as_builtin(out, name):
    """og3 mapped by angles is the built-in demo gait: its files must equal models/'s."""
    for mine, builtin in ((f"demo_gait_{name}.mot", f"demo_gait_{name}.mot"),
                          (f"grf_{name}.mot", f"demo_grf_{name}.mot")):
        with open(os.path.join(out, mine), "rb") as a, \
                open(os.path.join(REPO, "models", builtin), "rb") as b:
            if a.read() != b.read():
                sys.exit(f"{mine} differs from models/{builtin}: not the built-in mapping")


def moment_peaks(pc, stance, value_of):
    """{label: (peak N m/kg, % of the cycle)} over stance."""
    return {label: stance_peaks(pc[stance], sign * value_of(coord)[stance])
            for label, coord, sign in MOMENTS}


def moments_row(peaks):
    return ", ".join(f"{label} {v:.2f}@{p:.0f}%" for label, (v, p) in peaks.items())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--myoforce", default=os.path.join(REPO, "target", "release", "myoforce"))
    ap.add_argument("--work", default=os.path.join(REPO, "target", "tmp", "demo_gait_limits"))
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    summary = {}
    for walk, build in (("og3", og3_cycle), ("subject01", subject01_cycle)):
        cyc, bw_n, own, (hs1, hs2) = build(args.myoforce, os.path.join(args.work, walk))
        n = len(cyc["times"])
        toe_off = 100 * (np.nonzero(cyc["stance"])[0][-1] + 1) / n
        t_own, _ = own["hip_flexion"]
        pc_own = (t_own - hs1) / (hs2 - hs1) * 100
        st_own = (pc_own >= 0) & (pc_own < toe_off)
        print(f"{walk}: cycle {hs1:.4f}-{hs2:.4f} s, {n} frames, toe-off at {toe_off:.1f} %; "
              f"its own inverse dynamics (N m/kg, stance peaks):")
        own_peaks = moment_peaks(pc_own, st_own, lambda c: own[c][1])
        print("  " + moments_row(own_peaks))
        summary[walk] = {"own_moments": own_peaks}
        for mapping in ("angles", "hip-ankle"):
            out = os.path.join(args.work, walk, mapping)
            os.makedirs(out, exist_ok=True)
            for name in gd.ORDER:
                cols, motion, load, _, k, _ = kg.limb_trial(cyc, name, bw_n,
                                                            hip_to_ankle=mapping == "hip-ankle")
                t, hip, ids = limb_run(args.myoforce, out, name, cols, motion, load)
                if walk == "og3" and mapping == "angles":
                    same_as_builtin(out, name)
                pc = t / t[-1] * 100
                st = pc < toe_off
                mass = gd.SUBJECTS[name]["mass"]
                first = stance_peaks(pc[pc < 35], hip[pc < 35])
                second = stance_peaks(pc[(pc >= 35) & st], hip[(pc >= 35) & st])
                peaks = moment_peaks(pc, st, lambda c: ids[c] / (mass * k))
                print(f"  {mapping:9s} {name}: hip contact force p = 2 peaks {first[0]:.2f} BW "
                      f"at {first[1]:.0f} %, {second[0]:.2f} BW at {second[1]:.0f} %, mean "
                      f"{hip.mean():.2f} BW; moments / k: " + moments_row(peaks))
                summary[walk][f"{mapping} {name}"] = {
                    "hip_first_bw": first, "hip_second_bw": second,
                    "hip_mean_bw": float(hip.mean()), "moments_over_k": peaks}
    with open(os.path.join(args.work, "summary.json"), "w") as fh:
        json.dump(summary, fh, indent=1, default=float)
    print(f"summary in {os.path.join(args.work, 'summary.json')}")


if __name__ == "__main__":
    main()
