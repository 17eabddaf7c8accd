"""Python client for the auvhunt world service (``auvhunt-world``).

Three layers, each built on the one before:

``WorldClient``
    A thin wrapper around the gRPC stub of ``auvhunt.v1.WorldService``
    (``proto/auvhunt/v1/world.proto``). Packed float32 fields come back as
    numpy arrays shaped as the proto's header comment says, outcomes as names
    (``"capture"``, ``"timeout"``, ...), and every gRPC error is re-raised as
    a :class:`WorldError` carrying the status code and the server's message.

``VectorEnv``
    A Gymnasium-style vector environment over one world (a batch of
    ``num_envs`` episodes of six hunters each, stepped together).

``ParallelEnv``
    A PettingZoo-parallel-style per-agent view of one env of a ``VectorEnv``
    (agents ``"hunter_0"`` ... ``"hunter_5"``).

Episode numbering, seeds and auto-reset follow SPEC §4.4 exactly, as the
server implements them:

* Episodes are numbered e = 0, 1, ... in the order they start (ties by env
  index) and episode e uses seed ``seed + e``. A reset of every env restarts
  the numbering at 0, so env k runs episode k with seed ``seed + k``: a batch
  of N equals N single runs with seeds ``seed`` ... ``seed + N - 1``.
* Same-step auto-reset: when env k's episode ends during a step, that step's
  reply carries the ended episode's reward, ``terminated``/``truncated`` and
  outcome, plus its last observation in ``final_observation[k]`` (and
  ``final_global_state[k]``), while ``observation[k]`` is already the first
  observation of the next episode (the pre-1.0 Gymnasium convention, with
  the final observation beside the new one, as in EnvPool).
* ``terminated`` is every outcome but ``timeout``; ``truncated`` is
  ``timeout`` (learners bootstrap through it).

The generated stubs (``auvhunt/v1/world_pb2.py`` and ``world_pb2_grpc.py``)
are looked up in the folder named by the environment variable
``AUVHUNT_PYTHON_STUBS`` (added to ``sys.path``; the CMake target
``python_stubs`` writes them to ``<build>/python``), then on ``sys.path``,
and as a last resort generated into a temporary folder with ``protoc`` and
``grpc_python_plugin`` if both are installed.
"""

import atexit
import json
import os
import shutil
import subprocess
import sys
import tempfile

import grpc
import numpy as np

__all__ = [
    "WorldError",
    "Spec",
    "StepResult",
    "WorldClient",
    "VectorEnv",
    "ParallelEnv",
    "load_stubs",
    "outcome_name",
]

DEFAULT_ADDRESS = "127.0.0.1:50051"

# WorldConfig fields a caller may set (proto/auvhunt/v1/world.proto).
CONFIG_FIELDS = (
    "num_envs",
    "latency",
    "update_period",
    "warmup",
    "reward",
    "seed",
    "jitter",
    "relative_bearing",
    "max_steps",
    "current_preset",
    "current_speed",
    "keep_trajectories",
    "loss_probability",
    "extra_latency_max",
)

_PROTO_RELATIVE = os.path.join("auvhunt", "v1", "world.proto")
_stubs = None


# ---------------------------------------------------------------------------
# Stubs
# ---------------------------------------------------------------------------

def _import_stubs():
    from auvhunt.v1 import world_pb2, world_pb2_grpc
    return world_pb2, world_pb2_grpc


def _find_tool(name):
    """Returns the path of a tool on PATH or in /usr/bin, or None."""
    found = shutil.which(name)
    if found:
        return found
    candidate = os.path.join("/usr/bin", name)
    return candidate if os.access(candidate, os.X_OK) else None


def _proto_root():
    """The folder holding auvhunt/v1/world.proto (env AUVHUNT_PROTO_DIR or
    the project's proto/ next to this file)."""
    root = os.environ.get("AUVHUNT_PROTO_DIR")
    if root:
        return root
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.normpath(os.path.join(here, os.pardir, os.pardir, "proto"))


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
    for package in (os.path.join(out, "auvhunt"),
                    os.path.join(out, "auvhunt", "v1")):
        open(os.path.join(package, "__init__.py"), "a").close()
    return out


def load_stubs():
    """Returns the generated modules ``(world_pb2, world_pb2_grpc)``.

    Looked up once (see the module docstring for the order) and cached.
    """
    global _stubs
    if _stubs is not None:
        return _stubs
    folder = os.environ.get("AUVHUNT_PYTHON_STUBS")
    if folder:
        if not os.path.isfile(os.path.join(folder, "auvhunt", "v1",
                                           "world_pb2.py")):
            raise ImportError(
                "AUVHUNT_PYTHON_STUBS=%s holds no auvhunt/v1/world_pb2.py "
                "(build the CMake target python_stubs)" % folder)
        if folder not in sys.path:
            sys.path.insert(0, folder)
    try:
        _stubs = _import_stubs()
    except ImportError:
        if folder:
            raise
        sys.path.insert(0, _generate_stubs())
        _stubs = _import_stubs()
    return _stubs


