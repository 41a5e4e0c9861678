#!/usr/bin/python3
"""Turns the JSON of one `make bench` run (bench/run.sh) into docs/benchmarks.md.

Usage: report.py WORK_DIR OUTPUT.md
WORK_DIR holds what run.sh produced: commands.tsv (key <TAB> command), meta.json,
colon.json, colon_t1.json, series_*.json, peers.json, micro.json, render.md
(any of them may be missing: the section then says so). The file is written
atomically (temporary name, then rename).
"""

import glob
import json
import os
import sys

TARGETS = {"dfb_s": 0.15, "skeleton_s": 0.6, "extra_mb": 300.0}
SKELETON_STAGES = ["dfb", "tree", "centerline + branches"]
EXTRA_STAGES = {"auto source": " (extra: automatic S; not in the totals)",
                "tree, the paper's cost": " (extra: inverse-dfb, the default before issue 25; not in the totals)",
                "of which centerline": " (part of the row above)", "of which branches": " (part of the row above)",
                "of which links": " (part of the centerline + branches row: the loops the tree cut)"}


def total(j, key="median_s"):
    """Whole skeleton = dfb + tree + centerline + branches, or None when a stage is missing."""
    if j is None:
        return None
    names = SKELETON_STAGES if stage(j, SKELETON_STAGES[-1]) is not None else ["dfb", "tree", "centerline", "branches"]
    v = [stage(j, n, key) for n in names]
    return sum(v) if all(x is not None for x in v) else None


def both(a, b, a_cpu=None, b_cpu=None):
    """'wall ratio (CPU ratio)' of a over b."""
    r = ratio(a, b)
    return r if a_cpu is None or b_cpu is None else f"{r} (CPU {ratio(a_cpu, b_cpu)})"


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def stage(j, name, key="median_s"):
    for s in j.get("stages", []):
        if s["name"] == name:
            v = s.get(key, -1)
            return v if v is not None and v >= 0 else None
    return None


def fmt_s(v, digits=3):
    return "–" if v is None else f"{v:.{digits}f}"


def ratio(a, b):
    return "–" if a is None or b is None or b <= 0 else f"{a / b:.1f}×"


def mega(n):
    return f"{n / 1e6:.2f}M"


