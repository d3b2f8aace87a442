"""Muscle lengths and moment arms over a sweep of each coordinate, by OpenSim 4.6, for the test
crates/myoforce-osim/tests/path_sweeps.rs: Gait2392, Rajagopal2016 (WrapCylinders, patella
coupled to the knee) and Arm26 (WrapCylinders, WrapEllipsoids). Every unlocked coordinate that
some muscle crosses is swept over its range (the others at their defaults, the model
assembled so that coupled coordinates follow); at every pose, every muscle's length
(Muscle.getLength) and its moment arm (Muscle.computeMomentArm) about every coordinate it
crosses. A coordinate a CoordinateCouplerConstraint makes dependent is not swept nor asked
about: its muscles are asked about the coupler's independent coordinate, as OpenSim's moment
arm carries the coupling. Called by tools/opensim_references.py; runs alone too:

    python3 tools/opensim_path_sweeps.py [OUTDIR]
"""
import math
import os
import sys

import opensim as osim

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from opensim_tables import folders, inverse_dynamics, path_table, set_pose, write_sto  # noqa: E402

# poses per swept coordinate
STEPS = 7

MODELS = [
    ("gait2392", os.path.join("osm-Models", "Gait2392_Simbody", "gait2392_thelen2003muscle.osim")),
    ("rajagopal2016", os.path.join("osm-Models", "Rajagopal", "Rajagopal2016.osim")),
    ("arm26", os.path.join("osm-Models", "Arm26", "arm26.osim")),
]


def coupled(model):
    """dependent coordinate -> independent coordinate, of the model's coupler constraints"""
    out = {}
    cs = model.getConstraintSet()
    for i in range(cs.getSize()):
        c = osim.CoordinateCouplerConstraint.safeDownCast(cs.get(i))
        if c is None or not c.get_isEnforced():
            continue
        names = c.getIndependentCoordinateNames()
        if names.getSize() == 1:
            out[c.getDependentCoordinateName()] = names.get(0)
    return out


def crossed_coordinates(model, muscle, dependent):
    """the coordinates between the bodies of a muscle's path points, a dependent coordinate
    replaced by its independent one"""
    chains = {}
    joints = model.getJointSet()
    parent_of = {}
    for j in range(joints.getSize()):
        jt = joints.get(j)
        child = jt.getChildFrame().findBaseFrame().getName()
        parent = jt.getParentFrame().findBaseFrame().getName()
        names = [jt.get_coordinates(k).getName() for k in range(jt.numCoordinates())]
        parent_of[child] = (parent, names)

    def chain(body):
        if body not in chains:
            if body in parent_of:
                parent, names = parent_of[body]
                chains[body] = set(names) | chain(parent)
            else:
                chains[body] = set()
        return chains[body]

    pps = muscle.getGeometryPath().getPathPointSet()
    sets = [chain(pps.get(k).getParentFrame().findBaseFrame().getName()) for k in range(pps.getSize())]
    cross = set.union(*sets) - set.intersection(*sets)
    out = set()
    for c in cross:
        out.add(dependent.get(c, c))
    return out


def write_model(root, out, name, rel):
    model = osim.Model(os.path.join(root, rel))
    state = model.initSystem()
    coords = model.getCoordinateSet()
    cnames = [coords.get(i).getName() for i in range(coords.getSize())]
    dependent = coupled(model)
    muscles = model.getMuscles()
    mnames = [muscles.get(i).getName() for i in range(muscles.getSize())]
    crossed = {m: sorted(crossed_coordinates(model, muscles.get(m), dependent)) for m in mnames}
    swept = [c for c in cnames
             if c not in dependent and not coords.get(c).getDefaultLocked()
             and any(c in crossed[m] for m in mnames)]
    poses = [{}]
    for c in swept:
        co = coords.get(c)
        lo, hi = co.getRangeMin(), co.getRangeMax()
        for k in range(STEPS):
            poses.append({c: lo + (hi - lo) * k / (STEPS - 1)})
    labels, rows = path_table(model, state, poses, {m: crossed[m] for m in mnames},
                              lambda c: c.getDefaultValue())
    path = os.path.join(out, "%s_path_sweep_opensim4.6.sto" % name)
    write_sto(path, "muscle path sweep of %s" % rel, labels, rows)
    print("wrote", path, "(%d poses, %d muscles, swept: %s)" % (len(rows), len(mnames), " ".join(swept)))


def write_rajagopal_id(root, out):
    """Inverse dynamics of Rajagopal2016 (patella coupled to the knee) over a synthetic motion
    of the legs (1 s, 100 Hz, the model assembled at each sample so that the patella's
    coordinates follow the knees), no external loads, muscles excluded, no filter. OpenSim's
    inverse dynamics ignores constraints: it reports each coordinate's own generalized force,
    the patella's included."""
    rel = os.path.join("osm-Models", "Rajagopal", "Rajagopal2016.osim")
    model = osim.Model(os.path.join(root, rel))
    state = model.initSystem()
    coords = model.getCoordinateSet()
    cnames = [coords.get(i).getName() for i in range(coords.getSize())]
    rows = []
    for k in range(101):
        t = 0.01 * k
        pose = {}
        for side, phase in (("r", 0.0), ("l", math.pi)):
            pose["hip_flexion_" + side] = 0.3 + 0.5 * math.sin(2 * math.pi * t + phase)
            pose["knee_angle_" + side] = 0.8 + 0.6 * math.sin(2 * math.pi * t + phase + 1.0)
            pose["ankle_angle_" + side] = 0.1 + 0.3 * math.sin(2 * math.pi * t + phase + 2.0)
        pose["pelvis_ty"] = 0.95 + 0.02 * math.sin(4 * math.pi * t)
        rows.append([t] + set_pose(model, state, pose, lambda c: c.getDefaultValue()))
    motion = os.path.join(out, "rajagopal2016_legs_motion.mot")
    write_sto(motion, "legs", cnames, rows)
    inverse_dynamics(out, "rajagopal2016_legs_ID_opensim4.6.sto", os.path.join(root, rel), motion, None,
                     -1, 0.0, 1.0)


def write(root, out):
    for name, rel in MODELS:
        write_model(root, out, name, rel)
    write_rajagopal_id(root, out)


if __name__ == "__main__":
    write(*folders())
