"""``VectorEnv``: a Gymnasium vector environment over one world hosted by an
``auvhunt-world`` server (a batch of ``num_envs`` episodes of H hunters
each, stepped together), following the vector API of Gymnasium 0.29."""

import numpy as np

from .client import DEFAULT_ADDRESS, WorldClient, WorldError, _layout_text
from .config import canonical_config
from .spaces import batch_box, box

__all__ = ["GYMNASIUM_API", "TRAINING_SEED", "VectorEnv"]

#: The Gymnasium vector API this env follows.
GYMNASIUM_API = "0.29"

# The default base seed of a VectorEnv: episodes TRAINING_SEED + e, a range
# of their own (the CLI's training runs use 10^9 (seed + 1) + e).
TRAINING_SEED = 100_000_000_000


def _with_masks(info, num_envs, present=None):
    """Adds Gymnasium's mask ``_key`` ([N] bool) beside every per-env key
    of ``info`` (True everywhere, or ``present`` for the keys in it)."""
    present = present or {}
    for key in list(info):
        if key.startswith("_") or key == "ended":
            continue
        mask = present.get(key)
        info["_" + key] = (np.ones(num_envs, dtype=bool) if mask is None
                           else mask.copy())
    return info


class VectorEnv:
    """A Gymnasium 0.29 vector environment over one hosted world.

    Each of the N sub-environments is one episode of H hunters, so
    observations are ``[N, H, D]``, actions ``[N, H, 3]`` and rewards
    ``[N, H]`` (one per hunter; Gymnasium's single-agent envs have ``[N]``).

    Args:
        address: ``host:port`` of the server (ignored if ``client`` given).
        scenario: a shipped scenario name (default ``"training"`` when no
            ``layout_json`` is given), or
        layout_json: a layout as JSON text or a dict.
        envs: episodes stepped together (N).
        seed: base seed; episode e uses seed ``seed + e``. The default,
            ``TRAINING_SEED``, is far from the seeds the frozen evaluation
            (1 000 000 + e) and the demonstrations (2 000 000 + e) use, so
            training here never runs on an evaluation episode.
        want_global_state: add ``global_state`` (and
            ``final_global_state``) to the infos.
        auto_reset: same-step auto-reset (default). With False, ended envs
            stay ended until :meth:`reset_envs`.
        timeout: deadline of each call in seconds.
        client: an existing :class:`WorldClient` to use (not closed by
            :meth:`close`).
        **config: further settings by the CLI's names
            (:data:`auvhunt.CONFIG_FIELDS`: delay, update_period,
            delay_warmup, loss, extra_latency, reward, jitter,
            relative_bearing, evader_velocity, max_steps, ...; see
            :meth:`WorldClient.create_world`). Start jitter is on unless
            ``jitter=False`` is given: without it every episode of a layout
            starts alike. Old names (``num_envs``, ``latency``, ...) work
            with a DeprecationWarning.

    The Gymnasium 0.29 contract (``gymnasium.vector.VectorEnv``):

    * :attr:`num_envs`, :attr:`single_observation_space` (a Box ``[H, D]``
      of the spec's bounds), :attr:`observation_space` (``[N, H, D]``),
      :attr:`single_action_space` (``[H, 3]`` in [-1, 1]) and
      :attr:`action_space` (``[N, H, 3]``): ``gymnasium.spaces.Box`` when
      Gymnasium is importable, else :class:`auvhunt.spaces.Box`.
    * ``reset(seed=None, options=None)`` → ``(obs, infos)``;
      ``step(actions)`` → ``(obs, rewards, terminations, truncations,
      infos)``, numpy arrays; infos is a dict of per-env arrays, each key
      ``k`` with its mask ``_k`` ([N] bool: which envs have it).
    * Same-step autoreset: when env k's episode ends in a step, ``obs[k]``
      is already the next episode's first observation, and the ended
      episode's last observation and info are ``infos["final_observation"][k]``
      and ``infos["final_info"][k]`` (object arrays of N entries, None
      where no episode ended), with the masks ``_final_observation`` and
      ``_final_info``. The reward, termination and truncation are the ended
      episode's.
    * ``terminated`` is every outcome but ``timeout``; ``truncated`` is
      ``timeout``.

    Seeds (docs/simulation.md#batches-auto-reset-and-seeds):

    * ``reset(seed=s)`` restarts the numbering: env k runs episode k with
      seed ``s + k`` (the world is re-created with base seed ``s`` if ``s``
      differs from the current one), so it is reproducible.
    * ``reset()`` (no seed) does the same on the first call; later calls
      start every env on the next unused episode numbers, so fresh episodes
      follow (seed ``seed + e`` still holds for every episode e).

    Attributes:
        spec: the world's :class:`~auvhunt.client.Spec` (not Gymnasium's
            registration ``EnvSpec``).
        num_envs, num_hunters, observation_dim: ints.
        seed: the current base seed.
        expert: the expert served with the world (setting ``expert``;
            its actions are ``infos["expert_action"]``), or None.
        predictor: the predictor slot served with the world (setting
            ``predictor``), ``"hold"`` when none.
        world_id: the hosted world's id.
        episode: [N] int64 numbers of the running episodes (after a reset).
        closed: True after :meth:`close`.
    """

    metadata = {"render_modes": [], "autoreset_mode": "same-step"}
    render_mode = None
    is_vector_env = True

    def __init__(self, address=DEFAULT_ADDRESS, scenario=None,
                 layout_json=None, envs=None, seed=None,
                 want_global_state=False, auto_reset=True, timeout=30.0,
                 client=None, **config):
        config = canonical_config(config, "VectorEnv")
        if envs is not None:
            if "envs" in config:
                raise TypeError("VectorEnv: envs given twice")
            config["envs"] = envs
        config["envs"] = int(config.get("envs", 1))
        config.setdefault("jitter", True)
        seed = TRAINING_SEED if seed is None else seed
        if scenario is None and layout_json is None:
            scenario = "training"
        self._owns_client = client is None
        self.client = client or WorldClient(address, timeout=timeout)
        self._source = {"scenario": scenario,
                        "layout_json": _layout_text(layout_json)}
        self._config = config
        self.want_global_state = bool(want_global_state)
        self.auto_reset = bool(auto_reset)
        self.world_id = None
        self.episode = None
        self.closed = False
        self._was_reset = False
        try:
            self._create(int(seed))
        except BaseException:
            if self._owns_client:
                self.client.close()
            raise
        spec = self.spec
        self.single_observation_space = box(
            np.broadcast_to(spec.observation_low, (spec.num_hunters,
                                                   spec.observation_dim)),
            np.broadcast_to(spec.observation_high, (spec.num_hunters,
                                                    spec.observation_dim)))
        self.single_action_space = box(
            np.broadcast_to(spec.action_low, (spec.num_hunters,
                                              spec.action_dim)),
            np.broadcast_to(spec.action_high, (spec.num_hunters,
                                               spec.action_dim)))
        self.observation_space = batch_box(self.single_observation_space,
                                           self.num_envs)
        self.action_space = batch_box(self.single_action_space, self.num_envs)

    def _create(self, seed):
        world_id, spec = self.client.create_world(seed=seed, **self._source,
                                                  **self._config)
        self.world_id, self.spec, self.seed = world_id, spec, seed
        self._was_reset = False
        self.episode = None

    @property
    def expert(self):
        """The expert served with the world (the ``expert`` setting: a
        scripted variant such as ``"scripted-v2"``), or None."""
        return self._config.get("expert") or None

    @property
    def predictor(self):
        """The predictor slot served with the world (the ``predictor``
        setting: ``"dead_reckoning"``, ``"kalman"``, ``"oracle"``), or
        ``"hold"``: the observations as they are."""
        return self._config.get("predictor") or "hold"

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

    @property
    def unwrapped(self):
        """This env (Gymnasium's base of a stack of wrappers)."""
        return self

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
        if result.expert_action is not None:
            info["expert_action"] = result.expert_action
        return info

    def reset(self, seed=None, options=None):
        """Starts fresh episodes in every env.

        Args:
            seed: None, or a base seed (an int): numbering restarts at 0
                and env k runs episode k with seed ``seed + k`` (the world
                is re-created if the seed changes). See the class
                docstring.
            options: accepted for Gymnasium's signature; no option changes
                a reset.

        Returns:
            ``(obs [N, H, D] float32, infos)`` with infos holding
            ``episode`` [N] int64, ``information_age`` [N, H, H-1] and,
            when requested, ``global_state`` [N, G], each with its mask.
        """
        del options
        if seed is not None and not isinstance(seed, (int, np.integer)):
            raise TypeError("VectorEnv.reset: seed must be an int (episode e "
                            "of env k uses seed + e), got %r" % (seed,))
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
        return result.observation, _with_masks(self._info(result),
                                               self.num_envs)

    def reset_envs(self, envs):
        """Restarts the chosen envs with the next episode numbers (the
        others keep running; their observations are repeated).

        Returns ``(obs, infos)`` for every env, as :meth:`reset`.
        """
        if not self._was_reset:
            raise RuntimeError("VectorEnv.reset_envs: call reset() first")
        result = self.client.reset(self.world_id, envs=list(envs),
                                   want_global_state=self.want_global_state)
        self.episode = result.episode
        return result.observation, _with_masks(self._info(result),
                                               self.num_envs)

    def _final_infos(self, result):
        """Gymnasium's ``final_observation`` and ``final_info``: object
        arrays of N entries, the ended episode's where one ended, else
        None."""
        n = self.num_envs
        final_observation = np.full(n, None, dtype=object)
        final_info = np.full(n, None, dtype=object)
        for summary in result.ended:
            k = summary["env"]
            final_observation[k] = result.final_observation[k]
            info = {
                "episode": summary["episode"],
                "outcome": summary["outcome"],
                "information_age": result.final_information_age[k],
                "reward_terms": result.reward_terms[k],
                "episode_summary": summary,
            }
            if self.want_global_state and result.final_global_state is not None:
                info["global_state"] = result.final_global_state[k]
            final_info[k] = info
        return final_observation, final_info

    def step(self, actions):
        """Steps every env once.

        Args:
            actions: [N, H, 3] numbers in [-1, 1] (an element of
                :attr:`action_space`).

        Returns:
            ``(obs, rewards, terminations, truncations, infos)``: obs
            [N, H, D] float32 (the next episode's first observation where
            one ended), rewards [N, H] float32, terminations [N] bool,
            truncations [N] bool, and infos with

            * ``final_observation`` [N] object: the ended episodes' last
              observations ([H, D] float32; None where nothing ended), and
              ``final_info`` [N] object: their last infos (``episode``,
              ``outcome``, ``information_age``, ``reward_terms``,
              ``episode_summary``, ``global_state`` when requested), with
              the masks ``_final_observation`` and ``_final_info``;
            * ``outcome`` [N] str: ``"capture"``, ``"timeout"``, ...
              (``"running"`` where nothing ended);
            * ``episode`` [N] int64: the episodes now running;
            * ``reward_terms`` [N, H, T] (names in ``spec.reward_terms``);
            * ``information_age`` [N, H, H-1] steps, and
              ``final_information_age`` the same for the ended episodes'
              last step (zeros where nothing ended);
            * ``global_state`` [N, G] and ``final_global_state`` [N, G]
              (zeros where nothing ended) when requested;
            * every key above with its mask ``_key`` [N] bool;
            * ``ended``: a list of dicts (env, episode, seed, outcome,
              steps, first_detection_step, mean_return,
              mean_reward_per_step) of the episodes ended in this step (not
              per env: no mask).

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
        final_observation, final_info = self._final_infos(result)
        info = self._info(result)
        info.update({
            "final_observation": final_observation,
            "final_info": final_info,
            "final_information_age": result.final_information_age,
            "outcome": result.outcome,
            "reward_terms": result.reward_terms,
        })
        if self.want_global_state and result.final_global_state is not None:
            info["final_global_state"] = result.final_global_state
        ended = result.has_final
        _with_masks(info, self.num_envs, present={
            key: ended for key in ("final_observation", "final_info",
                                   "final_information_age",
                                   "final_global_state")})
        info["ended"] = result.ended
        return (result.observation, result.reward, result.terminated,
                result.truncated, info)

    def render(self):
        """Nothing to render here (no render modes): returns None. The
        viewer replays recorded trajectories (:meth:`get_trajectory`)."""
        return None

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
        self.closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self):
        return "VectorEnv(world_id=%r, num_envs=%d, seed=%d)" % (
            self.world_id, self.num_envs, self.seed)
