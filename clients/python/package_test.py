#!/usr/bin/python3
"""The auvhunt package as a user installs it: a fresh venv, then its
contract tests and the training example, outside the source tree.

1. ``python3 -m venv --system-site-packages VENV`` (removed first if it
   exists), then ``VENV/bin/pip install --no-build-isolation --no-index
   SOURCE`` (Debian's setuptools, numpy, grpcio and protobuf; no network).
2. From a temporary folder, without ``AUVHUNT_PYTHON_STUBS``: the package
   imported is the venv's, its stubs are its own, and its version is the
   project's.
3. The Gymnasium and PettingZoo contract tests (``contract/``) with the
   venv's Python, against real auvhunt-world servers they start.
4. ``examples/train_tiny.py --iterations N`` with the venv's Python against
   an auvhunt-world started here: every iteration printed, every loss
   finite.

Usage: package_test.py --venv DIR [--source clients/python] [--iterations 3]
The world binary is ``$AUVHUNT_WORLD_BIN``. Exits 0 when everything passed,
77 (CTest's skip) when auvhunt-world is not built or torch is not
installed, 1 otherwise.
"""

import argparse
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from service_process import start_service, stop_service  # noqa: E402

SKIP = 77
ITERATION = re.compile(r"^iteration (\d+)/(\d+) .* loss (\S+)$")


class Failure(Exception):
    """A step that failed; the message says which and why."""


def run(command, what, timeout, **kwargs):
    """Runs ``command``; returns its stdout. Failure with its output if it
    fails."""
    shown = " ".join(c if "\n" not in c else repr(c.split("\n")[0] + " ...")
                     for c in command)
    print("package_test: %s: %s" % (what, shown), flush=True)
    done = subprocess.run(command, capture_output=True, text=True,
                          timeout=timeout, check=False, **kwargs)
    if done.returncode != 0:
        raise Failure("%s failed (exit %d)\n%s%s" % (
            what, done.returncode, done.stdout, done.stderr))
    return done.stdout


def make_venv(venv, source):
    """Step 1: a fresh venv with the package installed; returns its
    Python."""
    if os.path.exists(venv):
        shutil.rmtree(venv)
    run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", venv],
        "venv (Debian: python3-venv)", 120)
    python = os.path.join(venv, "bin", "python")
    run([os.path.join(venv, "bin", "pip"), "install", "--no-build-isolation",
         "--no-index", "--no-cache-dir", "--quiet", source],
        "pip install", 300)
    return python


def user_environment():
    """The environment a user has: no stubs folder, no source on the
    path."""
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    for name in ("AUVHUNT_PYTHON_STUBS", "AUVHUNT_PROTO_DIR", "PYTHONPATH"):
        env.pop(name, None)
    return env


def check_installed(python, venv, source, cwd):
    """Step 2: what ``import auvhunt`` finds outside the source tree."""
    out = run([python, "-c",
               "import auvhunt, auvhunt.stubs\n"
               "print(auvhunt.__file__)\n"
               "print(auvhunt.load_stubs()[0].__file__)\n"
               "print(auvhunt.load_learner_stubs()[1].__file__)\n"
               "print(auvhunt.stubs.packaged_stubs())\n"
               "print(auvhunt.__version__)\n"],
              "import the installed package", 60, cwd=cwd,
              env=user_environment())
    package, world, learner, packaged, version = out.splitlines()
    package_dir = os.path.dirname(package)
    expected = {
        "the package is the venv's": os.path.realpath(package).startswith(
            os.path.realpath(venv) + os.sep),
        "the package is not the source tree's": not os.path.realpath(
            package).startswith(source + os.sep),
        "its world stubs are its own": world == os.path.join(
            package_dir, "v1", "world_pb2.py"),
        "its learner stubs are its own": learner == os.path.join(
            package_dir, "v1", "learner_pb2_grpc.py"),
        "packaged_stubs() says so": packaged == "True",
        "the version is the project's": re.fullmatch(r"\d+\.\d+\.\d+",
                                                       version) is not None,
    }
    failed = [what for what, ok in expected.items() if not ok]
    if failed:
        raise Failure("installed package: %s\n%s" % ("; ".join(failed), out))
    print("package_test: installed %s %s, stubs %s" % (package_dir, version,
                                                       os.path.dirname(world)),
          flush=True)


def contract_tests(python, source, cwd):
    """Step 3: the Gymnasium and PettingZoo contract tests."""
    command = [python, "-m", "unittest", "discover",
               "-s", os.path.join(source, "contract"),
               "-p", "test_*_contract.py"]
    print("package_test: contract tests: " + " ".join(command), flush=True)
    done = subprocess.run(command, cwd=cwd, env=user_environment(),
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          text=True, timeout=300, check=False)
    sys.stdout.write(done.stdout)
    if done.returncode != 0:
        raise Failure("contract tests failed")
    last = done.stdout.strip().splitlines()[-1]
    if "skipped" in last:
        raise Failure("contract tests skipped: " + last)


def training_example(python, source, cwd, iterations):
    """Step 4: the example trains for ``iterations`` against a server."""
    has_torch = subprocess.run([python, "-c", "import torch"], cwd=cwd,
                               env=user_environment(), capture_output=True,
                               check=False).returncode == 0
    if not has_torch:
        return False
    service = start_service(os.environ["AUVHUNT_WORLD_BIN"], [])
    try:
        out = run([python, os.path.join(source, "examples", "train_tiny.py"),
                   "--address", service.address, "--iterations",
                   str(iterations), "--envs", "4"],
                  "training example", 300, cwd=cwd, env=user_environment())
    finally:
        stop_service(service.process, 10.0)
    sys.stdout.write(out)
    seen = []
    for line in out.splitlines():
        match = ITERATION.match(line)
        if match:
            if int(match.group(2)) != iterations:
                raise Failure("training example: %r" % line)
            if not math.isfinite(float(match.group(3))):
                raise Failure("training example: a loss is not finite: %r"
                              % line)
            seen.append(int(match.group(1)))
    if seen != list(range(1, iterations + 1)):
        raise Failure("training example: iterations printed %s, want 1..%d"
                      % (seen, iterations))
    if "trained %d iterations" % iterations not in out:
        raise Failure("training example: no final line")
    return True


def main(argv=None):
    """Runs the steps; returns the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--venv", required=True,
                        help="the venv to create (removed first)")
    parser.add_argument("--source", default=HERE,
                        help="the package's source folder (default: this "
                             "script's)")
    parser.add_argument("--iterations", type=int, default=3,
                        help="iterations of the training example")
    args = parser.parse_args(argv)
    world = os.environ.get("AUVHUNT_WORLD_BIN", "")
    if not os.path.isfile(world):
        print("package_test: skipped: AUVHUNT_WORLD_BIN=%r is not built"
              % world)
        return SKIP
    source = os.path.realpath(args.source)
    venv = os.path.abspath(args.venv)
    outside = tempfile.mkdtemp(prefix="auvhunt-package-test-")
    try:
        python = make_venv(venv, source)
        check_installed(python, venv, source, outside)
        contract_tests(python, source, outside)
        trained = training_example(python, source, outside, args.iterations)
    except (Failure, subprocess.TimeoutExpired) as error:
        print("package_test: FAILED: %s" % error, file=sys.stderr)
        return 1
    finally:
        shutil.rmtree(outside, ignore_errors=True)
    if not trained:
        print("package_test: the training example was skipped: no torch in "
              "the venv (Debian: python3-torch)")
        return SKIP
    print("package_test: passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
