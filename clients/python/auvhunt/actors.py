"""Exported actors evaluated with numpy: :func:`load_actor`.

The learner exports a team's actors as ``actors.json`` (what they are and
the episodes they were trained in) and ``actors.bin`` (float32 weights), as
learner/exported_actor.h describes: three layers, ``D → hidden → hidden →
outputs``, ReLU between them, stored per layer as weight ``[E][in][out]``
then bias ``[E][out]`` (little-endian), where E is 1 for a team sharing one
network and H for one network per hunter. An input standardisation is
folded into the first layer. The deterministic action is ``tanh`` of the
first three outputs (a SAC or MAPPO actor's means; a MADDPG actor's action
before tanh) — what ``auvhunt run --policy learned`` computes.

Two kinds of actors need more than the observation, from C++ parts this
package does not have, and are refused by name: residual actors (they add
to the scripted hunters' actions) and actors trained behind a predictor
other than ``hold`` (they see its predicted observations).
"""

import json
import os

import numpy as np

__all__ = ["ACTOR_FORMATS", "ActorError", "ExportedActor", "actor_folder",
           "load_actor"]

#: The formats of actors.json this loader reads.
ACTOR_FORMATS = ("auvhunt.actors.v1", "auvhunt.actors.v2", "auvhunt.actors.v3")


class ActorError(ValueError):
    """Exported actors that cannot be loaded or cannot drive a world; the
    message names the file or field."""


def actor_folder(path):
    """The folder holding the actors of ``path``, as the CLI's
    ``--checkpoint`` finds it: ``path`` itself when it holds
    ``state.json``; else the checkpoint its ``latest`` file names
    (``path/checkpoints/NAME``); else ``path`` itself when it holds
    ``actors.json`` (an exported policy).

    Raises:
        ActorError: none of these.
    """
    if os.path.isfile(os.path.join(path, "state.json")):
        return path
    latest = os.path.join(path, "latest")
    if os.path.isfile(latest):
        with open(latest, encoding="utf-8") as f:
            name = f.readline().strip()
        folder = os.path.join(path, "checkpoints", name)
        if not name or not os.path.isfile(os.path.join(folder, "actors.json")):
            raise ActorError("%s: names the checkpoint %r, which holds no "
                             "actors.json" % (latest, name))
        return folder
    if os.path.isfile(os.path.join(path, "actors.json")):
        return path
    raise ActorError("%s: no exported actors here (no actors.json, no "
                     "'latest' checkpoint)" % path)


def _world_config(description):
    """The settings (CLI names) of the episodes the actors were trained in,
    from actors.json."""
    spec = description.get("env_spec")
    if spec is None:  # auvhunt.actors.v1: fields over today's defaults.
        return {
            "delay": int(description["latency"]),
            "update_period": int(description["update_period"]),
            "loss": float(description.get("loss_probability", 0.0)),
            "extra_latency": int(description.get("extra_latency_max", 0)),
            "reward": description["reward"],
            "relative_bearing": bool(description["relative_bearing"]),
        }
    episode = spec["episode"]
    delay = episode["delay"]
    return {
        "delay": int(delay["latency"]),
        "update_period": int(delay["update_period"]),
        "delay_warmup": delay.get("warmup", "true"),
        "loss": float(delay.get("loss_probability", 0.0)),
        "extra_latency": int(delay.get("extra_latency_max", 0)),
        "reward": episode["reward"],
        "team_potential": bool(episode.get("team_potential", False)),
        "relative_bearing": bool(episode.get("relative_bearing", False)),
        "evader_velocity": bool(episode.get("evader_velocity", False)),
        "ring_progress": bool(episode.get("ring_progress", False)),
        "ring_gaps": bool(episode.get("ring_gaps", False)),
    }


