#!/usr/bin/env python3
"""make bench, the Python layer (bench/run.sh calls it):

1. skelnav.skeletonize_labels on a 384^3 volume of 120 labelled tubes (issue 27's "volume
   like that one"), against scikit-image's skeletonize_3d run label by label on each label's
   bounding box (padded by one voxel), measured in the same run; and kimimaro's figure quoted
   from issue 27 (3.9 s on that kind of volume; kimimaro is not a Debian package, so it is not
   run here). Targets (issue 27): >= 10x skimage, and >= 20x kimimaro's 3.9 s (<= 0.195 s).
2. python3 -m skelnav.batch over small phantoms on a local cluster of 1 and of 2 workers.

Medians of --repeats runs. Prints a markdown table (also written to --markdown when given).
    python3 bench/python/labels_bench.py --build BUILD_DIR [--repeats 3] [--markdown FILE]
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

KIMIMARO_S = 3.9  # issue 27: kimimaro.skeletonize on a 384^3 volume of 120 labelled tubes


def tube_volume(n=384, tubes=120, seed=27):
    """uint16 labels 1..tubes: each a tube of radius 3-6 voxels along a random 3-segment
    polyline; later tubes overwrite earlier ones where they cross (touching labels)."""
    rng = np.random.default_rng(seed)
    v = np.zeros((n, n, n), dtype=np.uint16)
    for label in range(1, tubes + 1):
        r = rng.uniform(3, 6)
        pts = [rng.uniform(10, n - 10, 3)]
        for _ in range(3):
            step = rng.normal(size=3)
            step *= rng.uniform(40, 90) / np.linalg.norm(step)
            pts.append(np.clip(pts[-1] + step, r + 2, n - r - 3))
        for a, b in zip(pts[:-1], pts[1:]):
            lo = np.maximum(np.floor(np.minimum(a, b) - r), 0).astype(int)
            hi = np.minimum(np.ceil(np.maximum(a, b) + r) + 1, n).astype(int)
            g = np.stack(np.meshgrid(*[np.arange(lo[d], hi[d]) for d in range(3)], indexing="ij"), -1).astype(float)
            ab = b - a
            t = np.clip(((g - a) @ ab) / (ab @ ab), 0, 1)
            inside = np.linalg.norm(g - (a + t[..., None] * ab), axis=-1) <= r
            block = v[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]
            block[inside] = label
    return v


CPU = {}  # fn -> the CPU times (s, all threads of this process) of median_time's runs


def median_time(fn, repeats):
    times, cpu = [], []
    result = None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        result = fn()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    CPU[id(times)] = cpu
    return statistics.median(times), times, result


def skimage_label_by_label(v):
    from scipy import ndimage
    from skimage.morphology import skeletonize_3d

    out = {}
    for label, box in enumerate(ndimage.find_objects(v), start=1):
        if box is None:
            continue
        box = tuple(slice(max(s.start - 1, 0), s.stop + 1) for s in box)
        crop = v[box] == label
        if crop.sum() >= 1000:
            out[label] = skeletonize_3d(crop)
    return out


def write_nrrd(path, mask):
    header = ("NRRD0004\ntype: uint8\ndimension: 3\nspace: left-posterior-superior\n"
              f"sizes: {mask.shape[0]} {mask.shape[1]} {mask.shape[2]}\n"
              "space directions: (1,0,0) (0,1,0) (0,0,1)\nspace origin: (0,0,0)\nendian: little\nencoding: raw\n\n")
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(np.asfortranarray(mask.astype(np.uint8)).tobytes(order="F"))


SPIN = "import time\nt = time.perf_counter()\nx = 0\nfor i in range(6_000_000): x += i * i\nprint(time.perf_counter() - t)"


def free_cores():
    """How many cores this run really has: a pure-CPU loop alone, then two at once in two
    processes (on an idle 2-core machine the two take as long as one; on a busy one, longer)."""
    one = float(subprocess.run([sys.executable, "-c", SPIN], capture_output=True, text=True).stdout)
    procs = [subprocess.Popen([sys.executable, "-c", SPIN], stdout=subprocess.PIPE, text=True) for _ in range(2)]
    two = [float(p.communicate()[0]) for p in procs]
    return one, two, 2 * one / max(two)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--build", default="build")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--threads", type=int, default=0, help="skeletonize_labels threads (0: all cores)")
    p.add_argument("--markdown")
    p.add_argument("--skip-batch", action="store_true")
    a = p.parse_args()
    sys.path.insert(0, os.path.join(os.path.abspath(a.build), "python"))
    import skelnav

    log = lambda s: print(f"[python bench {time.strftime('%H:%M:%S')}] {s}", file=sys.stderr, flush=True)
    log("generating 384^3 volume of 120 tubes")
    v = tube_volume()
    present = np.bincount(v.ravel())[1:]
    labelled = int((present >= 1000).sum())
    log(f"{labelled} labels of >= 1000 voxels, {int(present.sum()):,} labelled voxels")

    ours, ours_all, result = median_time(lambda: skelnav.skeletonize_labels(v, (1, 1, 1), threads=a.threads), a.repeats)
    log(f"skelnav.skeletonize_labels {ours:.3f} s ({', '.join(f'{t:.3f}' for t in ours_all)}), {len(result)} skeletons")
    one, one_all, _ = median_time(lambda: skelnav.skeletonize_labels(v, (1, 1, 1), threads=1), a.repeats)
    log(f"  1 thread {one:.3f} s")
    sk, sk_all, sk_result = median_time(lambda: skimage_label_by_label(v), a.repeats)
    log(f"skimage skeletonize_3d label by label {sk:.3f} s ({', '.join(f'{t:.3f}' for t in sk_all)}), {len(sk_result)} labels")
    cores = os.cpu_count()
    rows = [
        (f"skelnav.skeletonize_labels, threads={a.threads}" + (" (all cores)" if a.threads == 0 else ""), ours, ours_all),
        ("skelnav.skeletonize_labels, 1 thread", one, one_all),
        ("skimage skeletonize_3d, label by label (1 thread)", sk, sk_all),
    ]
    region_voxels = sum(s.region_voxels for s in result.values())
    lines = [f"Volume: 384^3 uint16, 120 tubes (radius 3-6 voxels, random 3-segment polylines, crossing ones touch), "
             f"{labelled} labels >= 1000 voxels ({region_voxels:,} region voxels skeletonized); {cores} cores "
             f"({len(os.sched_getaffinity(0))} usable by this process); medians of {a.repeats} runs; CPU: the process's "
             "CPU time over all its threads (less sensitive than wall time to other work on the machine).", "",
             "| run | median wall (s) | median CPU (s) | runs, wall (s) |", "|---|---|---|---|"]
    lines += [f"| {name} | {m:.3f} | {statistics.median(CPU[id(ts)]):.3f} | {', '.join(f'{t:.3f}' for t in ts)} |"
              for name, m, ts in rows]
    lines += ["", f"- skelnav throughput: {region_voxels / ours / 1e6:.2f} M region voxels/s (all cores), "
              f"{region_voxels / one / 1e6:.2f} M/s (1 thread)"]
    lines += ["", f"- skimage / skelnav (all cores): **{sk / ours:.1f}x** (target >= 10x); 1 thread against 1 thread: "
              f"{sk / one:.1f}x",
              f"- kimimaro's figure quoted in issue 27: {KIMIMARO_S} s on a volume like this one, i.e. "
              f"**{KIMIMARO_S / ours:.1f}x** ours (target >= 20x, i.e. <= {KIMIMARO_S / 20:.3f} s; kimimaro is not "
              "run here: not a Debian package, and not the same machine's measurement)"]

    if not a.skip_batch:
        import re
        from scipy import ndimage

        with tempfile.TemporaryDirectory() as d:
            inputs = []
            log("batch: writing 12 phantoms (192^3 masks, one thick tube each)")
            for i in range(12):
                m = ndimage.binary_dilation(tube_volume(n=192, tubes=1, seed=100 + i) > 0, iterations=6)
                path = os.path.join(d, f"case{i}.nrrd")
                write_nrrd(path, m)
                inputs.append(path)
            batch_rows = []
            for workers in (1, 2):
                phases = []

                def run():
                    r = subprocess.run([sys.executable, "-m", "skelnav.batch", *inputs, "--out", os.path.join(d, "out"),
                                        "--workers", str(workers), "--mask", "--force"],
                                       env=dict(os.environ, PYTHONPATH=os.path.join(os.path.abspath(a.build), "python")),
                                       capture_output=True, text=True)
                    if r.returncode != 0:
                        raise RuntimeError(r.stderr)
                    phases.append(float(re.search(r"tasks took ([0-9.]+) s", r.stderr).group(1)))

                m, ts, _ = median_time(run, a.repeats)
                batch_rows.append((workers, m, ts, statistics.median(phases), phases))
                log(f"batch {workers} worker(s): {m:.2f} s, tasks {statistics.median(phases):.2f} s")
            lines += ["", "python3 -m skelnav.batch, 12 inputs (192^3 masks, one tube of radius 9-12 voxels each), "
                      "--mask --force: the whole command's wall time (with the local cluster's start) and the tasks' "
                      "(first submit to last result):", "",
                      "| workers | command median (s) | runs (s) | tasks median (s) | runs (s) |", "|---|---|---|---|---|"]
            lines += [f"| {w} | {m:.2f} | {', '.join(f'{t:.2f}' for t in ts)} | {pm:.2f} | "
                      f"{', '.join(f'{t:.2f}' for t in ps)} |" for w, m, ts, pm, ps in batch_rows]
            lines += ["", f"- 1 -> 2 workers: the command {batch_rows[0][1] / batch_rows[1][1]:.2f}x faster, the tasks "
                      f"{batch_rows[0][3] / batch_rows[1][3]:.2f}x faster"]
    one, two, cores_free = free_cores()
    lines += ["", f"Machine check (the same run, at its end): a pure-CPU loop takes {one:.2f} s alone and "
              f"{two[0]:.2f} s / {two[1]:.2f} s as two processes at once: about {cores_free:.1f} of the "
              f"{os.cpu_count()} cores were free for this run (2.0 on an idle machine); load average "
              f"{open('/proc/loadavg').read().split()[0]}."]
    text = "\n".join(lines)
    print(text)
    if a.markdown:
        with open(a.markdown, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
