"""``WorldClient``, a thin client of one ``auvhunt-world`` server.

It wraps the gRPC stub of ``auvhunt.v1.WorldService``
(``proto/auvhunt/v1/world.proto``): packed float32 fields come back as numpy
arrays shaped as the proto's header comment says (:class:`StepResult`,
:class:`Spec`), outcomes as names (``"capture"``, ``"timeout"``, ...), and
every gRPC error is re-raised as a :class:`WorldError` carrying the status
code and the server's message.
"""

import json

import grpc
import numpy as np

from .config import (CONFIG_ALIASES, CONFIG_FIELDS, canonical_config,
                     todays_policy_name, world_config_fields)
from .errors import ServiceError
from .stubs import load_stubs

__all__ = [
    "CONFIG_ALIASES",
    "CONFIG_FIELDS",
    "DEFAULT_ADDRESS",
    "Spec",
    "StepResult",
    "WorldClient",
    "WorldError",
    "outcome_name",
]

DEFAULT_ADDRESS = "127.0.0.1:50051"


class WorldError(ServiceError):
    """A request the world service (or the client, before sending) refused.

    Attributes:
        code: the ``grpc.StatusCode`` (e.g. ``INVALID_ARGUMENT``,
            ``NOT_FOUND``, ``RESOURCE_EXHAUSTED``, ``UNAVAILABLE``).
        message: the server's message; it names the offending field, e.g.
            ``"actions[0][1][2]: must be finite, got nan"``.
        rpc: the name of the call that failed, or None.
    """


