"""``ParallelEnv``: a PettingZoo parallel environment over one env of a
:class:`~auvhunt.vector_env.VectorEnv`, following PettingZoo's
``ParallelEnv`` API."""

import numpy as np

from .spaces import box

__all__ = ["ParallelEnv"]


class ParallelEnv:
    """A PettingZoo parallel environment: one env of a :class:`VectorEnv`,
    its hunters as agents ``"hunter_0"`` ... ``"hunter_{H-1}"``.

    Meant for a ``VectorEnv`` with ``envs=1``; with more envs, the other
    envs are stepped with zero actions (hold the current references) and
    ``reset(seed=...)`` resets them all.

    The PettingZoo contract (``pettingzoo.ParallelEnv``):

    * :attr:`possible_agents` (every hunter) and :attr:`agents` (the
      hunters acting now: all of them during an episode, none once it
      ended); :attr:`num_agents`, :attr:`max_num_agents`.
    * ``observation_space(agent)`` (a Box ``[D]`` of the spec's bounds) and
      ``action_space(agent)`` (``[3]`` in [-1, 1]) are methods returning
      the same object on every call (``gymnasium.spaces.Box`` when
      Gymnasium is importable, else :class:`auvhunt.spaces.Box`); the dicts
      :attr:`observation_spaces` and :attr:`action_spaces` hold them too.
    * ``reset(seed=None, options=None)`` → ``(observations, infos)`` and
      ``step(actions)`` → ``(observations, rewards, terminations,
      truncations, infos)``, dicts keyed by agent. Every hunter ends
      together: the step that ends an episode returns the episode's final
      observations with the terminations/truncations, and empties
      :attr:`agents`.
    * ``render()`` (no render modes: None), ``close()``, :attr:`metadata`,
      ``state()`` (the global true state, with ``want_global_state=True``
      on the vector env) and :attr:`state_space`.

    The vector env has already started the next episode when one ends
    (same-step auto-reset), so the following :meth:`reset` (without a
    seed) just returns that episode's first observations. A :meth:`reset`
    in mid-episode restarts this env with the next episode number.

    Args:
        vector_env: the :class:`VectorEnv` to view.
        env_index: which of its envs.
    """

    metadata = {"name": "auvhunt_parallel_v1", "render_modes": []}
    render_mode = None

    def __init__(self, vector_env, env_index=0):
        if not 0 <= env_index < vector_env.num_envs:
            raise ValueError("env_index: %d is not in [0, %d)"
                             % (env_index, vector_env.num_envs))
        self.vector_env = vector_env
        self.env_index = env_index
        self.possible_agents = ["hunter_%d" % i
                                for i in range(vector_env.num_hunters)]
        self.agents = []
        spec = vector_env.spec
        self.observation_spaces = {
            agent: box(spec.observation_low, spec.observation_high)
            for agent in self.possible_agents}
        self.action_spaces = {
            agent: box(spec.action_low, spec.action_high)
            for agent in self.possible_agents}
        self.state_space = box(spec.global_state_low, spec.global_state_high)
        self._pending = None  # (obs, info) of an auto-reset next episode.
        self._state = None    # the global state of the last reset or step

    @property
    def num_agents(self):
        """Agents currently acting."""
        return len(self.agents)

    @property
    def max_num_agents(self):
        """Agents of an episode (H)."""
        return len(self.possible_agents)

    @property
    def unwrapped(self):
        """This env (PettingZoo's base of a stack of wrappers)."""
        return self

    def observation_space(self, agent):
        """The observation space of ``agent`` (the same object on every
        call)."""
        return self.observation_spaces[agent]

    def action_space(self, agent):
        """The action space of ``agent`` (the same object on every
        call)."""
        return self.action_spaces[agent]

    def _split(self, rows, info, state):
        """Per-agent observations and infos of this env from the vector
        env's rows ([H, D]) and info; keeps ``state`` for :meth:`state`."""
        k = self.env_index
        observations = {a: rows[i] for i, a in enumerate(self.possible_agents)}
        infos = {}
        for i, agent in enumerate(self.possible_agents):
            infos[agent] = {
                "episode": int(info["episode"][k]),
                "information_age": info["information_age"][k, i],
            }
            if state is not None:
                infos[agent]["global_state"] = state
        self._state = state
        return observations, infos

    def _global_state(self, info):
        """This env's global state in a vector env's info, or None."""
        if "global_state" not in info:
            return None
        return info["global_state"][self.env_index]

    def reset(self, seed=None, options=None):
        """Starts an episode; returns ``(observations, infos)`` dicts keyed
        by agent (``infos[a]["episode"]`` is the episode number).

        Args:
            seed: None, or a base seed for :meth:`VectorEnv.reset`.
            options: accepted for PettingZoo's signature; no option changes
                a reset.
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
        return self._split(obs[self.env_index], info, self._global_state(info))

    def step(self, actions):
        """Steps with ``{agent: action (3,)}`` (missing agents get zeros).

        Returns ``(observations, rewards, terminations, truncations,
        infos)`` dicts keyed by agent. At an episode's end the observations
        are its final ones and ``infos[a]`` adds ``outcome`` and
        ``episode_summary``.

        Raises:
            RuntimeError: the episode has ended (call :meth:`reset`).
            KeyError: an action for an agent not in :attr:`possible_agents`.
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
        if done:
            final = info["final_info"][k]
            observations, infos = self._split(
                info["final_observation"][k], info, final.get("global_state"))
        else:
            observations, infos = self._split(obs[k], info,
                                              self._global_state(info))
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

    def state(self):
        """The global true state of this env ([G] float32) at the last
        reset or step (the final one when the episode ended).

        Raises:
            RuntimeError: the vector env was made without
                ``want_global_state=True``, or nothing was reset yet.
        """
        if not self.vector_env.want_global_state:
            raise RuntimeError("ParallelEnv.state: make the VectorEnv with "
                               "want_global_state=True")
        if self._state is None:
            raise RuntimeError("ParallelEnv.state: call reset() first")
        return self._state

    def render(self):
        """Nothing to render here (no render modes): returns None."""
        return None

    def close(self):
        """Closes the underlying vector env."""
        self.vector_env.close()
