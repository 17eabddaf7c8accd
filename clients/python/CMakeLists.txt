# The Python client of the world and learner services (the package
# auvhunt/), on Debian's /usr/bin/python3 with python3-grpcio,
# python3-protobuf and numpy.
#
# The stubs are generated with the system protoc and grpc_python_plugin (not
# grpc_tools) into ${PROJECT_BINARY_DIR}/python/auvhunt/v1/. That folder is
# never put on sys.path, so no package file is written at its top (it would
# pass for the client's own auvhunt package): auvhunt/stubs.py adds the
# folder named by AUVHUNT_PYTHON_STUBS (${PROJECT_BINARY_DIR}/python) to the
# package's search path and imports the stubs as auvhunt.v1.
#
# The package installs with pip (pyproject.toml; setup.py generates the same
# stubs into it at build time): the CTest test python_package installs it
# into a fresh venv in the build tree and runs its Gymnasium and PettingZoo
# contract tests and the training example there (package_test.py).
#
# The CTest tests must be added after enable_testing() to be registered.
set(AUVHUNT_PY_OUT ${PROJECT_BINARY_DIR}/python)
set(AUVHUNT_PY_PROTO_ROOT ${PROJECT_SOURCE_DIR}/proto)
set(AUVHUNT_PY_PROTOS
  ${AUVHUNT_PY_PROTO_ROOT}/auvhunt/v1/world.proto
  ${AUVHUNT_PY_PROTO_ROOT}/auvhunt/v1/learner.proto)

find_program(GRPC_PYTHON_PLUGIN grpc_python_plugin)
if(NOT GRPC_PYTHON_PLUGIN)
  message(WARNING "grpc_python_plugin not found (Debian: protobuf-compiler-grpc): "
                  "no Python stubs, no python_client test")
  return()
endif()

set(AUVHUNT_PY_STUBS
  ${AUVHUNT_PY_OUT}/auvhunt/v1/world_pb2.py
  ${AUVHUNT_PY_OUT}/auvhunt/v1/world_pb2_grpc.py
  ${AUVHUNT_PY_OUT}/auvhunt/v1/learner_pb2.py
  ${AUVHUNT_PY_OUT}/auvhunt/v1/learner_pb2_grpc.py)
add_custom_command(
  OUTPUT ${AUVHUNT_PY_STUBS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${AUVHUNT_PY_OUT}/auvhunt/v1
  COMMAND protobuf::protoc
    --proto_path=${AUVHUNT_PY_PROTO_ROOT}
    --python_out=${AUVHUNT_PY_OUT}
    --grpc_out=${AUVHUNT_PY_OUT}
    --plugin=protoc-gen-grpc=${GRPC_PYTHON_PLUGIN}
    ${AUVHUNT_PY_PROTOS}
  DEPENDS ${AUVHUNT_PY_PROTOS}
  COMMENT "Generating Python stubs from auvhunt/v1/world.proto and learner.proto"
  VERBATIM)
add_custom_target(python_stubs ALL DEPENDS ${AUVHUNT_PY_STUBS})

# Starts a real auvhunt-world and a real auvhunt-learner on free ports, and
# runs `auvhunt run` for the exported actors' agreement (the tests of each
# skip if it is not built).
add_test(NAME python_client
  COMMAND /usr/bin/python3 -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p "test_*.py")
set_tests_properties(python_client PROPERTIES
  ENVIRONMENT "AUVHUNT_PYTHON_STUBS=${PROJECT_BINARY_DIR}/python;AUVHUNT_WORLD_BIN=${PROJECT_BINARY_DIR}/bin/auvhunt-world;AUVHUNT_LEARNER_BIN=${PROJECT_BINARY_DIR}/bin/auvhunt-learner;AUVHUNT_CLI_BIN=${PROJECT_BINARY_DIR}/bin/auvhunt;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 300)

# pip install into a fresh venv (Debian's python3-venv), then the contract
# tests and examples/train_tiny.py with the venv's Python, from outside the
# source tree; exit 77 (skipped) without auvhunt-world or python3-torch.
add_test(NAME python_package
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/package_test.py
    --venv ${CMAKE_CURRENT_BINARY_DIR}/package-venv
    --source ${CMAKE_CURRENT_SOURCE_DIR} --iterations 3)
set_tests_properties(python_package PROPERTIES
  ENVIRONMENT "AUVHUNT_WORLD_BIN=${PROJECT_BINARY_DIR}/bin/auvhunt-world;PYTHONDONTWRITEBYTECODE=1"
  SKIP_RETURN_CODE 77
  TIMEOUT 240)