class ExportedActor:
    """A team's exported actors, evaluated with numpy (float32).

    Made by :func:`load_actor`. Call :meth:`act` (or the object itself)
    with observations ``[..., H, D]`` for the deterministic actions
    ``[..., H, 3]`` in [-1, 1].

    Attributes:
        folder: the folder read.
        format: ``"auvhunt.actors.v1"``, ``"auvhunt.actors.v2"`` or
            ``"auvhunt.actors.v3"``.
        algorithm, scenario: what trained them, and where.
        num_hunters (H), obs_dim (D), hidden, outputs (6 or 3): sizes.
        members: 1 (one network shared by the team) or H (one per hunter).
        observation_names: the D names of the observation they read.
        predictor: the observation's predictor slot in training
            (``"hold"``).
        world_config: the settings (the CLI's names, as ``VectorEnv`` and
            ``create_world`` take them) of the episodes they were trained
            in: delay, channel, reward, observation variant. Give them to a
            world the actors drive, as ``auvhunt run --policy learned``
            adopts them.
        description: actors.json as a dict.
    """

    def __init__(self, folder, description, layers):
        self.folder = folder
        self.description = description
        self.format = description.get("format", ACTOR_FORMATS[0])
        self.algorithm = description["algorithm"]
        self.scenario = description["scenario"]
        self.num_hunters = int(description["num_hunters"])
        self.obs_dim = int(description["obs_dim"])
        self.hidden = int(description["hidden"])
        self.members = int(description["members"])
        self.outputs = int(description.get("outputs", 6))
        if "observation" in description:  # v1 and v2
            self.observation_names = list(description["observation"])
        else:  # v3: the environment's spec names them
            self.observation_names = [
                f["name"] for f in description["env_spec"]["observation"]]
        self.predictor = description.get("predictor", "hold")
        self.world_config = _world_config(description)
        self._layers = layers  # [(weight [E, in, out], bias [E, out])] * 3

    def act(self, observation):
        """The deterministic actions for ``observation``.

        Args:
            observation: ``[..., H, D]`` numbers (e.g. a ``VectorEnv``'s
                ``[N, H, D]``, or one env's ``[H, D]``).

        Returns:
            ``[..., H, 3]`` float32 actions in [-1, 1].

        Raises:
            ActorError: the last two dimensions are not ``(H, D)``.
        """
        x = np.asarray(observation, dtype=np.float32)
        if x.shape[-2:] != (self.num_hunters, self.obs_dim):
            raise ActorError("observation: shape %s, the actors take [..., %d, "
                             "%d]" % (x.shape, self.num_hunters, self.obs_dim))
        batch = x.shape[:-2]
        # [H, B, D]: hunter i's rows go through member i (or the shared 0).
        y = np.moveaxis(x.reshape((-1, self.num_hunters, self.obs_dim)), 1, 0)
        for layer, (weight, bias) in enumerate(self._layers):
            if self.members == 1:
                y = np.matmul(y, weight[0]) + bias[0]
            else:
                y = np.matmul(y, weight) + bias[:, None, :]
            if layer < 2:
                y = np.maximum(y, np.float32(0.0))
        actions = np.tanh(y[..., :3]).astype(np.float32)
        return np.moveaxis(actions, 0, 1).reshape(batch + (self.num_hunters, 3))

    __call__ = act

    def check_compatible(self, spec):
        """Checks that a world's :class:`~auvhunt.client.Spec` is what the
        actors were trained on (hunters, observation size and names), as
        the CLI checks a checkpoint.

        Raises:
            ActorError: naming the first mismatch.
        """
        if spec.num_hunters != self.num_hunters:
            raise ActorError("num_hunters: the actors have %d, this world %d"
                             % (self.num_hunters, spec.num_hunters))
        if spec.observation_dim != self.obs_dim:
            raise ActorError("observation size: the actors have %d, this "
                             "world %d" % (self.obs_dim, spec.observation_dim))
        for k, (mine, theirs) in enumerate(zip(self.observation_names,
                                               spec.observation_names)):
            if mine != theirs:
                raise ActorError('observation[%d]: the actors have "%s", this '
                                 'world "%s"' % (k, mine, theirs))

    def __repr__(self):
        return ("ExportedActor(%r, algorithm=%r, num_hunters=%d, obs_dim=%d, "
                "hidden=%d, members=%d)"
                % (self.folder, self.algorithm, self.num_hunters, self.obs_dim,
                   self.hidden, self.members))