def outcome_name(value):
    """The name of an ``auvhunt.v1.Outcome`` value, as in
    docs/model.md#capture-rule-and-termination: ``"running"``, ``"capture"``,
    ``"obstacle_collision"``, ``"hunter_collision"``, ``"out_of_bounds"``,
    ``"evader_escape"`` or ``"timeout"``."""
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
        env_spec: the whole spec as a dict (format "auvhunt.env_spec.v1",
            docs/simulation.md), with the resolved episode configuration
            under "episode" (delay and channel, reward, observation variant,
            vehicle), "volume" and "sonar".
        episode: shorthand for env_spec["episode"].
    """

    def __init__(self, message):
        self.num_envs = message.num_envs
        self.num_hunters = message.num_hunters
        self.max_steps = message.max_steps
        self.reward_terms = list(message.reward_terms)
        self.layout_json = message.layout_json
        self.env_spec = json.loads(message.spec_json) if message.spec_json else {}
        self.episode = self.env_spec.get("episode", {})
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
    expert_action       [N, H, 3]    float32: what the world's expert
                                     (config ``expert``) does on
                                     ``observation``, or None without one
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
        self.expert_action = (
            _packed(message.expert_action, (n, h, 3), "expert_action")
            if len(message.expert_action) else None)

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
        tls_ca_file: PEM roots the server's certificate must chain to; given,
            the channel is TLS (a server started with ``--tls-cert``).
        tls_cert_file, tls_key_file: this client's certificate and key, for
            a server that requires them (``--tls-client-ca``).
        auth_token_file: a file whose first line is the bearer token sent
            with every call (a server started with ``--auth-token-file``).
            A world belongs to the token that created it.

    Every method raises :class:`WorldError` if the server refuses the call
    (a refused request changes no state on the server). Usable as a context
    manager; :meth:`close` closes the channel.
    """

    def __init__(self, address=DEFAULT_ADDRESS, timeout=30.0,
                 max_message_mb=64, tls_ca_file=None, tls_cert_file=None,
                 tls_key_file=None, auth_token_file=None):
        self._pb, pb_grpc = load_stubs()
        self.address = address
        self.timeout = timeout
        size = int(max_message_mb) * 1024 * 1024
        options = [
            ("grpc.max_receive_message_length", size),
            ("grpc.max_send_message_length", size),
        ]
        self._metadata = None
        if auth_token_file is not None:
            with open(auth_token_file, encoding="utf-8") as f:
                token = f.readline().strip()
            if not token:
                raise ValueError("auth_token_file: %s: its first line is empty"
                                 % auth_token_file)
            self._metadata = (("authorization", "Bearer " + token),)
        if (tls_cert_file is None) != (tls_key_file is None):
            raise ValueError("tls_cert_file / tls_key_file: give both or neither")
        if tls_ca_file is not None:
            def read(path):
                if path is None:
                    return None
                with open(path, "rb") as f:
                    return f.read()
            credentials = grpc.ssl_channel_credentials(
                root_certificates=read(tls_ca_file),
                private_key=read(tls_key_file),
                certificate_chain=read(tls_cert_file))
            self._channel = grpc.secure_channel(address, credentials,
                                                options=options)
        elif tls_cert_file is not None:
            raise ValueError("tls_cert_file: needs tls_ca_file (TLS)")
        else:
            self._channel = grpc.insecure_channel(address, options=options)
        self._stub = pb_grpc.WorldServiceStub(self._channel)

    # -- plumbing -----------------------------------------------------------

    def _call(self, rpc, request):
        try:
            return getattr(self._stub, rpc)(request, timeout=self.timeout,
                                            metadata=self._metadata)
        except grpc.RpcError as error:
            raise WorldError.from_rpc_error(error, rpc, self.address) from None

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
                ...), a generated set ``"gen:SEED:COUNT"`` the server makes
                (episode e on layout (e + layout_offset) mod COUNT), or
            layout_json: a layout as JSON text or a dict.
            **config: the episode settings by the names of the CLI's flags
                (``auvhunt run --help``) with ``-`` as ``_``
                (:data:`CONFIG_FIELDS`): envs, seed (episode e uses seed +
                e), jitter, delay (L steps), update_period, delay_warmup
                ("true" | "hold"), loss and extra_latency (a lossy acoustic
                channel, per packet and link), reward ("paper" | "shaped" |
                "progress" | "team"), team_potential, the observation
                variants relative_bearing, evader_velocity, ring_progress
                and ring_gaps, backend ("auto" | "exact" | "octree" |
                "bullet": the world's sonar and collision back-end; all but
                octree give the same episodes); and, set by no flag,
                max_steps (0 = the layout's), current_preset, current_speed,
                keep_trajectories (finished episodes kept for
                get_trajectory; default 0, nothing recorded) and
                layout_offset. Unset settings take the defaults of
                docs/model.md. The names of :data:`CONFIG_ALIASES`
                (``latency``, ``loss_probability``, ...) still work, with a
                DeprecationWarning.

        Returns:
            ``(world_id, Spec)``.

        Raises:
            TypeError: an unknown name (the message lists the valid ones).
            WorldError: INVALID_ARGUMENT naming the field for a bad value.
        """
        config = canonical_config(config, "create_world")
        if (scenario is None) == (layout_json is None):
            raise WorldError(grpc.StatusCode.INVALID_ARGUMENT,
                             "scenario or layout_json: give exactly one")
        request = self._pb.CreateWorldRequest(
            config=self._pb.WorldConfig(**world_config_fields(config)))
        if scenario is not None:
            request.scenario = scenario
        else:
            request.layout_json = _layout_text(layout_json)
        reply = self._call("CreateWorld", request)
        self._check_served(config, reply)
        return reply.world_id, Spec(reply.spec)

    def _check_served(self, config, reply):
        """A world whose server did not read its expert or predictor (one
        older than those settings) is destroyed and refused, naming the
        setting: its observations or labels would not be what was asked."""
        asked = {
            "expert": todays_policy_name(config.get("expert") or ""),
            "predictor": "" if config.get("predictor") in (None, "", "hold")
                         else config["predictor"],
        }
        for name, want in asked.items():
            if not want or getattr(reply, name) == want:
                continue
            try:
                self.destroy_world(reply.world_id)
            except WorldError:
                pass
            raise WorldError(
                grpc.StatusCode.FAILED_PRECONDITION,
                "%s: the server at %s does not serve %r (it answered %r: an "
                "auvhunt-world older than the %s setting)"
                % (name, self.address, want, getattr(reply, name), name),
                rpc="CreateWorld")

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
                   backend="", time_s=0.0):
        """Casts the forward-looking sonar from a pose, without an episode.

        Args:
            pose: ``(x, y, z[, heading])`` or a dict with those keys (m,
                rad from +x towards +y).
            scenario / layout_json / world_id: exactly one, the geometry.
            backend: "" | "auto" | "exact" | "octree" | "bullet".
            time_s: where moving obstacles are (s since an episode began).

        Returns:
            A dict with ``bearing`` (rad, relative, CCW-positive),
            ``distance`` (m) and ``hit`` arrays, one entry per zone, and
            ``nearest`` (m).
        """
        request = self._pb.CastSonarRequest(
            geometry=self._geometry(scenario, layout_json, world_id),
            pose=_pose(pose, "pose"), backend=backend, time_s=time_s)
        reply = self._call("CastSonar", request)
        return {
            "bearing": np.array([z.bearing for z in reply.zones]),
            "distance": np.array([z.distance for z in reply.zones]),
            "hit": np.array([z.hit for z in reply.zones], dtype=bool),
            "nearest": reply.nearest,
        }

    def check_motion(self, from_pose, to_pose, scenario=None,
                     layout_json=None, world_id=None, from_time_s=0.0,
                     to_time_s=0.0):
        """Checks a straight motion of a hunter's capsule for contact.

        ``from_time_s`` and ``to_time_s`` are the two poses' times (s since
        an episode began): moving obstacles move in between.

        Returns a dict with ``collides``, ``first_contact`` (fraction of the
        motion at first contact, 1 = none), ``clearance_from`` and
        ``clearance_to`` (m).
        """
        request = self._pb.CheckMotionRequest(
            geometry=self._geometry(scenario, layout_json, world_id),
            to=_pose(to_pose, "to"), from_time_s=from_time_s,
            to_time_s=to_time_s)
        # "from" is a Python keyword: set the field through CopyFrom.
        getattr(request, "from").CopyFrom(_pose(from_pose, "from"))
        reply = self._call("CheckMotion", request)
        return {"collides": reply.collides,
                "first_contact": reply.first_contact,
                "clearance_from": reply.clearance_from,
                "clearance_to": reply.clearance_to}