def main():
    work, out_path = sys.argv[1], sys.argv[2]
    commands = {}
    try:
        with open(os.path.join(work, "commands.tsv")) as f:
            for line in f:
                if "\t" in line:
                    k, v = line.rstrip("\n").split("\t", 1)
                    commands[k] = v
    except OSError:
        pass
    meta = load(os.path.join(work, "meta.json")) or {}
    colon = load(os.path.join(work, "colon.json"))
    colon1 = load(os.path.join(work, "colon_t1.json"))
    peers = load(os.path.join(work, "peers.json"))
    micro = load(os.path.join(work, "micro.json"))
    series = sorted((j for j in (load(p) for p in glob.glob(os.path.join(work, "series_*.json"))) if j),
                    key=lambda j: j["region_voxels"])

    def cmd(key):
        c = commands.get(key)
        return f"\nCommand: `{c}`\n" if c else ""

    md = []
    w = md.append
    w("# Benchmarks")
    w("")
    w("Produced by `make bench` (= `bash bench/run.sh BUILD_DIR`), which rebuilds, runs every measurement "
      "below in one go and rewrites this file. Do not edit by hand.")
    w("")
    w(f"- Run: {meta.get('date', '?')}, commit `{meta.get('commit', '?')}`")
    w(f"- Machine: {meta.get('cpu', '?')}, {meta.get('cores', '?')} cores, {meta.get('mem', '?')} RAM; "
      f"load average {meta.get('load_start', '?')} at the start, {meta.get('load_end', '?')} at the end "
      "(other work on the machine inflates wall-clock times; CPU times are less sensitive to it)")
    w(f"- Peers: {meta.get('peers', '?')}")
    w("- Times are medians of the repeated runs (all runs are in the JSON the tables come from). "
      "Targets are reported here, never asserted in tests.")
    w("")

    # --- paper-scale colon ----------------------------------------------------------
    w("## Paper-scale colon: stage timings and memory")
    w("")
    if colon:
        d = colon["scan_dims"]
        sp = colon["spacing_mm"]
        w(f"{colon['description']}: scan {d[0]}×{d[1]}×{d[2]} ({mega(colon['scan_voxels'])} voxels) at "
          f"{sp[0]}×{sp[1]}×{sp[2]} mm; navigable region {colon['region_voxels']:,} voxels in a "
          f"{colon['box_dims'][0]}×{colon['box_dims'][1]}×{colon['box_dims'][2]} box; source S = seed voxel "
          f"{tuple(colon['seed_ijk'])}; centerline {colon['centerline_mm']:.0f} mm, {colon['branches']} branches "
          f"(level 1, default threshold); {colon['threads']} threads, {colon['repeats']} runs per stage.")
        w("")
        w("| stage | median wall (s) | median CPU (s) | runs, wall (s) |")
        w("|---|---:|---:|---|")
        for s in colon["stages"]:
            cpu = s.get("cpu_median_s")
            runs = ", ".join(f"{x:.3f}" for x in s["runs_s"])
            note = EXTRA_STAGES.get(s["name"], "")
            w(f"| {s['name']}{note} | {fmt_s(s['median_s'])} | {fmt_s(cpu if cpu is not None and cpu >= 0 else None)} "
              f"| {runs} |")
        sk_total, sk_cpu = total(colon), total(colon, "cpu_median_s")
        dfb, dfb_cpu = stage(colon, "dfb"), stage(colon, "dfb", "cpu_median_s")
        mem = colon["memory"]
        w(f"| **whole skeleton** (dfb + tree + centerline + branches) | **{fmt_s(sk_total)}** | **{fmt_s(sk_cpu)}** | |")
        w("")
        tree_now, tree_paper = stage(colon, "tree"), stage(colon, "tree, the paper's cost")
        if tree_now and tree_paper:
            w(f"The tree stage with the default cost (inverse-dfb-squared) took {tree_now / tree_paper:.2f} x the "
              f"time of the same tree with the paper's inverse-dfb, measured in this run (issue 25's target: no "
              f"slower; docs/accuracy.md has the offsets each cost gives).")
            w("")
        filed = load(os.path.join(work, "filed_tree.json"))
        if filed and "median_s" in filed:
            m = filed["median_s"]
            w(f"Against the default of the day issue 25 was filed (inverse-dfb in commit {filed['filed_commit']}'s "
              f"code, built from the history and run alternately with this build, same phantom and S): tree "
              f"{fmt_s(m['filed_default'])} s then, {fmt_s(m['default'])} s now with inverse-dfb-squared, "
              f"{filed['default_over_filed_default']:.2f} x (the target: no slower); the paper's cost in today's code "
              f"{fmt_s(m.get('paper_cost_now'))} s. Medians of {len(filed['runs_s']['default'])} runs each; command: "
              f"`{filed['command']}`.")
            w("")
        elif filed:
            w(f"The tree against the default of the day issue 25 was filed: not measured ({filed.get('skipped')}).")
            w("")
        w("| target (paper-scale colon, this machine) | goal | measured, wall | met? | CPU time (all threads) |")
        w("|---|---:|---:|:---:|---:|")

        def met(v, goal):
            return "–" if v is None else ("yes" if v <= goal else "**no**")
        w(f"| DFB | ≤ {TARGETS['dfb_s']} s | {fmt_s(dfb)} s | {met(dfb, TARGETS['dfb_s'])} | {fmt_s(dfb_cpu)} s |")
        w(f"| whole skeleton | ≤ {TARGETS['skeleton_s']} s | {fmt_s(sk_total)} s | "
          f"{met(sk_total, TARGETS['skeleton_s'])} | {fmt_s(sk_cpu)} s |")
        extra = mem["peak_extra_mb"] if mem.get("peak_reset_supported") else None
        w(f"| peak memory beyond the input CT ({mem['input_mb']:.0f} MB) | ≤ {TARGETS['extra_mb']:.0f} MB | "
          f"{fmt_s(extra, 0)} MB | {met(extra, TARGETS['extra_mb'])} | |")
        w("")
        w(f"Memory: RSS {mem['baseline_rss_mb']:.0f} MB with the CT loaded, peak {mem['pipeline_peak_rss_mb']:.0f} MB "
          "during region → DFB → tree → centerline → branches → write (peak-RSS mark reset before the pass); "
          f"the Region itself holds {mem['region_mb']:.1f} MB. DFB work counter: "
          f"{colon['dfb_work']['voxels_visited'] / colon['region_voxels']:.2f} voxel visits per region voxel "
          f"({colon['dfb_work']['runs']:,} runs over the three axes).")
        w(cmd("colon"))
    else:
        w("*Not measured in this run (the driver failed; see the `make bench` log).*")
        w("")

    # --- side by side ---------------------------------------------------------------
    w("## Side by side with peers, same mask")
    w("")
    if peers and colon:
        ours2 = stage(colon, "dfb")
        ours2_cpu = stage(colon, "dfb", "cpu_median_s")
        ours1 = stage(colon1, "dfb") if colon1 else None
        ours1_cpu = stage(colon1, "dfb", "cpu_median_s") if colon1 else None
        ps, pb = peers["scipy_edt_scan"], peers["scipy_edt_box"]
        chk = ps.get("result", {})
        w("The mask is the region our driver segmented from the colon phantom, written as `.npy` and read by "
          "`bench/peers.py` (Debian's `/usr/bin/python3`). scipy and scikit-image run on one thread.")
        w("")
        w("| distance transform | median wall (s) | median CPU (s) | peak extra memory (MB) | scipy ÷ this |")
        w("|---|---:|---:|---:|---:|")
        w(f"| skelnav DFB, {colon['threads']} threads (region runs only) | {fmt_s(ours2)} | {fmt_s(ours2_cpu)} | "
          f"see above | |")
        if colon1:
            w(f"| skelnav DFB, 1 thread | {fmt_s(ours1)} | {fmt_s(stage(colon1, 'dfb', 'cpu_median_s'))} | | |")
        w(f"| scipy `distance_transform_edt(sampling=…)`, whole scan {'×'.join(map(str, peers['scan_shape_kji'][::-1]))}"
          f" | {fmt_s(ps['median_s'])} | {fmt_s(ps['cpu_median_s'])} | {ps['peak_extra_mb']:.0f} | "
          f"{both(ps['median_s'], ours2, ps['cpu_median_s'], ours2_cpu)} vs {colon['threads']} threads; "
          f"{both(ps['median_s'], ours1, ps['cpu_median_s'], ours1_cpu)} vs 1 thread |")
        w(f"| scipy, cropped to the region's box + 1 voxel {'×'.join(map(str, peers['box_shape_kji'][::-1]))} | "
          f"{fmt_s(pb['median_s'])} | {fmt_s(pb['cpu_median_s'])} | {pb['peak_extra_mb']:.0f} | "
          f"{both(pb['median_s'], ours2, pb['cpu_median_s'], ours2_cpu)} vs {colon['threads']} threads; "
          f"{both(pb['median_s'], ours1, pb['cpu_median_s'], ours1_cpu)} vs 1 thread |")
        w("")
        if "max_abs_diff_mm" in chk:
            w(f"Agreement: over all {chk['compared_voxels']:,} region voxels, |scipy − skelnav| ≤ "
              f"{chk['max_abs_diff_mm']:.2e} mm (mean {chk['mean_abs_diff_mm']:.2e} mm): the same exact "
              "Euclidean distances, ours rounded to float.")
            w("")
        skp = peers.get("skimage_skeletonize_3d_box")
        sk_total, sk_cpu = total(colon), total(colon, "cpu_median_s")
        if skp:
            w("| skeleton | median wall (s) | median CPU (s) | peak extra memory (MB) | output | skimage ÷ this |")
            w("|---|---:|---:|---:|---|---:|")
            w(f"| skelnav: DFB + MCS tree + centerline + branches, given S, {colon['threads']} threads | "
              f"{fmt_s(sk_total)} | {fmt_s(sk_cpu)} | see above | "
              f"centerline {colon['centerline_mm']:.0f} mm + {colon['branches']} branches, radii, DFS | |")
            w(f"| scikit-image `skeletonize_3d` (thinning), on the box | {fmt_s(skp['median_s'])} | "
              f"{fmt_s(skp['cpu_median_s'])} | {skp['peak_extra_mb']:.0f} | "
              f"{skp['result'].get('skeleton_voxels', '?')} skeleton voxels, no paths or radii | "
              f"{both(skp['median_s'], sk_total, skp['cpu_median_s'], sk_cpu)} |")
            w("")
        w(cmd("peers"))
        if colon1:
            w(cmd("colon_t1"))
    else:
        w("*Not measured in this run.*")
        w("")

    # --- scaling series -----------------------------------------------------------------
    w("## Scaling: cost follows the region, not the scan")
    w("")
    if series:
        d = series[0]["scan_dims"]
        w(f"The synthetic tortuous tube (`bench/synthetic_tube.hpp`) at four radii, always in the same "
          f"{d[0]}×{d[1]}×{d[2]} scan ({mega(series[0]['scan_voxels'])} voxels) at 0.7×0.7×1.0 mm; "
          f"{series[0]['threads']} threads, median of {series[0]['repeats']} runs. The region stage "
          "(threshold + seeded flood) and the DFB touch only the component; per-voxel costs stay flat.")
        w("")
        w("| region voxels | box voxels | region (s) | DFB (s) | DFB CPU (s) | DFB CPU ns/voxel | DFB visits/voxel | "
          "tree (s) | whole skeleton (s) | whole skeleton CPU (s) | peak extra (MB) |")
        w("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        for j in series:
            n = j["region_voxels"]
            dfb, dfb_cpu = stage(j, "dfb"), stage(j, "dfb", "cpu_median_s")
            w(f"| {n:,} | {mega(j['box_voxels'])} | {fmt_s(stage(j, 'region'))} | {fmt_s(dfb)} | {fmt_s(dfb_cpu)} | "
              f"{(dfb_cpu / n * 1e9 if dfb_cpu else 0):.0f} | {j['dfb_work']['voxels_visited'] / n:.2f} | "
              f"{fmt_s(stage(j, 'tree'))} | {fmt_s(total(j))} | {fmt_s(total(j, 'cpu_median_s'))} | "
              f"{j['memory']['peak_extra_mb']:.0f} |")
        w(cmd("series"))
    else:
        w("*Not measured in this run.*")
        w("")

    # --- whole commands -----------------------------------------------------------------
    cli = sorted(((j, os.path.basename(p)[4:-5]) for j, p in
                  ((load(p), p) for p in glob.glob(os.path.join(work, "cli_*.json"))) if j), key=lambda t: t[1])
    w("## Whole commands on real masks: time and memory")
    w("")
    if cli:
        w("`skelnav skeleton MASK --mask` as a user runs it, one process per run (file read, region, skeleton "
          "and write included), median of 3 runs; peak memory is the process's maximum resident set size "
          "(`/usr/bin/time -v`), the median over the runs.")
        w("")
        w("| mask | median wall (s) | peak RSS (MB) |")
        w("|---|---:|---:|")
        for j, name in cli:
            w(f"| {name} | {fmt_s(j['median_s'])} | {j['peak_rss_mb']:.0f} |")
        for _, name in cli:
            w(cmd(f"cli_{name}"))
    else:
        w("*Not measured in this run (../shared/data absent).*")
        w("")

    # --- issue 30's whole commands ---------------------------------------------------------
    streaming = load(os.path.join(work, "streaming.json"))
    w("## Whole commands on the colon phantom: issue 30's targets, time and memory")
    w("")
    if streaming and streaming.get("cases"):
        w("Each command as one process, file read included, median of the runs; peak RSS the median of the "
          "runs' maximum resident set sizes (`/usr/bin/time -v`). The .nii.gz mask's goal is twice its own "
          f"skeleton stages (dfb + tree + centerline + branches + links, as the command reports them: "
          f"{streaming['mask_stages_s']:.3f} s).")
        w("")
        w("| command | goal | median wall (s) | peak RSS (MB) | met? | runs (s) |")
        w("|---|---|---:|---:|:---:|---|")
        for c in streaming["cases"]:
            goals, met = [], []
            if c.get("goal_s") is not None:
                goals.append(f"≤ {c['goal_s']:.2f} s")
                met.append(c["median_s"] <= c["goal_s"])
            if c.get("goal_mb") is not None:
                goals.append(f"≤ {c['goal_mb'] / 1024:.0f} GB")
                met.append(c["peak_rss_mb"] <= c["goal_mb"])
            verdict = "–" if not met else ("yes" if all(met) else "**no**")
            w(f"| {c['what']} | {', '.join(goals) or '–'} | {c['median_s']:.3f} | {c['peak_rss_mb']:.0f} | {verdict} | "
              f"{', '.join(f'{r:.2f}' for r in c['runs_s'])} |")
        w("")
        w(cmd("streaming"))
    else:
        w("*Not measured in this run.*")
        w("")

    # --- issue 29's decode over both cores -------------------------------------------------
    decode = load(os.path.join(work, "dicom_decode.json"))
    w("## A JPEG 2000 DICOM series over both cores: issue 29's item 6")
    w("")
    if decode and "median_s" in decode:
        m = decode["median_s"]
        w(f"`skelnav info FOLDER` (every slice decoded for the value range) on the {decode['series']}, one "
          f"process per run, median of the rounds, the cases alternating. \"Filed\" is the reader of commit "
          f"{decode['filed_commit']} (the day issue 29 was filed), pinned to one core as the issue measured it. "
          "\"Two one-core runs at once\" is today's reader run twice together, pinned to cores 0 and 1: half "
          "their wall time is what perfect file-parallel decoding would reach on this machine.")
        w("")
        w("| case | median wall (s) | runs (s) |")
        w("|---|---:|---|")
        names = [("filed_one_core", "filed reader, one core"), ("today_one_core", "today, `--threads 1`, one core"),
                 ("today", "today, default threads (2 cores)"),
                 ("two_at_once", "two one-core runs at once, per series"),
                 ("uncompressed_today", "the uncompressed series, today")]
        for key, name in names:
            w(f"| {name} | {m[key]:.3f} | {', '.join(f'{r:.2f}' for r in decode['runs_s'][key])} |")
        ratio = decode["today_over_filed_one_core"]
        w("")
        w(f"Today ÷ filed on one core: **{ratio:.3f}** (target < 0.5: {'met' if ratio < 0.5 else '**not met**'}); "
          f"today ÷ today on one core: {decode['today_over_today_one_core']:.3f}.")
        w(cmd("dicom_decode"))
    else:
        w(f"*Not measured in this run{(': ' + decode['skipped']) if decode and 'skipped' in decode else ''}.*")
        w("")

    # --- micro-benchmarks ---------------------------------------------------------------
    w("## Micro-benchmarks (Google Benchmark)")
    w("")
    if micro and micro.get("benchmarks"):
        w("| benchmark | wall (ms) | CPU of the main thread (ms) | iterations |")
        w("|---|---:|---:|---:|")
        for b in micro["benchmarks"]:
            if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
                continue
            w(f"| `{b['name']}` | {b['real_time']:.1f} | {b['cpu_time']:.1f} | {b['iterations']} |")
        w(cmd("micro"))
    else:
        w("*Not measured in this run (skelnav-micro-bench not built: Google Benchmark missing?).*")
        w("")

    # --- render and accuracy ----------------------------------------------------------
    render = os.path.join(work, "render.md")
    if os.path.exists(render) and os.path.getsize(render) > 0:
        with open(render) as f:
            text_r = f.read().rstrip()
        if not text_r.startswith("#"):
            w("## Rendering")
            w("")
        w(text_r)
        w("")
        w("(This section is `bench/render/run.sh`'s own output, run by the same `make bench`.)")
        w(cmd("render"))
    acc = meta.get("accuracy")
    if acc in ("docs", "build", True):
        w("## Accuracy")
        w("")
        if acc == "build":
            w(f"The same run ran `{commands.get('accuracy', '')}`, whose tables it writes to "
              "`BUILD_DIR/accuracy/accuracy.md`; the published tables are in [accuracy.md](accuracy.md).")
        else:
            w(f"See [accuracy.md](accuracy.md), regenerated by the same run (`{commands.get('accuracy', '')}`).")
        w("")

    text = "\n".join(md).rstrip() + "\n"
    tmp = out_path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, out_path)


if __name__ == "__main__":
    main()