# ---------------------------------------------------------------------------
# Errors and conversions
# ---------------------------------------------------------------------------

class WorldError(Exception):
    """A request the world service (or the client, before sending) refused.

    Attributes:
        code: the ``grpc.StatusCode`` (e.g. ``INVALID_ARGUMENT``,
            ``NOT_FOUND``, ``RESOURCE_EXHAUSTED``, ``UNAVAILABLE``).
        message: the server's message; it names the offending field, e.g.
            ``"actions[0][1][2]: must be finite, got nan"``.
        rpc: the name of the call that failed, or None.
    """

    def __init__(self, code, message, rpc=None):
        self.code = code
        self.message = message
        self.rpc = rpc
        super().__init__(code, message)

    @property
    def code_name(self):
        """The status code's name, e.g. ``"INVALID_ARGUMENT"``."""
        return getattr(self.code, "name", str(self.code))

    def __str__(self):
        prefix = "%s failed: " % self.rpc if self.rpc else ""
        return "%s%s: %s" % (prefix, self.code_name, self.message)


def outcome_name(value):
    """The SPEC name of an ``auvhunt.v1.Outcome`` value: ``"running"``,
    ``"capture"``, ``"obstacle_collision"``, ``"hunter_collision"``,
    ``"out_of_bounds"``, ``"evader_escape"`` or ``"timeout"``."""
    world_pb2, _ = load_stubs()
    try:
        name = world_pb2.Outcome.Name(value)
    except ValueError:
        return "outcome_%d" % value
    return name[len("OUTCOME_"):].lower()


def _summary(message):
    """An ``EpisodeSummary`` message as a plain dict."""
    return {
        "env": message.env,
        "episode": message.episode,
        "seed": message.seed,
        "outcome": outcome_name(message.outcome),
        "steps": message.steps,
        "first_detection_step": message.first_detection_step,
        "mean_return": message.mean_return,
        "mean_reward_per_step": message.mean_reward_per_step,
    }


def _packed(values, shape, field, dtype=np.float32):
    """A repeated proto field as a numpy array of the given shape."""
    array = np.array(values, dtype=dtype)
    expected = int(np.prod(shape))
    if array.size != expected:
        raise WorldError(grpc.StatusCode.INTERNAL,
                         "%s: expected %d numbers from the server, got %d"
                         % (field, expected, array.size))
    return array.reshape(shape)


def _pose(pose, field):
    """A Pose message from a dict (x, y, z, heading) or a sequence
    ``(x, y, z[, heading])``."""
    world_pb2, _ = load_stubs()
    if isinstance(pose, world_pb2.Pose):
        return pose
    if isinstance(pose, dict):
        unknown = set(pose) - {"x", "y", "z", "heading"}
        if unknown:
            raise WorldError(grpc.StatusCode.INVALID_ARGUMENT,
                             "%s: unknown keys %s" % (field, sorted(unknown)))
        return world_pb2.Pose(**{k: float(v) for k, v in pose.items()})
    values = [float(v) for v in pose]
    if len(values) not in (3, 4):
        raise WorldError(grpc.StatusCode.INVALID_ARGUMENT,
                         "%s: expected (x, y, z[, heading]), got %d numbers"
                         % (field, len(values)))
    values += [0.0] * (4 - len(values))
    return world_pb2.Pose(x=values[0], y=values[1], z=values[2],
                          heading=values[3])


def _layout_text(layout_json):
    """Layout JSON text from text or a dict/list."""
    if layout_json is None or isinstance(layout_json, str):
        return layout_json
    return json.dumps(layout_json)


