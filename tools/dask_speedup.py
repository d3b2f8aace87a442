"""A batch of 100 trials on a Dask LocalCluster with 1 and with 2 single-threaded worker
processes: the wall time of each (the cluster started beforehand), the speed-up, the machine's
load around each run, and the results compared byte for byte with `myoforce batch`'s.

    python3 tools/dask_speedup.py [--bin target/release/myoforce] [--trials 100] [--runs 1]
                                  [--workload demo|gait2392] [--data ../shared/data] [--work DIR]

The workloads, each trial one of the seven criteria of the dissertation's Tab 3.3 (criterion
and design variables) and a shift, cycled to the number of trials asked for:
- `demo`: the four built-in subjects over their demo walk (136 frames; about 12 ms a trial);
- `gait2392`: OpenSim's Joint Reaction tutorial trial (gait2392 subject01, its walk with the
  foot-floor loads and the weak residual actuators, 0.5-1.999 s at every 10th frame: 150
  frames), as a lab runs a subject's trial (about 0.1 s a trial on this machine).
`--runs N` measures N times, 1 worker then 2 each time, and prints every run.
"""
import argparse
import os
import subprocess
import tempfile
import time
from pathlib import Path

from dask.distributed import Client, LocalCluster

from myoforce.dask import run_manifest

here = Path(__file__).resolve().parent
CRITERIA = [
    ("polynomial:2", "activation"), ("polynomial:3", "activation"), ("linear", "activation"),
    ("soft-saturation:3", "activation"), ("minmax", "activation"), ("polynomial:2", "force"),
    ("polynomial:3", "stress"),
]
GAIT2392 = "osm-JointReactionTutorial-gait2392"
# gait2392's muscles have no PCSA, so no stress design there: its seventh is forces cubed
GAIT2392_CRITERIA = CRITERIA[:6] + [("polynomial:3", "force")]


def demo_trials(n):
    lines = []
    for k in range(n):
        subject = ["HSR", "PFL", "KWR", "IBL"][k % 4]
        criterion, design = CRITERIA[(k // 4) % len(CRITERIA)]
        shift = 0.005 * ((k // 28) % 4)
        lines.append(
            f'[[trial]]\nname = "t{k:03d}-{subject}"\nmodel = "builtin:{subject}"\n'
            f'criterion = "{criterion}"\ndesign = "{design}"\nshift = {shift}\n'
        )
    return "\n".join(lines)


def gait2392_trials(n, data):
    d = (data / GAIT2392).resolve()
    if not d.is_dir():
        raise SystemExit(f"{d}: not found; give the public data folder with --data")
    lines = [
        f'[defaults]\nmodel = "{d}/subject01_simbody_adjusted_StaticOp.osim"\n'
        f'motion = "{d}/subject01_walk1_Kinematics.sto"\n'
        f'external_loads = "{d}/foot_floor_loads.xml"\n'
        f'actuators = "{d}/gait2392_SO_weak_Residual_Actuators.xml"\n'
        "from = 0.5\nto = 1.999\nstep = 10\n"
    ]
    for k in range(n):
        criterion, design = GAIT2392_CRITERIA[k % len(GAIT2392_CRITERIA)]
        shift = 0.005 * ((k // len(GAIT2392_CRITERIA)) % 4)
        lines.append(
            f'[[trial]]\nname = "t{k:03d}-gait2392"\n'
            f'criterion = "{criterion}"\ndesign = "{design}"\nshift = {shift}\n'
        )
    return "\n".join(lines)


def masked(p: Path) -> bytes:
    """A file's bytes with the values of the measured times (solve_us, recruit_us, seconds)
    left out."""
    b = p.read_bytes()
    if p.suffix != ".json":
        return b
    return b"\n".join(
        l.split(b":")[0] if l.lstrip().startswith((b'"solve_us"', b'"recruit_us"', b'"seconds"')) else l
        for l in b.split(b"\n")
    )


def nothing(k):
    return k


def timed_batch(manifest, out, n):
    """Runs the manifest on a LocalCluster of `n` single-threaded worker processes (started
    beforehand); (seconds, summary, 1-minute load average before and after, seconds of as many
    empty tasks on the same cluster: Dask's own cost per task)."""
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(cluster) as client:
        client.wait_for_workers(n)
        load_before = os.getloadavg()[0]
        start = time.perf_counter()
        summary = run_manifest(client, manifest, out)
        seconds = time.perf_counter() - start
        load_after = os.getloadavg()[0]
        start = time.perf_counter()
        client.gather([client.submit(nothing, k, pure=False) for k in range(summary["n_trials"])])
        empty = time.perf_counter() - start
    return seconds, summary, load_before, load_after, empty


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", type=Path, default=None, help="myoforce, to compare with `batch`")
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("--workload", choices=["demo", "gait2392"], default="demo")
    ap.add_argument("--data", type=Path, default=here.parent.parent / "shared" / "data")
    ap.add_argument("--work", type=Path, default=None)
    args = ap.parse_args()

    work = (args.work or Path(tempfile.mkdtemp(prefix="myoforce-dask-"))).resolve()
    work.mkdir(parents=True, exist_ok=True)
    manifest = work / "batch.toml"
    if args.workload == "demo":
        manifest.write_text(demo_trials(args.trials))
    else:
        manifest.write_text(gait2392_trials(args.trials, args.data))

    ratios = []
    for run in range(1, args.runs + 1):
        times = {}
        for n in (1, 2):
            times[n], summary, before, after, empty = timed_batch(manifest, work / f"dask{n}", n)
            trial_s = sum(t["seconds"] for t in summary["trials"])
            print(
                f"run {run}, {n} worker(s): {times[n]:6.2f} s for {summary['n_trials']} trials "
                f"({summary['n_ok']} ok; the trials' own seconds sum to {trial_s:.2f}; as many "
                f"empty tasks {empty:.2f} s); load average before {before:.2f}, after {after:.2f} (1-minute)",
                flush=True,
            )
        ratios.append(times[1] / times[2])
        print(f"run {run}: speed-up 2 workers over 1: {ratios[-1]:.2f}x  (nproc {os.cpu_count()})", flush=True)
    if args.runs > 1:
        print("speed-ups: " + ", ".join(f"{r:.2f}x" for r in ratios))

    if args.bin:
        subprocess.run([str(args.bin), "batch", str(manifest), "--jobs", "2", "--out", str(work / "cli")], check=True, capture_output=True)
        for n in (1, 2):
            a, b = work / "cli", work / f"dask{n}"
            fa = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
            fb = sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
            assert fa == fb, "different files"
            diff = [f for f in fa if masked(a / f) != masked(b / f)]
            print(f"dask ({n} worker(s)) vs myoforce batch: {len(fa)} files, {len(diff)} differ (timings masked) {diff[:3]}")


# the workers (processes) import this module: only the main process runs the batch
if __name__ == "__main__":
    main()
