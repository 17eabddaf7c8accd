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

Residual actors (``"residual": {"base": ..., "scale": ...}`` in
actors.json, trained with ``--residual``) add a correction to the actions
of a scripted base (``scripted-v2``, ``scripted-v1``, ...), as
sim/residual_env.h defines it: hunter i's network reads its world
observation with the base's action appended, ``x_i = o_i ⊕
clip(b_i, -1, 1)`` (the last three observation names, ``base_du``,
``base_dw``, ``base_dpsi``), and the team acts ``clip(b_i + scale ·
tanh(net(x_i))[:3], -1, 1)``. The base is stateful (the scripted hunters
remember each episode), so it runs on the world server: a world made with
``expert=actor.residual_base`` (``actor.world_config`` has it) returns its
actions as ``infos["expert_action"]`` after every reset and step, and
``actor.act(obs, infos["expert_action"])`` gives the team's actions.

Actors trained behind a hand-written predictor slot (``dead_reckoning``,
``kalman`` or ``oracle``; ``--predictor`` in training) read observations
whose collaborator fields that predictor rewrote. The slot keeps each
episode's history, so it runs on the world server too: a world made with
``predictor=actor.predictor`` (``actor.world_config`` has it) returns the
observations the actors were trained on. Actors trained behind a learned
predictor (``ssig``, ``mlp``, whose models live in the training checkpoint)
are refused by name.
"""

import json
import os

import numpy as np

from .config import EARLIER_POLICY_NAMES, todays_policy_name

__all__ = ["ACTOR_FORMATS", "EARLIER_POLICY_NAMES", "LEARNED_PREDICTORS",
           "RESIDUAL_OBSERVATION",
           "SERVED_PREDICTORS", "ActorError", "ExportedActor", "actor_folder",
           "load_actor", "todays_policy_name"]

#: The formats of actors.json this loader reads.
ACTOR_FORMATS = ("auvhunt.actors.v1", "auvhunt.actors.v2", "auvhunt.actors.v3")

#: The observation names a residual actor's observation ends with: the
#: base's action (sim::ResidualEnv).
RESIDUAL_OBSERVATION = ("base_du", "base_dw", "base_dpsi")

#: The predictor slots a world serves (its ``predictor`` setting); "hold"
#: is the observation as the world gives it.
SERVED_PREDICTORS = ("hold", "dead_reckoning", "kalman", "oracle")

#: The learned predictors, whose models stay in training checkpoints.
LEARNED_PREDICTORS = ("ssig", "mlp")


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
    from actors.json, with the expert a residual team adds to and the
    predictor slot the observations went through."""
    config = _episode_config(description)
    if "residual" in description:
        config["expert"] = todays_policy_name(description["residual"]["base"])
    if description.get("predictor", "hold") != "hold":
        config["predictor"] = description["predictor"]
    return config