class Spec:
    """The layout of observations, actions and global state of a world.

    Attributes:
        num_envs, num_hunters, max_steps: ints.
        observation_names, action_names, global_state_names: lists of names.
        observation_low/high, action_low/high, global_state_low/high:
            float32 arrays of the bounds.
        reward_terms: names of the logged reward terms (``reward_terms``
            arrays have one entry per name, in this order).
        layout_json: the world's layout with every default filled in.
    """

    def __init__(self, message):
        self.num_envs = message.num_envs
        self.num_hunters = message.num_hunters
        self.max_steps = message.max_steps
        self.reward_terms = list(message.reward_terms)
        self.layout_json = message.layout_json
        for part in ("observation", "action", "global_state"):
            fields = getattr(message, part)
            setattr(self, part + "_names", [f.name for f in fields])
            setattr(self, part + "_low",
                    np.array([f.low for f in fields], dtype=np.float32))
            setattr(self, part + "_high",
                    np.array([f.high for f in fields], dtype=np.float32))

    @property
    def observation_dim(self):
        """Numbers per hunter observation (40 for six hunters)."""
        return len(self.observation_names)

    @property
    def action_dim(self):
        """Numbers per hunter action (3: Δu, Δw, Δψ, each in [-1, 1])."""
        return len(self.action_names)

    @property
    def global_state_dim(self):
        """Numbers of the global true state per env."""
        return len(self.global_state_names)

    def __repr__(self):
        return ("Spec(num_envs=%d, num_hunters=%d, observation_dim=%d, "
                "global_state_dim=%d, max_steps=%d)"
                % (self.num_envs, self.num_hunters, self.observation_dim,
                   self.global_state_dim, self.max_steps))


class StepResult:
    """A ``StepResponse`` (reply of Reset and Step) as numpy arrays.

    With N envs, H hunters, D observation numbers, G global-state numbers
    and T reward terms:

    ==================  ===========  =======================================
    observation         [N, H, D]    float32; first obs of the next episode
                                     where one ended (same-step auto-reset)
    reward              [N, H]       float32 (0 after a reset)
    reward_terms        [N, H, T]    float32
    terminated          [N]          bool
    truncated           [N]          bool
    outcome             [N]          str array ("running" while running)
    final_observation   [N, H, D]    float32: the last observation of the
                                     episode that ended in env k at row k,
                                     zeros where none ended
    global_state        [N, G]       float32, or None unless requested
    final_global_state  [N, G]       float32 as final_observation, or None
                                     unless global state was requested
    information_age     [N, H, H-1]  float32 steps
    final_information_age [N, H, H-1] float32 as final_observation
    episode             [N]          int64, the episode now running
    ended               list         dicts of the episodes ended this step
    has_final           [N]          bool, the rows of final_* that hold data
    ==================  ===========  =======================================

    On the wire ``final_observation`` and ``final_global_state`` hold one
    row per entry of ``ended`` (in that order); they are spread here to
    [N, ...] arrays indexed by env, as Gymnasium's vector envs do.
    """

    def __init__(self, message):
        n, h = message.num_envs, message.num_hunters
        d = message.observation_dim
        g = message.global_state_dim
        self.num_envs, self.num_hunters, self.observation_dim = n, h, d
        self.observation = _packed(message.observation, (n, h, d),
                                   "observation")
        self.reward = _packed(message.reward, (n, h), "reward")
        terms = len(message.reward_terms) // (n * h) if n * h else 0
        self.reward_terms = _packed(message.reward_terms, (n, h, terms),
                                    "reward_terms")
        self.terminated = _packed(message.terminated, (n,), "terminated",
                                  dtype=bool)
        self.truncated = _packed(message.truncated, (n,), "truncated",
                                 dtype=bool)
        names = [outcome_name(o) for o in message.outcome]
        self.outcome = _packed(names, (n,), "outcome", dtype=str)
        self.ended = [_summary(e) for e in message.ended]
        # The wire carries one final row per entry of `ended`, in that
        # order; spread them to their envs (zeros elsewhere).
        rows = [e["env"] for e in self.ended]
        for k in rows:
            if not 0 <= k < n:
                raise WorldError(grpc.StatusCode.INTERNAL,
                                 "ended.env: %d out of range [0, %d)" % (k, n))
        self.has_final = np.zeros(n, dtype=bool)
        self.has_final[rows] = True

        def spread(field, row_shape):
            """A final_* field: one wire row per ended env, spread to
            [N, ...] (zeros where none ended)."""
            out = np.zeros((n,) + row_shape, dtype=np.float32)
            out[rows] = _packed(getattr(message, field),
                                (len(rows),) + row_shape, field)
            return out

        self.final_observation = spread("final_observation", (h, d))
        if g > 0:
            self.global_state = _packed(message.global_state, (n, g),
                                        "global_state")
            self.final_global_state = spread("final_global_state", (g,))
        else:
            self.global_state = None
            self.final_global_state = None
        self.information_age = _packed(message.information_age,
                                       (n, h, max(h - 1, 0)),
                                       "information_age")
        self.final_information_age = spread("final_information_age",
                                            (h, max(h - 1, 0)))
        self.episode = _packed(message.episode, (n,), "episode",
                               dtype=np.int64)

    @property
    def done(self):
        """[N] bool: the env's episode ended in this step."""
        return self.terminated | self.truncated


