"""``VectorEnv``: a Gymnasium-style vector environment over one world hosted
by an ``auvhunt-world`` server (a batch of ``num_envs`` episodes of H
hunters each, stepped together)."""

import numpy as np

from .client import (CONFIG_FIELDS, DEFAULT_ADDRESS, WorldClient, WorldError,
                     _layout_text)

__all__ = ["VectorEnv"]


# The default base seed of a VectorEnv: episodes TRAINING_SEED + e, a range
# of their own (the CLI's training runs use 10^9 (seed + 1) + e).
TRAINING_SEED = 100_000_000_000

class VectorEnv:
    """A Gymnasium-style vector environment over one hosted world.

    Args:
        address: ``host:port`` of the server (ignored if ``client`` given).
        scenario: a shipped scenario name (default ``"training"`` when no
            ``layout_json`` is given), or
        layout_json: a layout as JSON text or a dict.
        num_envs: episodes stepped together (N).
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
        **config: further ``WorldConfig`` fields (latency, update_period,
            warmup, reward, jitter, relative_bearing, max_steps,
            current_preset, current_speed, keep_trajectories). Start jitter
            is on unless ``jitter=False`` is given: without it every episode
            of a layout starts alike.

    Seeds and auto-reset (docs/simulation.md#batches-auto-reset-and-seeds):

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
                 layout_json=None, num_envs=1, seed=None,
                 want_global_state=False, auto_reset=True, timeout=30.0,
                 client=None, **config):
        unknown = sorted(set(config) - set(CONFIG_FIELDS))
        if unknown:
            raise TypeError("VectorEnv: unknown config field(s) %s; the fields are %s"
                            % (unknown, ", ".join(CONFIG_FIELDS)))
        config.setdefault("jitter", True)
        seed = TRAINING_SEED if seed is None else seed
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