def _episode_config(description):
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
    with the world's observations ``[..., H, D]`` (and, for residual
    actors, the base's actions ``[..., H, 3]``) for the deterministic
    actions ``[..., H, 3]`` in [-1, 1].

    Attributes:
        folder: the folder read.
        format: ``"auvhunt.actors.v1"``, ``"auvhunt.actors.v2"`` or
            ``"auvhunt.actors.v3"``.
        algorithm, scenario: what trained them, and where.
        num_hunters (H), obs_dim, hidden, outputs (6 or 3): the network's
            sizes (``obs_dim`` its input: the world's observation, plus
            the base's three actions for residual actors).
        members: 1 (one network shared by the team) or H (one per hunter).
        observation_names: the ``obs_dim`` names of the observation the
            network reads (a residual actor's end with
            :data:`RESIDUAL_OBSERVATION`).
        world_observation_names, world_obs_dim: the observation the world
            gives them (the names and count the world's spec must have):
            ``observation_names`` without the base's actions.
        predictor: the observation's predictor slot in training, one of
            :data:`SERVED_PREDICTORS`: the ``predictor`` the world must
            serve (``"hold"``: none).
        residual_base: the scripted variant residual actors add to
            (``"scripted-v2"``, ``"scripted-v1"``, ...; an earlier name in
            actors.json, such as ``"scripted"``, read as today's): the
            expert the world must serve (``expert=``); None for plain
            actors.
        residual_scale: the scale of their correction, in (0, 1]; None for
            plain actors.
        is_residual: whether they are residual actors.
        world_config: the settings (the CLI's names, as ``VectorEnv`` and
            ``create_world`` take them) of the episodes they were trained
            in: delay, channel, reward, observation variant, for
            residual actors ``expert`` (their base), and for actors behind
            a predictor slot ``predictor``. Give them to a world
            the actors drive, as ``auvhunt run --policy learned`` adopts
            them.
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
        self.observation_names = _observation_names(description)
        self.predictor = description.get("predictor", "hold")
        residual = description.get("residual")
        self.residual_base = (todays_policy_name(residual["base"]) if residual
                              else None)
        self.residual_scale = float(residual["scale"]) if residual else None
        extra = len(RESIDUAL_OBSERVATION) if residual else 0
        self.world_observation_names = self.observation_names[
            :len(self.observation_names) - extra]
        self.world_obs_dim = self.obs_dim - extra
        self.world_config = _world_config(description)
        self._layers = layers  # [(weight [E, in, out], bias [E, out])] * 3

    @property
    def is_residual(self):
        """True for residual actors (they add to :attr:`residual_base`)."""
        return self.residual_base is not None

    def act(self, observation, base_action=None):
        """The deterministic actions for ``observation``.

        Plain actors: ``tanh`` of the network's first three outputs.
        Residual actors (sim::ResidualEnv's rule): with ``b =
        base_action``, ``clip(b + residual_scale · tanh(net(observation ⊕
        clip(b, -1, 1)))[:3], -1, 1)``.

        Args:
            observation: ``[..., H, D]`` numbers as the world gives them
                (e.g. a ``VectorEnv``'s ``[N, H, D]``, or one env's
                ``[H, D]``; D is :attr:`world_obs_dim`).
            base_action: residual actors only, and required for them: the
                base's actions for ``observation``, ``[..., H, 3]``: the
                ``expert_action`` (``infos["expert_action"]``) of a world
                made with ``expert=actor.residual_base``.

        Returns:
            ``[..., H, 3]`` float32 actions in [-1, 1].

        Raises:
            ActorError: the last two dimensions are not ``(H, D)``; a
                residual actor without ``base_action`` or with one of
                another shape; a plain actor given a ``base_action``.
        """
        x = np.asarray(observation, dtype=np.float32)
        d = self.world_obs_dim
        if x.ndim < 2 or x.shape[-2:] != (self.num_hunters, d):
            raise ActorError("observation: shape %s, the actors take [..., %d, "
                             "%d]" % (x.shape, self.num_hunters, d))
        if not self.is_residual:
            if base_action is not None:
                raise ActorError(
                    "base_action: these actors are not residual (they add to "
                    "no base); call act(observation)")
            return self._tanh_means(x)
        if base_action is None:
            raise ActorError(
                "base_action: the residual actors add to the actions of the "
                "scripted hunters %r; give the world's expert_action "
                "(infos['expert_action'] of a world made with expert=%r, as "
                "world_config has it)" % (self.residual_base,
                                          self.residual_base))
        base = np.asarray(base_action, dtype=np.float32)
        if base.shape != x.shape[:-1] + (3,):
            raise ActorError("base_action: shape %s, the observation's %s "
                             "needs %s" % (base.shape, x.shape,
                                           x.shape[:-1] + (3,)))
        one, scale = np.float32(1.0), np.float32(self.residual_scale)
        widened = np.concatenate([x, np.clip(base, -one, one)], axis=-1)
        residual = self._tanh_means(widened)
        return np.clip(base + scale * residual, -one, one).astype(np.float32)

    __call__ = act

    def _tanh_means(self, x):
        """``tanh`` of the network's first three outputs for float32 rows
        ``[..., H, obs_dim]``."""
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

    def check_compatible(self, world, expert=None, predictor=None):
        """Checks that a world is what the actors were trained on (hunters,
        observation size and names), as the CLI checks a checkpoint; for
        residual actors, that it serves their base as its expert; for
        actors behind a predictor slot, that it serves that slot.

        Args:
            world: a :class:`~auvhunt.client.Spec`, or a ``VectorEnv`` or
                ``ParallelEnv`` (its spec, the expert and the predictor
                slot it serves).
            expert: the expert the world serves (the ``expert`` it was made
                with) when ``world`` is a Spec, which does not say; None
                for none. A ``VectorEnv`` or ``ParallelEnv`` says itself.
            predictor: the same for the world's ``predictor`` setting (None
                or ``"hold"`` for none).

        Raises:
            ActorError: naming the first mismatch (for residual actors,
                naming their base and the world's expert; for a predictor
                slot, both slots).
        """
        world = getattr(world, "vector_env", world)  # a ParallelEnv's
        told = expert is not None or predictor is not None
        if not hasattr(world, "observation_names") and hasattr(world, "spec"):
            if expert is None:
                expert = getattr(world, "expert", None)
            if predictor is None:
                predictor = getattr(world, "predictor", None)
            told = True
            spec = world.spec
        else:
            spec = world
        if spec.num_hunters != self.num_hunters:
            raise ActorError("num_hunters: the actors have %d, this world %d"
                             % (self.num_hunters, spec.num_hunters))
        if spec.observation_dim != self.world_obs_dim:
            raise ActorError("observation size: the actors have %d, this "
                             "world %d" % (self.world_obs_dim,
                                           spec.observation_dim))
        for k, (mine, theirs) in enumerate(zip(self.world_observation_names,
                                               spec.observation_names)):
            if mine != theirs:
                raise ActorError('observation[%d]: the actors have "%s", this '
                                 'world "%s"' % (k, mine, theirs))
        unsaid = ("" if told else "; a Spec does not say what its world "
                  "serves: pass the VectorEnv, or expert= and predictor=")
        if self.is_residual and todays_policy_name(expert) != self.residual_base:
            raise ActorError(
                'expert: the residual actors add to the actions of "%s", '
                "this world's expert is %s (make the world with "
                'expert="%s", as world_config has it%s)'
                % (self.residual_base,
                   '"%s"' % expert if expert else "none", self.residual_base,
                   unsaid))
        if (predictor or "hold") != self.predictor:
            raise ActorError(
                'predictor: the actors were trained behind the "%s" slot, '
                'this world serves "%s" (make the world with predictor="%s", '
                "as world_config has it%s)"
                % (self.predictor, predictor or "hold", self.predictor,
                   unsaid))

    def __repr__(self):
        residual = ("" if not self.is_residual else
                    ", residual_base=%r, residual_scale=%g"
                    % (self.residual_base, self.residual_scale))
        return ("ExportedActor(%r, algorithm=%r, num_hunters=%d, obs_dim=%d, "
                "hidden=%d, members=%d%s)"
                % (self.folder, self.algorithm, self.num_hunters, self.obs_dim,
                   self.hidden, self.members, residual))


def _observation_names(description):
    """The names of the observation the network reads."""
    if "observation" in description:  # v1 and v2
        return list(description["observation"])
    return [f["name"] for f in description["env_spec"]["observation"]]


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
    predictor = description.get("predictor", "hold")
    if predictor in LEARNED_PREDICTORS:
        raise ActorError(
            "%s: predictor: the actors were trained on observations through "
            "the learned %r predictor, whose model stays in the training "
            "checkpoint; a world serves the slots %s (auvhunt run --policy "
            "learned --checkpoint runs these actors)"
            % (path, predictor, ", ".join(SERVED_PREDICTORS)))
    if predictor not in SERVED_PREDICTORS:
        raise ActorError("%s: predictor: unknown %r (%s, or the learned %s)"
                         % (path, predictor, ", ".join(SERVED_PREDICTORS),
                            ", ".join(LEARNED_PREDICTORS)))
    if predictor != "hold" and "residual" in description:
        raise ActorError(
            "%s: predictor: residual actors behind the %r slot add to a base "
            "that acts on the world's own observations, and a world serving "
            "the slot gives its expert the rewritten ones (auvhunt run "
            "--policy learned --checkpoint runs these actors)"
            % (path, predictor))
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
    if "residual" in description:
        _check_residual(path, description)
    return description


def _check_residual(path, description):
    """The "residual" entry of actors.json: a base, a scale in (0, 1], and
    an observation ending with the base's actions."""
    residual = description["residual"]
    base = residual.get("base") if isinstance(residual, dict) else None
    scale = residual.get("scale") if isinstance(residual, dict) else None
    if not isinstance(base, str) or not base:
        raise ActorError("%s: residual: base: a scripted variant's name is "
                         "required, got %r" % (path, base))
    if (isinstance(scale, bool) or not isinstance(scale, (int, float))
            or not 0.0 < scale <= 1.0):
        raise ActorError("%s: residual: scale: must be in (0, 1], got %r"
                         % (path, scale))
    names = tuple(_observation_names(description)[-len(RESIDUAL_OBSERVATION):])
    if (int(description["obs_dim"]) <= len(RESIDUAL_OBSERVATION)
            or names != RESIDUAL_OBSERVATION):
        raise ActorError("%s: residual: the observation must end with the "
                         "base's actions %s, it ends with %s"
                         % (path, ", ".join(RESIDUAL_OBSERVATION),
                            ", ".join(names)))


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
        An :class:`ExportedActor`. Residual ones act on the expert actions
        of a world serving their base: make it with
        ``expert=actor.residual_base`` (in ``actor.world_config``) and call
        ``actor.act(obs, infos["expert_action"])``. Ones behind a predictor
        slot act on a world serving it (``predictor=actor.predictor``, in
        ``actor.world_config`` too).

    Raises:
        ActorError: no actors there, an unknown format, inconsistent sizes,
            a truncated actors.bin, an inconsistent "residual" entry, or
            actors this loader cannot evaluate (ones trained behind a
            learned predictor, ``ssig`` or ``mlp``), naming the file and
            field.
    """
    folder = actor_folder(path)
    description = _read_description(os.path.join(folder, "actors.json"))
    layers = _read_layers(os.path.join(folder, "actors.bin"), description)
    return ExportedActor(folder, description, layers)