# ---------------------------------------------------------------------------
# WorldClient
# ---------------------------------------------------------------------------

class WorldClient:
    """Blocking client of one ``auvhunt-world`` server.

    Args:
        address: ``host:port`` of the server.
        timeout: deadline of each call in seconds (None: no deadline).
        max_message_mb: largest reply accepted (the server's default limit
            is 64 MiB).

    Every method raises :class:`WorldError` if the server refuses the call
    (a refused request changes no state on the server). Usable as a context
    manager; :meth:`close` closes the channel.
    """

    def __init__(self, address=DEFAULT_ADDRESS, timeout=30.0,
                 max_message_mb=64):
        self._pb, pb_grpc = load_stubs()
        self.address = address
        self.timeout = timeout
        size = int(max_message_mb) * 1024 * 1024
        self._channel = grpc.insecure_channel(address, options=[
            ("grpc.max_receive_message_length", size),
            ("grpc.max_send_message_length", size),
        ])
        self._stub = pb_grpc.WorldServiceStub(self._channel)

    # -- plumbing -----------------------------------------------------------

    def _call(self, rpc, request):
        try:
            return getattr(self._stub, rpc)(request, timeout=self.timeout)
        except grpc.RpcError as error:
            code = error.code() if hasattr(error, "code") else None
            details = error.details() if hasattr(error, "details") else None
            message = details or str(error)
            if code == grpc.StatusCode.UNAVAILABLE:
                message = "server at %s unavailable: %s" % (self.address,
                                                           message)
            raise WorldError(code or grpc.StatusCode.UNKNOWN, message,
                             rpc) from None

    def _geometry(self, scenario, layout_json, world_id):
        sources = (("scenario", scenario),
                   ("layout_json", _layout_text(layout_json)),
                   ("world_id", world_id))
        given = [(k, v) for k, v in sources if v is not None]
        if len(given) != 1:
            raise WorldError(grpc.StatusCode.INVALID_ARGUMENT,
                             "geometry: give exactly one of scenario, "
                             "layout_json, world_id")
        return self._pb.GeometrySource(**dict(given))

    def close(self):
        """Closes the channel."""
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def wait_ready(self, timeout=10.0):
        """Blocks until the channel is connected; raises WorldError
        (UNAVAILABLE) after ``timeout`` seconds."""
        try:
            grpc.channel_ready_future(self._channel).result(timeout=timeout)
        except grpc.FutureTimeoutError:
            raise WorldError(grpc.StatusCode.UNAVAILABLE,
                             "no server at %s within %.1f s"
                             % (self.address, timeout)) from None

    # -- RPCs -----------------------------------------------------------------

    def list_scenarios(self):
        """The shipped scenarios: a list of dicts with ``name``,
        ``num_hunters``, ``num_obstacles`` and ``layout_json``."""
        reply = self._call("ListScenarios", self._pb.ListScenariosRequest())
        return [{"name": s.name, "num_hunters": s.num_hunters,
                 "num_obstacles": s.num_obstacles,
                 "layout_json": s.layout_json} for s in reply.scenarios]

    def validate_layout(self, layout_json):
        """Checks a layout (JSON text or a dict).

        Returns a dict ``{"valid": bool, "error": str, "normalized_json":
        str}``; an invalid layout is a value, not an exception, and
        ``error`` names the field (``"obstacles[3].rect[2]: ..."``).
        """
        reply = self._call("ValidateLayout", self._pb.ValidateLayoutRequest(
            layout_json=_layout_text(layout_json)))
        return {"valid": reply.valid, "error": reply.error,
                "normalized_json": reply.normalized_json}

    def create_world(self, scenario=None, layout_json=None, **config):
        """Creates a world (a layout and a batch of episodes, not yet reset).

        Args:
            scenario: a shipped scenario name (``"training"``, ``"test-a"``,
                ...), or
            layout_json: a layout as JSON text or a dict.
            **config: ``WorldConfig`` fields: num_envs, latency,
                update_period, warmup ("true" | "hold"), reward ("paper" |
                "shaped"), seed (episode e uses seed + e), jitter,
                relative_bearing, max_steps (0 = the layout's),
                current_preset, current_speed, keep_trajectories,
                loss_probability and extra_latency_max (a lossy acoustic
                channel, per packet and link). Unset fields take the SPEC
                defaults.

        Returns:
            ``(world_id, Spec)``.
        """
        unknown = sorted(set(config) - set(CONFIG_FIELDS))
        if unknown:
            raise TypeError("create_world: unknown config field(s) %s "
                            "(known: %s)"
                            % (unknown, ", ".join(CONFIG_FIELDS)))
        if (scenario is None) == (layout_json is None):
            raise WorldError(grpc.StatusCode.INVALID_ARGUMENT,
                             "scenario or layout_json: give exactly one")
        values = {k: v for k, v in config.items() if v is not None}
        request = self._pb.CreateWorldRequest(
            config=self._pb.WorldConfig(**values))
        if scenario is not None:
            request.scenario = scenario
        else:
            request.layout_json = _layout_text(layout_json)
        reply = self._call("CreateWorld", request)
        return reply.world_id, Spec(reply.spec)

    def get_spec(self, world_id):
        """The :class:`Spec` of a world."""
        reply = self._call("GetSpec",
                           self._pb.GetSpecRequest(world_id=world_id))
        return Spec(reply.spec)

    def reset(self, world_id, envs=None, episodes=None,
              want_global_state=False):
        """Starts fresh episodes and returns a :class:`StepResult`.

        Args:
            envs: None for every env (numbering restarts at 0: env k runs
                episode k with seed ``seed + k``), or the env indices to
                restart with the next episode numbers (every env must have
                been reset once before).
            episodes: optional explicit episode numbers, one per env in
                ``envs`` (or per env when ``envs`` is None).
            want_global_state: include the global true state.
        """
        request = self._pb.ResetRequest(
            world_id=world_id, want_global_state=want_global_state)
        if envs is not None:
            request.envs.extend(int(k) for k in envs)
        if episodes is not None:
            request.episodes.extend(int(e) for e in episodes)
        return StepResult(self._call("Reset", request))

    def step(self, world_id, actions, want_global_state=False,
             no_auto_reset=False):
        """One batched step; returns a :class:`StepResult`.

        Args:
            actions: [num_envs, num_hunters, 3] numbers in [-1, 1] (any
                shape with that many numbers in row-major order).
            want_global_state: include the global true state.
            no_auto_reset: leave ended envs ended (reset them with
                :meth:`reset`) instead of the same-step auto-reset.
        """
        try:
            flat = np.asarray(actions, dtype=np.float32).ravel()
        except (TypeError, ValueError) as error:
            raise WorldError(grpc.StatusCode.INVALID_ARGUMENT,
                             "actions: not numbers (%s)" % error,
                             "Step") from None
        request = self._pb.StepRequest(
            world_id=world_id, actions=flat.tolist(),
            want_global_state=want_global_state, no_auto_reset=no_auto_reset)
        return StepResult(self._call("Step", request))

    def get_trajectory(self, world_id, index=0):
        """One of the last finished episodes of a world.

        Args:
            index: 0 = the newest finished episode, 1 the one before, ...

        Returns:
            ``(summary dict, trajectory)`` with the trajectory parsed from
            its JSON (format ``auvhunt.trajectory.v1``).
        """
        reply = self._call("GetTrajectory", self._pb.GetTrajectoryRequest(
            world_id=world_id, index=index))
        return _summary(reply.summary), json.loads(reply.trajectory_json)

    def destroy_world(self, world_id):
        """Destroys a world (NOT_FOUND if there is none by that id)."""
        self._call("DestroyWorld",
                   self._pb.DestroyWorldRequest(world_id=world_id))

    def cast_sonar(self, pose, scenario=None, layout_json=None, world_id=None,
                   backend=""):
        """Casts the forward-looking sonar from a pose, without an episode.

        Args:
            pose: ``(x, y, z[, heading])`` or a dict with those keys (m,
                rad from +x towards +y).
            scenario / layout_json / world_id: exactly one, the geometry.
            backend: "" | "auto" | "exact" | "octree".

        Returns:
            A dict with ``bearing`` (rad, relative, CCW-positive),
            ``distance`` (m) and ``hit`` arrays, one entry per zone, and
            ``nearest`` (m).
        """
        request = self._pb.CastSonarRequest(
            geometry=self._geometry(scenario, layout_json, world_id),
            pose=_pose(pose, "pose"), backend=backend)
        reply = self._call("CastSonar", request)
        return {
            "bearing": np.array([z.bearing for z in reply.zones]),
            "distance": np.array([z.distance for z in reply.zones]),
            "hit": np.array([z.hit for z in reply.zones], dtype=bool),
            "nearest": reply.nearest,
        }

    def check_motion(self, from_pose, to_pose, scenario=None,
                     layout_json=None, world_id=None):
        """Checks a straight motion of a hunter's capsule for contact.

        Returns a dict with ``collides``, ``first_contact`` (fraction of the
        motion at first contact, 1 = none), ``clearance_from`` and
        ``clearance_to`` (m).
        """
        request = self._pb.CheckMotionRequest(
            geometry=self._geometry(scenario, layout_json, world_id),
            to=_pose(to_pose, "to"))
        # "from" is a Python keyword: set the field through CopyFrom.
        getattr(request, "from").CopyFrom(_pose(from_pose, "from"))
        reply = self._call("CheckMotion", request)
        return {"collides": reply.collides,
                "first_contact": reply.first_contact,
                "clearance_from": reply.clearance_from,
                "clearance_to": reply.clearance_to}


