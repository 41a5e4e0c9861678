"""python3 -m skelnav.batch INPUTS... --out DIR [--workers N | --scheduler ADDRESS] [options]

`skelnav skeleton` over many scans on Dask distributed: each input gets DIR/<name>.skel.json
and DIR/<name>.png (the CLI's --preview), and DIR/summary.csv has one row per input (input,
status, error, region_voxels, centerline_mm, branches, seconds). A failing input (a corrupt
file, no region) never stops the others: it is listed as failed, and the exit status is 2 when
any input failed (0 otherwise; 130 on Ctrl-C). A rerun skips inputs whose two outputs exist
(status "skipped", its figures read back from the skeleton file), unless --force. Progress: a
line on stderr as each task finishes (-q: none).

--workers N starts a local cluster of N worker processes (one task at a time each); --scheduler
ADDRESS (tcp://host:8786) runs on an existing cluster, whose workers must be able to import
skelnav (PYTHONPATH=BUILD/python, or the package installed) and read the inputs and DIR.
Region options are the CLI's: --mask FILE [--label N] (--mask with no value: each input is its
own mask), --threshold LO:HI --seed I,J,K (or --seed-mm), --airway --seed ..., --auto-lumen.
Every output is written to a temporary name and renamed, so DIR never holds a partial file.
"""

import argparse
import csv
import os
import sys
import tempfile
import time

SUMMARY_FIELDS = ["input", "status", "error", "region_voxels", "centerline_mm", "branches", "seconds"]
SCAN_EXTENSIONS = (".nii.gz", ".nii", ".nrrd", ".nhdr", ".mha", ".mhd", ".dcm")


def output_name(path):
    """"/data/case01.nii.gz" -> "case01"; a DICOM folder -> its name."""
    base = os.path.basename(os.path.normpath(str(path)))
    for ext in SCAN_EXTENSIONS:
        if base.lower().endswith(ext):
            return base[: -len(ext)]
    return base


def _summary_of(skeleton):
    return {
        "region_voxels": skeleton.region_voxels,
        "centerline_mm": f"{skeleton.centerline_length_mm:.1f}",
        "branches": sum(skeleton.branch_count(level) for level in range(1, skeleton.max_level + 1)),
    }


def process_one(input_path, json_path, png_path, region, skeleton_options, threads):
    """The task a worker runs: skeleton and preview of one input. Never raises for a bad input:
    its row says what went wrong. Outputs: the preview, then the skeleton file (its existence
    marks the input done), each through a temporary name and a rename."""
    import skelnav

    t0 = time.perf_counter()
    row = {"input": input_path, "status": "ok", "error": ""}
    try:
        skeleton = skelnav.skeletonize_file(input_path, **region, **skeleton_options, threads=threads)
        directory = os.path.dirname(json_path) or "."
        for final, suffix, write in [(png_path, ".png", skeleton.save_preview), (json_path, ".skel.json", skeleton.save)]:
            fd, temporary = tempfile.mkstemp(prefix=".batch-", suffix=suffix, dir=directory)
            os.close(fd)
            try:
                write(temporary)
                os.replace(temporary, final)
            except BaseException:
                if os.path.exists(temporary):
                    os.remove(temporary)
                raise
        row.update(_summary_of(skeleton))
    except Exception as error:  # (ValueError: the CLI's message; anything else: said as it is)
        row["status"] = "failed"
        row["error"] = str(error) if isinstance(error, ValueError) else f"{type(error).__name__}: {error}"
    row["seconds"] = f"{time.perf_counter() - t0:.2f}"
    return row


def write_summary(path, rows):
    directory = os.path.dirname(path) or "."
    fd, temporary = tempfile.mkstemp(prefix=".summary-", suffix=".csv", dir=directory)
    with os.fdopen(fd, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=SUMMARY_FIELDS)
        w.writeheader()
        for row in rows:
            if row is not None:
                w.writerow({k: row.get(k, "") for k in SUMMARY_FIELDS})
    os.replace(temporary, path)


