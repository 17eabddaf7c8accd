"""``auvhunt.ParallelEnv`` against PettingZoo's parallel API, as its
documentation and its ``parallel_api_test`` state it, on a real
auvhunt-world.

What the contract says and these tests check:

* ``possible_agents`` (every agent that may act) and ``agents`` (the agents
  acting now, a subset); ``num_agents``, ``max_num_agents``; ``metadata``
  with ``render_modes`` and ``name``; ``render_mode``; ``render()``;
  ``close()``; ``unwrapped``.
* ``observation_space(agent)`` and ``action_space(agent)`` are methods that
  return the same object on every call (so that seeding a space holds);
  observations are elements of their agent's space.
* ``reset(seed=..., options=...)`` accepts both and returns
  ``(observations, infos)``, dicts holding every agent of ``agents``.
* ``step(actions)`` takes a dict of the live agents' actions and returns
  ``(observations, rewards, terminations, truncations, infos)``, dicts
  keyed by the agents that were live in that step; an agent terminated or
  truncated leaves ``agents`` and is never revived within the episode, and
  ``agents`` is empty only when every possible agent has finished.
* ``state()`` is the global state, an element of ``state_space``.
"""

import unittest

import numpy as np

from support import WorldServerCase, auvhunt


class ParallelApiTest(WorldServerCase):
    """The parallel API over whole episodes."""

    def make_parallel(self, **kwargs):
        """A ParallelEnv over a one-env VectorEnv of the test's server."""
        return auvhunt.ParallelEnv(self.make_env(envs=1, **kwargs))

    def test_attributes(self):
        env = self.make_parallel(scenario="training")
        self.assertEqual(env.possible_agents,
                         ["hunter_%d" % i for i in range(6)])
        self.assertEqual(env.max_num_agents, 6)
        self.assertEqual(env.agents, [])
        self.assertIn("render_modes", env.metadata)
        self.assertIn("name", env.metadata)
        self.assertIsNone(env.render_mode)
        self.assertIsNone(env.render())
        self.assertIs(env.unwrapped, env)

    def test_spaces_are_methods_returning_the_same_objects(self):
        env = self.make_parallel(scenario="training", evader_velocity=True)
        spec = env.vector_env.spec
        for agent in env.possible_agents:
            observation_space = env.observation_space(agent)
            action_space = env.action_space(agent)
            self.assertIs(env.observation_space(agent), observation_space)
            self.assertIs(env.action_space(agent), action_space)
            self.assertIs(env.observation_spaces[agent], observation_space)
            self.assertIs(env.action_spaces[agent], action_space)
            self.assertEqual(observation_space.shape, (spec.observation_dim,))
            self.assertEqual(observation_space.dtype, np.float32)
            np.testing.assert_array_equal(observation_space.low,
                                          spec.observation_low)
            np.testing.assert_array_equal(observation_space.high,
                                          spec.observation_high)
            self.assertEqual(action_space.shape, (3,))
            np.testing.assert_array_equal(action_space.low, [-1, -1, -1])
            np.testing.assert_array_equal(action_space.high, [1, 1, 1])
        # Seeding one agent's space seeds that agent's samples only.
        first = env.action_space("hunter_0")
        first.seed(3)
        sample = first.sample()
        first.seed(3)
        np.testing.assert_array_equal(env.action_space("hunter_0").sample(),
                                      sample)

    def test_episodes_follow_the_api(self):
        env = self.make_parallel(scenario="training", max_steps=25)
        observations, infos = env.reset(seed=0, options={"options": 1})
        for agent in env.agents:
            self.assertTrue(env.observation_space(agent).contains(
                observations[agent]))
        for i, agent in enumerate(env.possible_agents):
            env.action_space(agent).seed(i)
        for _ in range(2):
            observations, infos = env.reset()
            self.assertIsInstance(observations, dict)
            self.assertIsInstance(infos, dict)
            self.assertTrue(set(env.agents) <= set(observations))
            self.assertTrue(set(env.agents) <= set(infos))
            self.assertEqual(env.num_agents, 6)
            live = set(env.agents)
            finished = set()
            for step in range(1000):
                actions = {agent: env.action_space(agent).sample()
                           for agent in env.agents}
                result = env.step(actions)
                self.assertEqual(len(result), 5)
                for value in result:
                    self.assertIsInstance(value, dict)
                    self.assertEqual(set(value), live)
                observations, rewards, terminations, truncations, infos = result
                for agent in env.agents:
                    self.assertNotIn(agent, finished, "revived")
                    self.assertTrue(env.observation_space(agent).contains(
                        observations[agent]))
                self.assertTrue(set(env.agents) <= set(env.possible_agents))
                for agent in live:
                    self.assertIsInstance(rewards[agent], float)
                    self.assertTrue(np.isfinite(rewards[agent]))
                done = {a for a in live if terminations[a] or truncations[a]}
                finished |= done
                live -= done
                self.assertEqual(set(env.agents), live)
                if not env.agents:
                    self.assertEqual(finished, set(env.possible_agents))
                    break
            self.assertEqual(env.agents, [])
            self.assertLessEqual(step, 24, "max_steps 25 ends every episode")
            # The final observations are still in the observation spaces.
            for agent in env.possible_agents:
                self.assertTrue(env.observation_space(agent).contains(
                    observations[agent]))

    def test_partial_actions_and_unknown_agents(self):
        env = self.make_parallel(scenario="learn-chase")
        env.reset(seed=4)
        observations = env.step({"hunter_0": np.zeros(3)})[0]
        self.assertEqual(set(observations), {"hunter_0", "hunter_1"})
        with self.assertRaises(KeyError):
            env.step({"hunter_7": np.zeros(3)})

    def test_state_is_the_global_state(self):
        env = auvhunt.ParallelEnv(self.make_env(envs=1, scenario="training",
                                                want_global_state=True))
        _, infos = env.reset(seed=8)
        state = env.state()
        self.assertEqual(state.shape, env.state_space.shape)
        self.assertTrue(env.state_space.contains(state))
        np.testing.assert_array_equal(state, infos["hunter_3"]["global_state"])
        env.step({a: np.full(3, 0.5) for a in env.agents})
        self.assertFalse(np.array_equal(env.state(), state))

    def test_close_closes_the_world(self):
        env = self.make_parallel(scenario="learn-chase")
        env.reset()
        env.close()
        self.assertTrue(env.vector_env.closed)


if __name__ == "__main__":
    unittest.main()