# ---------------------------------------------------------------------------
# VectorEnv
# ---------------------------------------------------------------------------

class VectorEnv:
    """A Gymnasium-style vector environment over one hosted world.

    Args:
        address: ``host:port`` of the server (ignored if ``client`` given).
        scenario: a shipped scenario name (default ``"training"`` when no
            ``layout_json`` is given), or
        layout_json: a layout as JSON text or a dict.
        num_envs: episodes stepped together (N).
        seed: base seed; episode e uses seed ``seed + e``.
        want_global_state: add ``global_state`` (and
            ``final_global_state``) to the infos.
        auto_reset: same-step auto-reset (default). With False, ended envs
            stay ended until :meth:`reset_envs`.
        timeout: deadline of each call in seconds.
        client: an existing :class:`WorldClient` to use (not closed by
            :meth:`close`).
        **config: further ``WorldConfig`` fields (latency, update_period,
            warmup, reward, jitter, relative_bearing, max_steps,
            current_preset, current_speed, keep_trajectories).

    Seeds and auto-reset (SPEC §4.4):

    * ``reset(seed=s)`` restarts the numbering: env k runs episode k with
      seed ``s + k`` (the world is re-created with base seed ``s`` if ``s``
      differs from the current one), so it is reproducible.
    * ``reset()`` (no seed) does the same on the first call; later calls
      start every env on the next unused episode numbers, so fresh episodes
      follow (seed ``seed + e`` still holds for every episode e).
    * ``step`` auto-resets an env in the same step its episode ends: the
      returned ``obs[k]`` is the next episode's first observation,
      ``info["final_observation"][k]`` the ended one's last, and the
      reward/terminated/truncated/outcome are those of the ended episode.

    Attributes:
        spec: the world's :class:`Spec`.
        num_envs, num_hunters, observation_dim: ints.
        seed: the current base seed.
        world_id: the hosted world's id.
        episode: [N] int64 numbers of the running episodes (after a reset).
    """

    def __init__(self, address=DEFAULT_ADDRESS, scenario=None,
                 layout_json=None, num_envs=1, seed=0,
                 want_global_state=False, auto_reset=True, timeout=30.0,
                 client=None, **config):
        unknown = sorted(set(config) - set(CONFIG_FIELDS))
        if unknown:
            raise TypeError("VectorEnv: unknown config field(s) %s" % unknown)
        if scenario is None and layout_json is None:
            scenario = "training"
        self._owns_client = client is None
        self.client = client or WorldClient(address, timeout=timeout)
        self._source = {"scenario": scenario,
                        "layout_json": _layout_text(layout_json)}
        self._config = dict(config, num_envs=int(num_envs))
        self.want_global_state = bool(want_global_state)
        self.auto_reset = bool(auto_reset)
        self.world_id = None
        self.episode = None
        self._was_reset = False
        try:
            self._create(int(seed))
        except BaseException:
            if self._owns_client:
                self.client.close()
            raise

    def _create(self, seed):
        world_id, spec = self.client.create_world(seed=seed, **self._source,
                                                  **self._config)
        self.world_id, self.spec, self.seed = world_id, spec, seed
        self._was_reset = False
        self.episode = None

    @property
    def num_envs(self):
        """N, the episodes stepped together."""
        return self.spec.num_envs

    @property
    def num_hunters(self):
        """H, hunters (agents) per env."""
        return self.spec.num_hunters

    @property
    def observation_dim(self):
        """D, numbers per hunter observation."""
        return self.spec.observation_dim

    @property
    def action_shape(self):
        """``(N, H, 3)``, the shape :meth:`step` takes."""
        return (self.num_envs, self.num_hunters, self.spec.action_dim)

    def sample_actions(self, rng=None):
        """Uniform random actions in [-1, 1] of shape :attr:`action_shape`
        (float32), from ``rng`` (a numpy Generator) or a fresh one."""
        rng = rng if rng is not None else np.random.default_rng()
        return rng.uniform(-1.0, 1.0, self.action_shape).astype(np.float32)

    def _info(self, result):
        info = {
            "episode": result.episode,
            "information_age": result.information_age,
        }
        if self.want_global_state and result.global_state is not None:
            info["global_state"] = result.global_state
        return info

    def reset(self, seed=None):
        """Starts fresh episodes in every env.

        Args:
            seed: None, or a base seed: numbering restarts at 0 and env k
                runs episode k with seed ``seed + k`` (the world is
                re-created if the seed changes). See the class docstring.

        Returns:
            ``(obs [N, H, D] float32, info)`` with info holding
            ``episode`` [N], ``information_age`` [N, H, H-1] and, when
            requested, ``global_state`` [N, G].
        """
        if seed is not None and int(seed) != self.seed:
            old = self.world_id
            self._create(int(seed))
            try:
                self.client.destroy_world(old)
            except WorldError:
                pass  # Already expired: nothing to free.
        episodes = None
        if seed is None and self._was_reset:
            start = int(self.episode.max()) + 1
            episodes = range(start, start + self.num_envs)
        result = self.client.reset(self.world_id, episodes=episodes,
                                   want_global_state=self.want_global_state)
        self._was_reset = True
        self.episode = result.episode
        return result.observation, self._info(result)

    def reset_envs(self, envs):
        """Restarts the chosen envs with the next episode numbers (the
        others keep running; their observations are repeated).

        Returns ``(obs, info)`` for every env, as :meth:`reset`.
        """
        if not self._was_reset:
            raise RuntimeError("VectorEnv.reset_envs: call reset() first")
        result = self.client.reset(self.world_id, envs=list(envs),
                                   want_global_state=self.want_global_state)
        self.episode = result.episode
        return result.observation, self._info(result)

    def step(self, actions):
        """Steps every env once.

        Args:
            actions: [N, H, 3] numbers in [-1, 1].

        Returns:
            ``(obs, reward, terminated, truncated, info)``: obs [N, H, D]
            float32 (the next episode's first observation where one ended),
            reward [N, H] float32, terminated [N] bool, truncated [N] bool,
            and info with

            * ``final_observation`` [N, H, D]: the ended episodes' last
              observations (zeros where nothing ended), with the mask
              ``_final_observation`` [N] bool;
            * ``outcome`` [N] str: ``"capture"``, ``"timeout"``, ...
              (``"running"`` where nothing ended);
            * ``episode`` [N] int64: the episodes now running;
            * ``ended``: a list of dicts (env, episode, seed, outcome,
              steps, first_detection_step, mean_return,
              mean_reward_per_step) of the episodes ended in this step;
            * ``reward_terms`` [N, H, T] (names in ``spec.reward_terms``);
            * ``information_age`` [N, H, H-1] steps, and
              ``final_information_age`` as ``final_observation``;
            * ``global_state`` [N, G] and ``final_global_state`` [N, G]
              when requested.

        Raises:
            WorldError: INVALID_ARGUMENT naming ``actions`` for a wrong
                count or a non-finite number (nothing is stepped).
        """
        if not self._was_reset:
            raise RuntimeError("VectorEnv.step: call reset() first")
        result = self.client.step(self.world_id, actions,
                                  want_global_state=self.want_global_state,
                                  no_auto_reset=not self.auto_reset)
        self.episode = result.episode
        info = self._info(result)
        info.update({
            "final_observation": result.final_observation,
            "final_information_age": result.final_information_age,
            "_final_observation": result.has_final,
            "outcome": result.outcome,
            "ended": result.ended,
            "reward_terms": result.reward_terms,
        })
        if self.want_global_state and result.final_global_state is not None:
            info["final_global_state"] = result.final_global_state
        return (result.observation, result.reward, result.terminated,
                result.truncated, info)

    def get_trajectory(self, index=0):
        """``(summary, trajectory)`` of a recently finished episode (0 =
        the newest); see :meth:`WorldClient.get_trajectory`."""
        return self.client.get_trajectory(self.world_id, index)

    def close(self):
        """Destroys the world and closes the client if this env made it.
        Safe to call twice."""
        if self.world_id is not None:
            try:
                self.client.destroy_world(self.world_id)
            except WorldError:
                pass  # Expired, or the server is gone: nothing to free.
            self.world_id = None
        if self._owns_client and self.client is not None:
            self.client.close()
            self.client = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self):
        return "VectorEnv(world_id=%r, num_envs=%d, seed=%d)" % (
            self.world_id, self.num_envs, self.seed)


