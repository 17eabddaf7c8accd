#!/usr/bin/env python3
"""Training, bit for bit, against hashes recorded in this folder.

`record` runs a few short training runs with today's binary (SAC, MADDPG,
DAgger on scripted-v2, MAPPO with the capture curriculum) and writes
`training_golden.json`: for each run the SHA-256 of its metrics.csv without
the wall-time column, of its eval.csv (likewise), and of the exported actors'
weights (the newest checkpoint's actors.bin). `check` (the CTest test) runs
them again, from their flags and from the run spec the flags resolve to
(`train --print-run-spec`, then `train --run-spec FILE`), and compares every
hash, so a change that moves a learner's numbers by one bit fails here.

    tests/golden/training_golden.py record
    tests/golden/training_golden.py check

Each case runs in a folder of its own under a temporary directory, one thread
each, AUVHUNT_GOLDEN_JOBS cases at once (default: the cores). Torch and
OpenBLAS pick kernels by CPU: on a CPU with AVX2 both are held at their AVX2
kernels (ATEN_CPU_CAPABILITY=avx2, OPENBLAS_CORETYPE=Haswell), those the
hashes were recorded with (docs/learner.md#training-seeds).
Environment: AUVHUNT_BIN (default build/bin/auvhunt).
"""
import argparse
import concurrent.futures
import csv
import hashlib
import io
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
GOLDEN = os.path.join(HERE, "training_golden.json")

SMALL_SAC = ["--episodes", "4", "--envs", "2", "--warmup", "200", "--hidden", "32",
             "--batch-size", "32", "--eval-every", "2", "--eval-episodes", "2"]
CASES = {
    "sac": ["--algo", "sac", "--scenario", "learn-chase"] + SMALL_SAC,
    "maddpg": ["--algo", "maddpg", "--scenario", "learn-chase"] + SMALL_SAC,
    "dagger-scripted-v2": ["--algo", "sac", "--dagger", "scripted-v2", "--scenario", "training",
                           "--episodes", "2", "--envs", "2", "--hidden", "32",
                           "--batch-size", "32", "--eval-every", "1", "--eval-episodes", "1"],
    "mappo-curriculum": ["--algo", "mappo", "--curriculum", "capture", "--scenario", "training",
                         "--predictor", "dead_reckoning", "--env-steps", "16384", "--envs", "8",
                         "--rollout-steps", "64", "--hidden", "32", "--eval-every-steps", "8192",
                         "--eval-episodes", "2"],
}


def environment():
    env = dict(os.environ)
    with open("/proc/cpuinfo") as f:
        avx2 = " avx2" in f.read()
    if avx2:
        env.setdefault("OPENBLAS_CORETYPE", "Haswell")
        env.setdefault("ATEN_CPU_CAPABILITY", "avx2")
    env["OMP_NUM_THREADS"] = "1"
    return env


def csv_digest(path):
    """SHA-256 of a CSV file with its wall_s column left out."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    keep = [k for k, name in enumerate(rows[0]) if name != "wall_s"] if rows else []
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    for row in rows:
        writer.writerow([row[k] for k in keep if k < len(row)])
    return hashlib.sha256(out.getvalue().encode()).hexdigest()


def file_digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def train(binary, args):
    return subprocess.run([binary, "train", *args], capture_output=True, text=True,
                          env=environment(), cwd=ROOT, timeout=600)


def run_case(binary, name, args, scratch, from_spec=False):
    """One case's run and its hashes; with `from_spec`, the flags' resolved
    run spec (--print-run-spec) trained by --run-spec instead."""
    out = os.path.join(scratch, name + ("-spec" if from_spec else ""))
    if from_spec:
        printed = train(binary, [*args, "--print-run-spec"])
        if printed.returncode != 0:
            return name, {"error": f"--print-run-spec: exit {printed.returncode}: "
                                   f"{printed.stderr.strip()[-2000:]}"}
        spec_file = out + ".run_spec.json"
        with open(spec_file, "w") as f:
            f.write(printed.stdout)
        args = ["--run-spec", spec_file]
    done = train(binary, [*args, "-q", "--out", out])
    if done.returncode != 0:
        return name, {"error": f"exit {done.returncode}: {done.stderr.strip()[-2000:]}"}
    with open(os.path.join(out, "latest")) as f:
        latest = f.read().strip()
    checkpoint = os.path.join(out, "checkpoints", os.path.basename(latest))
    return name, {
        "metrics": csv_digest(os.path.join(out, "metrics.csv")),
        "eval": csv_digest(os.path.join(out, "eval.csv")),
        "actors": file_digest(os.path.join(checkpoint, "actors.bin")),
    }


def run_all(binary):
    jobs = int(os.environ.get("AUVHUNT_GOLDEN_JOBS", os.cpu_count() or 1))
    with tempfile.TemporaryDirectory(prefix="training-golden-") as scratch:
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
            futures = [pool.submit(run_case, binary, name, args, scratch)
                       for name, args in CASES.items()]
            from_spec = [pool.submit(run_case, binary, name, args, scratch, True)
                         for name, args in CASES.items()]
            return dict(f.result() for f in futures), dict(f.result() for f in from_spec)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("mode", choices=["record", "check"])
    opts = parser.parse_args()
    binary = os.environ.get("AUVHUNT_BIN", os.path.join(ROOT, "build", "bin", "auvhunt"))
    results, from_spec = run_all(binary)
    failed = {name: r["error"] for name, r in results.items() if "error" in r}
    failed.update({name + " (--run-spec)": r["error"] for name, r in from_spec.items()
                   if "error" in r})
    for name, error in failed.items():
        print(f"{name}: {error}", file=sys.stderr)
    if failed:
        return 1
    if opts.mode == "record":
        with open(GOLDEN, "w") as f:
            json.dump({"cases": {n: {"args": CASES[n], **results[n]} for n in CASES}}, f,
                      indent=1, sort_keys=True)
            f.write("\n")
        print(f"recorded {len(results)} training runs in {os.path.relpath(GOLDEN, ROOT)}")
        return 0
    with open(GOLDEN) as f:
        golden = json.load(f)["cases"]
    bad = 0
    for name, args in CASES.items():
        want = golden.get(name)
        if want is None or want["args"] != args:
            print(f"{name}: not recorded with these flags (record it)", file=sys.stderr)
            bad += 1
            continue
        for label, got in ((name, results[name]), (name + " (--run-spec)", from_spec[name])):
            for key in ("metrics", "eval", "actors"):
                if got[key] != want[key]:
                    print(f"{label}: {key} differs from the recorded run "
                          f"({got[key][:12]}… against {want[key][:12]}…)", file=sys.stderr)
                    bad += 1
    if bad:
        return 1
    print(f"{len(CASES)} training runs equal to the recorded ones, bit for bit, from their "
          "flags and from the run spec the flags resolve to")
    return 0


if __name__ == "__main__":
    sys.exit(main())
