#!/usr/bin/env python3
"""Checks of a sharded metamorph batch, for scripts/slurm-check and scripts/parallel-check.

  batch_check.py pairs MANIFEST BATCH_JSON OUT_DIR...
      every manifest pair is in BATCH_JSON exactly once with status "ok", and its folder (in one of the
      OUT_DIRs) holds the complete output: report.json, the meta and sphere meshes, morph.glb, every frame.
  batch_check.py same A.json B.json
      the two summaries agree apart from timings: per-pair and total seconds, throughput, peak memory and
      how the batch was run (jobs, threads, shard, shards, manifest path) are dropped before comparing.
Exit status 0 when the check holds, 1 with the differences on stderr when not.
"""
import json
import os
import sys

RUN_KEYS = {"jobs", "threads", "shard", "shards", "manifest"}
TIMING_KEYS = {"seconds", "pairs_per_minute", "input_faces_per_second", "peak_memory_mb"}
PAIR_FILES = ["report.json", "meta_source.obj", "meta_target.obj", "sphere_source.obj",
              "sphere_target.obj", "morph.glb"]


def load(path):
    with open(path) as f:
        return json.load(f)


def check_pairs(manifest, batch, out_dirs):
    m = load(manifest)
    wanted = m["pairs"] if isinstance(m, dict) else m
    got = load(batch)["pairs"]
    errors = []
    names = [p.get("name") for p in got]
    if names != [p["name"] for p in wanted]:
        errors.append(f"{batch}: pairs {names}, manifest order {[p['name'] for p in wanted]}")
    by_name = {p.get("name"): p for p in got}
    for w in wanted:
        name = w["name"]
        p = by_name.get(name)
        if p is None:
            continue
        if p.get("status") != "ok":
            errors.append(f"{name}: status {p.get('status')!r} {p.get('error', '')}")
        dirs = [d for d in out_dirs if os.path.isdir(os.path.join(d, name))]
        if len(dirs) != 1:
            errors.append(f"{name}: output folder in {len(dirs)} of {out_dirs}")
            continue
        frames = [os.path.join("frames", f"frame_{i:04d}.obj") for i in range(w.get("frames", 30))]
        for f in PAIR_FILES + frames:
            if not os.path.isfile(os.path.join(dirs[0], name, f)):
                errors.append(f"{name}: {f} missing in {dirs[0]}")
    return errors, f"{len(wanted)} pairs ok, outputs complete"


def strip(j, top=True):
    if isinstance(j, dict):
        drop = TIMING_KEYS | (RUN_KEYS if top else set())
        return {k: strip(v, False) for k, v in j.items() if k not in drop}
    if isinstance(j, list):
        return [strip(v, False) for v in j]
    return j


def diff(a, b, where, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{where}.{k}: only in {'the second' if k not in a else 'the first'}")
            else:
                diff(a[k], b[k], f"{where}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, f"{where}[{i}]", out)
    elif a != b:
        out.append(f"{where}: {json.dumps(a)[:80]} != {json.dumps(b)[:80]}")


def check_same(a, b):
    ja, jb = strip(load(a)), strip(load(b))
    errors = []
    diff(ja, jb, "batch", errors)
    n = len(ja.get("pairs", []))
    return [f"{a} vs {b}: {e}" for e in errors], f"{n} pairs, the same content apart from timings"


def main(argv):
    if len(argv) >= 5 and argv[1] == "pairs":
        errors, ok = check_pairs(argv[2], argv[3], argv[4:])
    elif len(argv) == 4 and argv[1] == "same":
        errors, ok = check_same(argv[2], argv[3])
    else:
        print(__doc__, file=sys.stderr)
        return 2
    for e in errors:
        print("batch_check: " + e, file=sys.stderr)
    if not errors:
        print("batch_check: " + ok)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