# ---------------------------------------------------------------------------
# ParallelEnv
# ---------------------------------------------------------------------------

class ParallelEnv:
    """A PettingZoo-parallel-style view of one env of a :class:`VectorEnv`.

    Agents are ``"hunter_0"`` ... ``"hunter_{H-1}"``. Meant for a
    ``VectorEnv`` with ``num_envs=1``; with more envs, the other envs are
    stepped with zero actions (hold the current references) and
    ``reset(seed=...)`` resets them all.

    When an episode ends, :meth:`step` returns its final observations with
    the terminations/truncations and empties :attr:`agents`; the vector env
    has already started the next episode (same-step auto-reset), so the
    following :meth:`reset` (without a seed) just returns that episode's
    first observations. A :meth:`reset` in mid-episode restarts this env
    with the next episode number.

    Args:
        vector_env: the :class:`VectorEnv` to view.
        env_index: which of its envs.
    """

    metadata = {"name": "auvhunt_parallel_v1", "render_modes": []}

    def __init__(self, vector_env, env_index=0):
        if not 0 <= env_index < vector_env.num_envs:
            raise ValueError("env_index: %d is not in [0, %d)"
                             % (env_index, vector_env.num_envs))
        self.vector_env = vector_env
        self.env_index = env_index
        self.possible_agents = ["hunter_%d" % i
                                for i in range(vector_env.num_hunters)]
        self.agents = []
        self._pending = None  # (obs, info) of an auto-reset next episode.

    @property
    def num_agents(self):
        """Agents currently acting."""
        return len(self.agents)

    @property
    def max_num_agents(self):
        """Agents of an episode (H)."""
        return len(self.possible_agents)

    def _split(self, obs, info):
        k = self.env_index
        observations = {a: obs[k, i]
                        for i, a in enumerate(self.possible_agents)}
        infos = {}
        for i, agent in enumerate(self.possible_agents):
            infos[agent] = {
                "episode": int(info["episode"][k]),
                "information_age": info["information_age"][k, i],
            }
            if "global_state" in info:
                infos[agent]["global_state"] = info["global_state"][k]
        return observations, infos

    def reset(self, seed=None, options=None):
        """Starts an episode; returns ``(observations, infos)`` dicts keyed
        by agent (``infos[a]["episode"]`` is the episode number).

        Args:
            seed: None, or a base seed for :meth:`VectorEnv.reset`.
            options: unused (PettingZoo signature).
        """
        del options
        venv = self.vector_env
        if seed is not None or not venv._was_reset:
            obs, info = venv.reset(seed=seed)
        elif self._pending is not None:
            obs, info = self._pending
        else:
            obs, info = venv.reset_envs([self.env_index])
        self._pending = None
        self.agents = list(self.possible_agents)
        return self._split(obs, info)

    def step(self, actions):
        """Steps with ``{agent: action (3,)}`` (missing agents get zeros).

        Returns ``(observations, rewards, terminations, truncations,
        infos)`` dicts keyed by agent. At an episode's end the observations
        are its final ones and ``infos[a]`` adds ``outcome`` and
        ``episode_summary``.
        """
        if not self.agents:
            raise RuntimeError("ParallelEnv.step: the episode has ended; "
                               "call reset()")
        unknown = set(actions) - set(self.possible_agents)
        if unknown:
            raise KeyError("ParallelEnv.step: unknown agents %s"
                           % sorted(unknown))
        venv = self.vector_env
        batch = np.zeros(venv.action_shape, dtype=np.float32)
        k = self.env_index
        for i, agent in enumerate(self.possible_agents):
            if agent in actions:
                batch[k, i] = np.asarray(actions[agent], dtype=np.float32)
        obs, reward, terminated, truncated, info = venv.step(batch)
        done = bool(terminated[k] or truncated[k])
        shown = info["final_observation"] if done else obs
        observations, infos = self._split(shown, info)
        summary = next((e for e in info["ended"] if e["env"] == k), None)
        for i, agent in enumerate(self.possible_agents):
            infos[agent]["outcome"] = str(info["outcome"][k])
            infos[agent]["reward_terms"] = dict(zip(
                venv.spec.reward_terms, info["reward_terms"][k, i].tolist()))
            if summary is not None:
                infos[agent]["episode"] = summary["episode"]
                infos[agent]["episode_summary"] = summary
        rewards = {a: float(reward[k, i])
                   for i, a in enumerate(self.possible_agents)}
        terminations = {a: bool(terminated[k]) for a in self.possible_agents}
        truncations = {a: bool(truncated[k]) for a in self.possible_agents}
        if done:
            self.agents = []
            self._pending = (obs, info) if venv.auto_reset else None
        return observations, rewards, terminations, truncations, infos

    def close(self):
        """Closes the underlying vector env."""
        self.vector_env.close()
