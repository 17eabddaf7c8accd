"""The generated gRPC stubs of ``auvhunt.v1`` (proto/auvhunt/v1/world.proto).

protoc names the generated modules after the proto's path:
``auvhunt/v1/world_pb2.py`` and ``world_pb2_grpc.py``, which imports
``auvhunt.v1.world_pb2``. Their top folder would clash with this package,
so it is never put on ``sys.path``: :func:`load_stubs` adds the generated
``auvhunt/`` folder to this package's search path instead, and the stubs
become its subpackage ``auvhunt.v1``.

The folder holding ``auvhunt/v1/world_pb2.py`` is, in this order:

1. the one named by the environment variable ``AUVHUNT_PYTHON_STUBS`` (the
   CMake target ``python_stubs`` writes ``<build>/python``);
2. the first entry of ``sys.path`` that holds one;
3. a temporary folder (removed at exit) the stubs are generated into with
   ``protoc`` and ``grpc_python_plugin``, if both are installed.
"""

import atexit
import importlib
import os
import shutil
import subprocess
import sys
import tempfile

__all__ = ["load_stubs"]

_STUB = os.path.join("auvhunt", "v1", "world_pb2.py")
_PROTO_RELATIVE = os.path.join("auvhunt", "v1", "world.proto")
_stubs = None


def _find_tool(name):
    """Returns the path of a tool on PATH or in /usr/bin, or None."""
    found = shutil.which(name)
    if found:
        return found
    candidate = os.path.join("/usr/bin", name)
    return candidate if os.access(candidate, os.X_OK) else None


def _proto_root():
    """The folder holding auvhunt/v1/world.proto (env AUVHUNT_PROTO_DIR or
    the project's proto/ three levels above this file)."""
    root = os.environ.get("AUVHUNT_PROTO_DIR")
    if root:
        return root
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.normpath(os.path.join(here, os.pardir, os.pardir,
                                         os.pardir, "proto"))


def _generate_stubs():
    """Generates the stubs into a temporary folder (removed at exit) with
    protoc and grpc_python_plugin and returns the folder.

    Raises ImportError naming what is missing.
    """
    protoc = _find_tool("protoc")
    plugin = _find_tool("grpc_python_plugin")
    proto_root = _proto_root()
    proto = os.path.join(proto_root, _PROTO_RELATIVE)
    missing = [what for what, ok in (("protoc", protoc),
                                     ("grpc_python_plugin", plugin),
                                     (proto, os.path.isfile(proto))) if not ok]
    if missing:
        raise ImportError(
            "auvhunt stubs not found: set AUVHUNT_PYTHON_STUBS to the folder "
            "the CMake target python_stubs writes (<build>/python), or "
            "install protoc and grpc_python_plugin to generate them "
            "(missing: "
            + ", ".join(missing) + ")")
    out = tempfile.mkdtemp(prefix="auvhunt-stubs-")
    atexit.register(shutil.rmtree, out, True)
    command = [protoc, "-I", proto_root, "--python_out=" + out,
               "--grpc_out=" + out, "--plugin=protoc-gen-grpc=" + plugin,
               proto]
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise ImportError("protoc failed to generate the auvhunt stubs: "
                          + done.stderr.strip())
    return out


def _stub_folder():
    """The folder of steps 1 and 2 of the module docstring, or None.

    Raises ImportError when AUVHUNT_PYTHON_STUBS names a folder without
    the stubs.
    """
    folder = os.environ.get("AUVHUNT_PYTHON_STUBS")
    if folder:
        if not os.path.isfile(os.path.join(folder, _STUB)):
            raise ImportError(
                "AUVHUNT_PYTHON_STUBS=%s holds no %s "
                "(build the CMake target python_stubs)" % (folder, _STUB))
        return folder
    for entry in sys.path:
        if entry and os.path.isfile(os.path.join(entry, _STUB)):
            return entry
    return None


def _import_from(folder):
    """Imports the stubs in ``folder`` as this package's ``v1``."""
    package = sys.modules[__package__]
    generated = os.path.abspath(os.path.join(folder, "auvhunt"))
    if generated not in package.__path__:
        package.__path__.append(generated)
    world_pb2 = importlib.import_module(__package__ + ".v1.world_pb2")
    world_pb2_grpc = importlib.import_module(
        __package__ + ".v1.world_pb2_grpc")
    return world_pb2, world_pb2_grpc


def load_stubs():
    """Returns the generated modules ``(world_pb2, world_pb2_grpc)``.

    Looked up once (see the module docstring for the order) and cached.
    Raises ImportError saying what is missing when there are none.
    """
    global _stubs
    if _stubs is None:
        folder = _stub_folder() or _generate_stubs()
        _stubs = _import_from(folder)
    return _stubs
