"""The generated gRPC stubs of ``auvhunt.v1`` (proto/auvhunt/v1/world.proto
and learner.proto).

protoc names the generated modules after the proto's path:
``auvhunt/v1/world_pb2.py`` and ``world_pb2_grpc.py``, which imports
``auvhunt.v1.world_pb2`` (and likewise ``learner_pb2.py`` and
``learner_pb2_grpc.py``), so they are this package's subpackage
``auvhunt.v1``.

An installed package holds them: its build (``setup.py``) generates them
into ``auvhunt/v1/`` with ``protoc`` and ``grpc_python_plugin``, and
:func:`load_stubs` and :func:`load_learner_stubs` import those. The source
tree has no ``auvhunt/v1/``; there the stubs are looked up elsewhere, and
the folder holding the generated ``auvhunt/`` is added to this package's
search path (it is never put on ``sys.path``, where its top folder would
pass for this package). The folder holding ``auvhunt/v1/world_pb2.py``
(for :func:`load_stubs`) or ``auvhunt/v1/learner_pb2.py`` (for
:func:`load_learner_stubs`) is, in this order:

1. the one named by the environment variable ``AUVHUNT_PYTHON_STUBS`` (the
   CMake target ``python_stubs`` writes ``<build>/python``);
2. the first entry of ``sys.path`` that holds one;
3. a temporary folder (removed at exit) the stubs of both protos are
   generated into with ``protoc`` and ``grpc_python_plugin``, if both are
   installed (once per process, shared by both loaders).
"""

import atexit
import importlib
import os
import shutil
import subprocess
import sys
import tempfile

__all__ = ["load_learner_stubs", "load_stubs", "packaged_stubs"]

# The protos generated together, each into auvhunt/v1/NAME_pb2(_grpc).py.
_PROTOS = ("world", "learner")
_stubs = {}
_generated = None


def _stub_relative(name):
    """``auvhunt/v1/NAME_pb2.py``."""
    return os.path.join("auvhunt", "v1", name + "_pb2.py")


def _proto_relative(name):
    """``auvhunt/v1/NAME.proto``."""
    return os.path.join("auvhunt", "v1", name + ".proto")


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


def _generate_stubs(name):
    """Generates the stubs of every proto of ``_PROTOS`` into a temporary
    folder (removed at exit) with protoc and grpc_python_plugin and returns
    the folder; done once, later calls return the same folder.

    Raises ImportError naming what is missing (the tools, or the proto
    ``name`` the caller needs).
    """
    global _generated
    if _generated is None:
        protoc = _find_tool("protoc")
        plugin = _find_tool("grpc_python_plugin")
        proto_root = _proto_root()
        protos = [os.path.join(proto_root, _proto_relative(p))
                  for p in _PROTOS]
        needed = os.path.join(proto_root, _proto_relative(name))
        missing = [what for what, ok in (
            ("protoc", protoc), ("grpc_python_plugin", plugin),
            (needed, os.path.isfile(needed))) if not ok]
        if missing:
            raise ImportError(
                "auvhunt stubs not found: set AUVHUNT_PYTHON_STUBS to the "
                "folder the CMake target python_stubs writes (<build>/python), "
                "or install protoc and grpc_python_plugin to generate them "
                "(missing: "
                + ", ".join(missing) + ")")
        out = tempfile.mkdtemp(prefix="auvhunt-stubs-")
        atexit.register(shutil.rmtree, out, True)
        command = [protoc, "-I", proto_root, "--python_out=" + out,
                   "--grpc_out=" + out, "--plugin=protoc-gen-grpc=" + plugin]
        command += [proto for proto in protos if os.path.isfile(proto)]
        done = subprocess.run(command, capture_output=True, text=True,
                              check=False)
        if done.returncode != 0:
            raise ImportError("protoc failed to generate the auvhunt stubs: "
                              + done.stderr.strip())
        _generated = out
    if not os.path.isfile(os.path.join(_generated, _stub_relative(name))):
        raise ImportError("the auvhunt stubs generated into %s hold no %s "
                          "(no %s under %s)"
                          % (_generated, _stub_relative(name),
                             _proto_relative(name), _proto_root()))
    return _generated


def _stub_folder(name):
    """The folder of steps 1 and 2 of the module docstring holding the
    stubs of the proto ``name``, or None.

    Raises ImportError when AUVHUNT_PYTHON_STUBS names a folder without
    them.
    """
    stub = _stub_relative(name)
    folder = os.environ.get("AUVHUNT_PYTHON_STUBS")
    if folder:
        if not os.path.isfile(os.path.join(folder, stub)):
            raise ImportError(
                "AUVHUNT_PYTHON_STUBS=%s holds no %s "
                "(build the CMake target python_stubs)" % (folder, stub))
        return folder
    for entry in sys.path:
        if entry and os.path.isfile(os.path.join(entry, stub)):
            return entry
    return None


def _import_from(folder, name):
    """Imports the stubs of the proto ``name`` in ``folder`` as this
    package's ``v1.NAME_pb2`` and ``v1.NAME_pb2_grpc``."""
    package = sys.modules[__package__]
    generated = os.path.abspath(os.path.join(folder, "auvhunt"))
    if generated not in package.__path__:
        package.__path__.append(generated)
    pb2 = importlib.import_module("%s.v1.%s_pb2" % (__package__, name))
    pb2_grpc = importlib.import_module(
        "%s.v1.%s_pb2_grpc" % (__package__, name))
    return pb2, pb2_grpc


def _packaged(name):
    """Whether this package holds the stubs of the proto ``name`` (an
    installed package: ``auvhunt/v1/NAME_pb2.py`` beside this file)."""
    here = os.path.dirname(os.path.abspath(__file__))
    return (os.path.isfile(os.path.join(here, "v1", "__init__.py"))
            and os.path.isfile(os.path.join(here, "v1", name + "_pb2.py")))


def _load(name):
    """The stubs of the proto ``name``, looked up once and cached."""
    if name not in _stubs:
        if _packaged(name):
            _stubs[name] = (
                importlib.import_module("%s.v1.%s_pb2" % (__package__, name)),
                importlib.import_module(
                    "%s.v1.%s_pb2_grpc" % (__package__, name)))
        else:
            folder = _stub_folder(name) or _generate_stubs(name)
            _stubs[name] = _import_from(folder, name)
    return _stubs[name]


def packaged_stubs():
    """Whether the stubs are this package's own (an installed package)
    rather than looked up or generated at run time."""
    return all(_packaged(name) for name in _PROTOS)


def load_stubs():
    """Returns the generated modules ``(world_pb2, world_pb2_grpc)``.

    Looked up once (see the module docstring for the order) and cached.
    Raises ImportError saying what is missing when there are none.
    """
    return _load("world")


def load_learner_stubs():
    """Returns the generated modules ``(learner_pb2, learner_pb2_grpc)``.

    Looked up once, as :func:`load_stubs` looks up the world's (see the
    module docstring for the order), and cached. Raises ImportError saying
    what is missing when there are none.
    """
    return _load("learner")
