"""``ParallelEnv``: a PettingZoo-parallel-style per-agent view of one env of
a :class:`~auvhunt.vector_env.VectorEnv`."""

import numpy as np

__all__ = ["ParallelEnv"]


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
