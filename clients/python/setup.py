"""The build of the auvhunt package (metadata in pyproject.toml).

Two things pyproject.toml cannot say:

* the version, which is the project's (``project(auvhunt VERSION ...)`` in
  the repository's CMakeLists.txt, as ``auvhunt --version`` prints it);
* the gRPC stubs: ``build_py`` generates ``auvhunt/v1/{world,learner}_pb2.py``
  and ``_pb2_grpc.py`` into the build from ``proto/auvhunt/v1/*.proto`` with
  ``protoc`` and ``grpc_python_plugin`` (Debian's protobuf-compiler and
  protobuf-compiler-grpc), so the installed package holds them.

The proto folder is the repository's (two levels above this file), or the
one named by the environment variable AUVHUNT_PROTO_DIR.
"""

import os
import re
import shutil
import subprocess

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))
REPOSITORY = os.path.normpath(os.path.join(HERE, os.pardir, os.pardir))
PROTOS = ("world", "learner")


def project_version():
    """The version in the repository's CMakeLists.txt."""
    path = os.path.join(REPOSITORY, "CMakeLists.txt")
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as error:
        raise SystemExit("auvhunt: %s: %s (build the package from the "
                         "repository)" % (path, error.strerror)) from None
    match = re.search(r"project\(\s*auvhunt\s+VERSION\s+([0-9][0-9.]*)", text)
    if not match:
        raise SystemExit("auvhunt: %s: no project(auvhunt VERSION ...)" % path)
    return match.group(1)


def find_tool(name):
    """The path of a tool on PATH or in /usr/bin; SystemExit naming the
    Debian package otherwise."""
    found = shutil.which(name) or (
        "/usr/bin/" + name if os.access("/usr/bin/" + name, os.X_OK) else None)
    if not found:
        package = {"protoc": "protobuf-compiler",
                   "grpc_python_plugin": "protobuf-compiler-grpc"}[name]
        raise SystemExit("auvhunt: %s not found (Debian: apt-get install %s)"
                         % (name, package))
    return found


class BuildPyWithStubs(build_py):
    """build_py, then the gRPC stubs generated into the build's auvhunt/v1/."""

    def run(self):
        super().run()
        proto_root = os.environ.get("AUVHUNT_PROTO_DIR") or os.path.join(
            REPOSITORY, "proto")
        protos = [os.path.join(proto_root, "auvhunt", "v1", name + ".proto")
                  for name in PROTOS]
        missing = [p for p in protos if not os.path.isfile(p)]
        if missing:
            raise SystemExit("auvhunt: no %s (build the package from the "
                             "repository, or set AUVHUNT_PROTO_DIR)"
                             % ", ".join(missing))
        out = os.path.join(self.build_lib, "auvhunt", "v1")
        os.makedirs(out, exist_ok=True)
        command = [find_tool("protoc"), "--proto_path=" + proto_root,
                   "--python_out=" + self.build_lib,
                   "--grpc_out=" + self.build_lib,
                   "--plugin=protoc-gen-grpc=" + find_tool("grpc_python_plugin"),
                   *protos]
        self.announce("generating the gRPC stubs: " + " ".join(command), 2)
        done = subprocess.run(command, capture_output=True, text=True,
                              check=False)
        if done.returncode != 0:
            raise SystemExit("auvhunt: protoc failed: " + done.stderr.strip())
        with open(os.path.join(out, "__init__.py"), "w", encoding="utf-8") as f:
            f.write('"""The gRPC stubs of proto/auvhunt/v1, generated at build '
                    'time."""\n')


setup(version=project_version(), packages=["auvhunt"],
      cmdclass={"build_py": BuildPyWithStubs})
