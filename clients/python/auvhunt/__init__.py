"""Python client for the auvhunt world service (``auvhunt-world``) and
learner service (``auvhunt-learner``).

For the world service, three layers, each built on the one before:

``WorldClient`` (``auvhunt.client``)
    A thin wrapper around the gRPC stub of ``auvhunt.v1.WorldService``
    (``proto/auvhunt/v1/world.proto``). Packed float32 fields come back as
    numpy arrays shaped as the proto's header comment says, outcomes as names
    (``"capture"``, ``"timeout"``, ...), and every gRPC error is re-raised as
    a :class:`WorldError` carrying the status code and the server's message.

``VectorEnv`` (``auvhunt.vector_env``)
    A Gymnasium vector environment over one world (a batch of ``num_envs``
    episodes of six hunters each, stepped together), following
    Gymnasium 0.29's vector API: ``observation_space`` / ``action_space``
    (batched) and ``single_observation_space`` / ``single_action_space``
    from the spec's bounds, same-step autoreset with ``final_observation``
    / ``final_info`` and their ``_`` masks.

``ParallelEnv`` (``auvhunt.parallel_env``)
    A PettingZoo parallel environment over one env of a ``VectorEnv``
    (agents ``"hunter_0"`` ... ``"hunter_5"``; ``observation_space(agent)``
    and ``action_space(agent)`` as methods).

The spaces are ``gymnasium.spaces.Box`` when Gymnasium is importable, else
``auvhunt.spaces.Box`` (the same attributes and ``contains`` / ``sample`` /
``seed``). Settings take the CLI's names (``delay``, ``loss``, ``envs``,
... : ``CONFIG_FIELDS``); earlier names (``CONFIG_ALIASES``) still work with
a DeprecationWarning.

Episode numbering, seeds and auto-reset follow
docs/simulation.md#batches-auto-reset-and-seeds exactly, as the server
implements them:

* Episodes are numbered e = 0, 1, ... in the order they start (ties by env
  index) and episode e uses seed ``seed + e``. A reset of every env restarts
  the numbering at 0, so env k runs episode k with seed ``seed + k``: a batch
  of N equals N single runs with seeds ``seed`` ... ``seed + N - 1``.
* Same-step auto-reset: when env k's episode ends during a step, that step's
  reply carries the ended episode's reward, ``terminated``/``truncated`` and
  outcome, plus its last observation in ``final_observation[k]`` (and
  ``final_global_state[k]``), while ``observation[k]`` is already the first
  observation of the next episode (Gymnasium 0.29's convention, with the
  final observation beside the new one).
* ``terminated`` is every outcome but ``timeout``; ``truncated`` is
  ``timeout`` (learners bootstrap through it).

For the learner service, ``LearnerClient`` (``auvhunt.learner``) wraps the
gRPC stub of ``auvhunt.v1.LearnerService``
(``proto/auvhunt/v1/learner.proto``, docs/learner_service.md): training
runs and evaluations as jobs on the server (start, watch, stop, resume,
evaluate, export the policy, upload demonstrations). Replies are plain
dataclasses (``RunInfo``, ``RunProgress``, ``EvaluationSummary``,
``EvaluateProgress``: ``auvhunt.runs``), and every gRPC error is re-raised
as a :class:`LearnerError` carrying the status code and the server's
message.

``load_actor`` (``auvhunt.actors``) loads exported actors (``actors.json``
and ``actors.bin``, as training runs and ``LearnerClient.export_policy``
write them) and computes their deterministic actions with numpy, as
``auvhunt run --policy learned`` does; residual actors add their correction
to the actions of the scripted base a world serves as its expert
(``expert=actor.residual_base``, ``actor.act(obs, infos["expert_action"])``).

An installed package (``pip install ./clients/python``) holds the generated
gRPC stubs as its subpackage ``auvhunt.v1``. From the source tree they are
found as ``auvhunt.stubs`` says: the folder named by the environment
variable ``AUVHUNT_PYTHON_STUBS`` (the CMake target ``python_stubs`` writes
them to ``<build>/python``), then ``sys.path``, and as a last resort
generated into a temporary folder with ``protoc`` and ``grpc_python_plugin``
if both are installed (``load_stubs`` for the world's,
``load_learner_stubs`` for the learner's).
"""

from .actors import ActorError, ExportedActor, load_actor
from .client import (CONFIG_ALIASES, CONFIG_FIELDS, DEFAULT_ADDRESS, Spec,
                     StepResult, WorldClient, WorldError, outcome_name)
from .errors import ServiceError
from .learner import LearnerClient, LearnerError
from .parallel_env import ParallelEnv
from .runs import EvaluateProgress, EvaluationSummary, RunInfo, RunProgress
from .spaces import Box
from .stubs import load_learner_stubs, load_stubs
from .vector_env import GYMNASIUM_API, VectorEnv
from .version import __version__

__all__ = [
    "ActorError",
    "Box",
    "CONFIG_ALIASES",
    "CONFIG_FIELDS",
    "DEFAULT_ADDRESS",
    "EvaluateProgress",
    "EvaluationSummary",
    "ExportedActor",
    "GYMNASIUM_API",
    "LearnerClient",
    "LearnerError",
    "ParallelEnv",
    "RunInfo",
    "RunProgress",
    "ServiceError",
    "Spec",
    "StepResult",
    "VectorEnv",
    "WorldClient",
    "WorldError",
    "__version__",
    "load_actor",
    "load_learner_stubs",
    "load_stubs",
    "outcome_name",
]