def parse_args(argv):
    p = argparse.ArgumentParser(prog="python3 -m skelnav.batch", description=__doc__.split("\n\n")[1],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("inputs", nargs="+", help="scans: DICOM folders, .nii/.nii.gz, .nrrd/.nhdr, .mha/.mhd")
    p.add_argument("--out", required=True, help="output folder (created if missing)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, help="start a local cluster of N worker processes (default: 2)")
    where.add_argument("--scheduler", help="address of an existing Dask scheduler (tcp://host:8786)")
    p.add_argument("--threads", type=int, default=1, help="threads per task (default 1: one per worker process)")
    p.add_argument("--force", action="store_true", help="redo inputs whose outputs exist")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    r = p.add_argument_group("region options (the CLI's)")
    r.add_argument("--mask", nargs="?", const=True, default=None, metavar="FILE",
                   help="nonzero voxels of FILE; with no value, each input is its own mask "
                        "(then put --mask after the inputs, or before another option)")
    r.add_argument("--label", type=int)
    r.add_argument("--threshold", metavar="LO:HI")
    r.add_argument("--seed", metavar="I,J,K")
    r.add_argument("--seed-mm", metavar="X,Y,Z")
    r.add_argument("--airway", action="store_true")
    r.add_argument("--auto-lumen", action="store_true")
    r.add_argument("--air-max", type=float, default=-800, metavar="HU")
    r.add_argument("--connectivity", type=int, choices=[6, 26])
    r.add_argument("--keep-holes", action="store_true")
    r.add_argument("--fill-holes", action="store_true")
    r.add_argument("--series", metavar="UID", help="DICOM series to read")
    r.add_argument("--volume", type=int, metavar="N", help="4-D inputs: the volume to read (default: the first)")
    s = p.add_argument_group("skeleton options (the CLI's)")
    s.add_argument("--source-side", default="farthest", choices=["farthest", "lowest-slice", "highest-slice"])
    s.add_argument("--levels", type=int)
    s.add_argument("--edge-cost")
    s.add_argument("--min-branch-length", type=float, metavar="MM")
    s.add_argument("--min-branch-salience", type=float)
    s.add_argument("--tip-clearance", type=float)
    a = p.parse_args(argv)
    if a.workers is not None and a.workers < 1:
        p.error("--workers needs 1 or more")
    return a


def main(argv=None):
    a = parse_args(sys.argv[1:] if argv is None else argv)
    import skelnav

    region = {"mask": a.mask, "label": a.label, "threshold": a.threshold, "seed": a.seed, "seed_mm": a.seed_mm,
              "airway": a.airway, "auto_lumen": a.auto_lumen, "air_max_hu": a.air_max,
              "connectivity": a.connectivity, "keep_holes": a.keep_holes, "fill_holes": a.fill_holes,
              "series": a.series, "volume": a.volume}
    skeleton_options = {"source_side": a.source_side, "levels": a.levels, "edge_cost": a.edge_cost,
                        "min_branch_length_mm": a.min_branch_length, "min_branch_salience": a.min_branch_salience,
                        "tip_clearance": a.tip_clearance}
    say = (lambda line: None) if a.quiet else (lambda line: print(line, file=sys.stderr, flush=True))

    names = {}
    for path in a.inputs:
        name = output_name(path)
        if name in names:
            print(f"skelnav.batch: inputs {names[name]} and {path} both give the outputs {name}.skel.json/.png in "
                  f"{a.out}; rename one, or run them into different --out folders", file=sys.stderr)
            return 2
        names[name] = path
    os.makedirs(a.out, exist_ok=True)
    summary = os.path.join(a.out, "summary.csv")

    rows = [None] * len(a.inputs)
    todo = []
    for i, path in enumerate(a.inputs):
        json_path = os.path.join(a.out, output_name(path) + ".skel.json")
        png_path = os.path.join(a.out, output_name(path) + ".png")
        if not a.force and os.path.exists(json_path) and os.path.exists(png_path):
            row = {"input": path, "status": "skipped", "error": "", "seconds": ""}
            try:
                row.update(_summary_of(skelnav.load_skeleton(json_path)))
            except ValueError as error:  # a damaged earlier output: redo it
                say(f"{path}: redoing it, its skeleton file is unreadable ({error})")
                todo.append((i, path, json_path, png_path))
                continue
            rows[i] = row
        else:
            todo.append((i, path, json_path, png_path))
    skipped = len(a.inputs) - len(todo)
    if skipped:
        say(f"skipping {skipped} of {len(a.inputs)} inputs whose outputs exist in {a.out} (--force redoes them)")

    failed = 0
    if todo:
        from distributed import Client, LocalCluster, as_completed

        cluster = None
        try:
            if a.scheduler:
                client = Client(a.scheduler)
            else:
                cluster = LocalCluster(n_workers=a.workers or 2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=40)
                client = Client(cluster)
            say(f"running {len(todo)} inputs on {len(client.scheduler_info()['workers'])} workers "
                f"({a.scheduler or 'local cluster'})")
            task_region = dict(region)
            if isinstance(region["mask"], str):
                task_region["mask"] = os.path.abspath(region["mask"])
            futures = {}
            t_submit = time.perf_counter()
            for i, path, json_path, png_path in todo:
                # (Absolute paths: a worker of an existing cluster may run in another folder.)
                f = client.submit(process_one, os.path.abspath(path), os.path.abspath(json_path),
                                  os.path.abspath(png_path), task_region, skeleton_options, a.threads,
                                  key=f"skelnav-{i}-{output_name(path)}", pure=False)
                futures[f] = (i, path)
            done = 0
            for f in as_completed(futures):
                i, path = futures[f]
                try:
                    row = f.result()
                except Exception as error:  # the worker itself died (memory, a crash)
                    row = {"input": path, "status": "failed", "error": f"{type(error).__name__}: {error}",
                           "seconds": ""}
                row["input"] = path  # as given
                rows[i] = row
                done += 1
                if row["status"] == "ok":
                    say(f"[{done}/{len(todo)}] {path}: {row['centerline_mm']} mm, {row['branches']} branches, "
                        f"{row['seconds']} s")
                else:
                    failed += 1
                    say(f"[{done}/{len(todo)}] {path}: FAILED: {row['error']}")
                write_summary(summary, rows)
            say(f"the {len(todo)} tasks took {time.perf_counter() - t_submit:.2f} s from the first submit to the last result")
            client.close()
        except KeyboardInterrupt:
            write_summary(summary, rows)
            print("skelnav.batch: cancelled", file=sys.stderr)
            return 130
        finally:
            if cluster is not None:
                cluster.close()
    write_summary(summary, rows)
    say(f"wrote {summary}: {len(a.inputs) - failed - skipped} done, {skipped} skipped, {failed} failed")
    return 2 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