def _read_description(path):
    """actors.json as a dict, checked; ActorError naming the file and
    field otherwise."""
    try:
        with open(path, encoding="utf-8") as f:
            description = json.load(f)
    except OSError as error:
        raise ActorError("%s: %s" % (path, error.strerror or error)) from None
    except ValueError as error:
        raise ActorError("%s: not JSON (%s)" % (path, error)) from None
    fmt = description.get("format", ACTOR_FORMATS[0])
    if fmt not in ACTOR_FORMATS:
        raise ActorError('%s: format: unknown "%s" (%s)'
                         % (path, fmt, ", ".join(ACTOR_FORMATS)))
    for key in ("algorithm", "scenario", "num_hunters", "obs_dim", "hidden",
                "members", "observation"):
        if key not in description:
            raise ActorError("%s: %s: missing" % (path, key))
    if "residual" in description:
        residual = description["residual"]
        raise ActorError(
            "%s: residual: the actors add to the actions of the scripted "
            "hunters %r (scale %s), which run in the C++ clients only; "
            "load_actor takes plain actors" % (
                path, residual.get("base"), residual.get("scale")))
    predictor = description.get("predictor", "hold")
    if predictor != "hold":
        raise ActorError(
            "%s: predictor: the actors were trained on observations through "
            "the %r predictor slot, which load_actor does not compute (it "
            "takes actors of the 'hold' slot: the observation as the world "
            "gives it)" % (path, predictor))
    h, d = int(description["num_hunters"]), int(description["obs_dim"])
    hidden, members = int(description["hidden"]), int(description["members"])
    outputs = int(description.get("outputs", 6))
    if (h < 1 or d < 1 or hidden < 1 or members not in (1, h)
            or outputs not in (3, 6)
            or len(description["observation"]) != d):
        raise ActorError("%s: inconsistent sizes (num_hunters %d, obs_dim %d, "
                         "hidden %d, members %d, outputs %d, %d observation "
                         "names)" % (path, h, d, hidden, members, outputs,
                                     len(description["observation"])))
    return description


def _read_layers(path, description):
    """The three layers of actors.bin as float32 arrays."""
    d, hidden = int(description["obs_dim"]), int(description["hidden"])
    members = int(description["members"])
    outputs = int(description.get("outputs", 6))
    dims = (d, hidden, hidden, outputs)
    sizes = [members * dims[l] * dims[l + 1] + members * dims[l + 1]
             for l in range(3)]
    try:
        data = np.fromfile(path, dtype="<f4")
    except OSError as error:
        raise ActorError("%s: %s" % (path, error.strerror or error)) from None
    if data.size < sum(sizes):
        raise ActorError("%s: truncated (%d numbers, the sizes of actors.json "
                         "need %d)" % (path, data.size, sum(sizes)))
    layers, offset = [], 0
    for l in range(3):
        n_in, n_out = dims[l], dims[l + 1]
        weight = data[offset:offset + members * n_in * n_out]
        offset += weight.size
        bias = data[offset:offset + members * n_out]
        offset += bias.size
        layers.append((weight.reshape(members, n_in, n_out).astype(np.float32),
                       bias.reshape(members, n_out).astype(np.float32)))
    return layers


def load_actor(path):
    """Loads exported actors for numpy.

    Args:
        path: a folder holding ``actors.json`` and ``actors.bin`` (as
            ``LearnerClient.export_policy`` writes them), a checkpoint
            folder, or a run folder (its ``latest`` checkpoint; see
            :func:`actor_folder`).

    Returns:
        An :class:`ExportedActor`.

    Raises:
        ActorError: no actors there, an unknown format, inconsistent sizes,
            a truncated actors.bin, or actors this loader cannot evaluate
            (residual ones, or ones trained behind a predictor other than
            ``hold``), naming the file and field.
    """
    folder = actor_folder(path)
    description = _read_description(os.path.join(folder, "actors.json"))
    layers = _read_layers(os.path.join(folder, "actors.bin"), description)
    return ExportedActor(folder, description, layers)
