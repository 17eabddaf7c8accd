"""``auvhunt.VectorEnv`` against Gymnasium 0.29's vector API, as its
documentation states it (``gymnasium.vector.VectorEnv``), on a real
auvhunt-world.

What the contract says and these tests check:

* ``num_envs``; ``single_observation_space`` / ``single_action_space`` (one
  sub-environment's) and ``observation_space`` / ``action_space`` (the
  batch: the single space stacked ``num_envs`` times on a new first axis);
  ``is_vector_env``; ``close()``, after which ``closed`` is True.
* ``reset(seed=..., options=...)`` returns ``(observations, infos)``;
  ``step(actions)`` returns ``(observations, rewards, terminations,
  truncations, infos)`` with terminations and truncations of shape
  ``(num_envs,)`` and bool; the observations are elements of
  ``observation_space``; an element of ``action_space`` is a valid action,
  and the spaces' ``seed`` makes ``sample`` reproducible.
* infos is a dict of arrays over the sub-environments, each key ``k`` with a
  boolean mask ``_k`` of shape ``(num_envs,)`` saying which sub-environments
  have it.
* Autoreset: a sub-environment whose episode ends in a step is reset in that
  step; the step's observation is the new episode's first, and the final
  observation and info are in ``infos["final_observation"]`` and
  ``infos["final_info"]`` (arrays of ``num_envs`` entries, None where
  the sub-environment did not end) with the masks ``_final_observation`` and
  ``_final_info``; the rewards, terminations and truncations are the ended
  episode's.

Where auvhunt differs by design (VectorEnv's docstring): the rewards are per
hunter, ``(num_envs, H)``, and ``infos["ended"]`` is a list of the episodes
ended in the step (no mask).
"""

import unittest

import numpy as np

from support import WorldServerCase, auvhunt


def per_env_keys(infos):
    """The keys of ``infos`` the mask convention covers."""
    return [k for k in infos if not k.startswith("_") and k != "ended"]


class SpacesTest(WorldServerCase):
    """The four spaces, from the world's spec."""

    def test_spaces_are_batched_single_spaces_of_the_spec_bounds(self):
        env = self.make_env(envs=3, scenario="training")
        spec = env.spec
        h, d = spec.num_hunters, spec.observation_dim
        self.assertEqual(env.num_envs, 3)
        self.assertTrue(env.is_vector_env)
        single_obs = env.single_observation_space
        self.assertEqual(single_obs.shape, (h, d))
        self.assertEqual(single_obs.dtype, np.float32)
        np.testing.assert_array_equal(single_obs.low[2], spec.observation_low)
        np.testing.assert_array_equal(single_obs.high[5],
                                      spec.observation_high)
        self.assertTrue(np.all(single_obs.low < single_obs.high))
        single_action = env.single_action_space
        self.assertEqual(single_action.shape, (h, 3))
        np.testing.assert_array_equal(single_action.low, -np.ones((h, 3)))
        np.testing.assert_array_equal(single_action.high, np.ones((h, 3)))
        for batched, single in ((env.observation_space, single_obs),
                                (env.action_space, single_action)):
            self.assertEqual(batched.shape, (3,) + single.shape)
            self.assertEqual(batched.dtype, single.dtype)
            for k in range(3):
                np.testing.assert_array_equal(batched.low[k], single.low)
                np.testing.assert_array_equal(batched.high[k], single.high)

    def test_spaces_are_gymnasiums_when_it_is_importable(self):
        env = self.make_env(envs=1, scenario="learn-chase")
        try:
            from gymnasium.spaces import Box as expected
        except ImportError:
            expected = auvhunt.spaces.Box
        for space in (env.observation_space, env.single_observation_space,
                      env.action_space, env.single_action_space):
            self.assertIsInstance(space, expected)

    def test_the_observation_variant_changes_the_observation_space(self):
        plain = self.make_env(envs=1, scenario="learn-chase")
        wider = self.make_env(envs=1, scenario="learn-chase",
                              evader_velocity=True, ring_gaps=True)
        self.assertEqual(wider.single_observation_space.shape[1],
                         plain.single_observation_space.shape[1] + 5)


class ResetAndStepTest(WorldServerCase):
    """What reset and step return."""

    def assertMasked(self, infos, num_envs):
        """Every per-env key has its [N] bool mask."""
        for key in per_env_keys(infos):
            self.assertIn("_" + key, infos, key)
            mask = infos["_" + key]
            self.assertEqual((mask.shape, mask.dtype), ((num_envs,), bool),
                             key)
            self.assertEqual(len(infos[key]), num_envs, key)

    def test_reset_returns_observations_and_infos(self):
        env = self.make_env(envs=2, scenario="training")
        result = env.reset(seed=11, options=None)
        self.assertIsInstance(result, tuple)
        self.assertEqual(len(result), 2)
        obs, infos = result
        self.assertIsInstance(obs, np.ndarray)
        self.assertEqual(obs.shape, env.observation_space.shape)
        self.assertEqual(obs.dtype, env.observation_space.dtype)
        self.assertTrue(env.observation_space.contains(obs))
        self.assertIsInstance(infos, dict)
        self.assertMasked(infos, 2)
        self.assertTrue(infos["_episode"].all())

    def test_step_returns_five_batched_values(self):
        env = self.make_env(envs=3, scenario="training")
        env.reset(seed=12)
        env.action_space.seed(0)
        for _ in range(10):
            actions = env.action_space.sample()
            self.assertTrue(env.action_space.contains(actions))
            result = env.step(actions)
            self.assertIsInstance(result, tuple)
            self.assertEqual(len(result), 5)
            obs, rewards, terminations, truncations, infos = result
            self.assertTrue(env.observation_space.contains(obs))
            self.assertEqual((rewards.shape, rewards.dtype),
                             ((3, env.num_hunters), np.float32))
            self.assertTrue(np.all(np.isfinite(rewards)))
            for flags in (terminations, truncations):
                self.assertEqual((flags.shape, flags.dtype), ((3,), bool))
            self.assertMasked(infos, 3)

    def test_seeded_spaces_sample_alike(self):
        env = self.make_env(envs=2, scenario="learn-chase")
        space = env.action_space
        self.assertEqual(space.seed(42), [42])
        first = space.sample()
        space.seed(42)
        np.testing.assert_array_equal(space.sample(), first)
        self.assertFalse(np.array_equal(space.sample(), first))
        self.assertTrue(env.single_observation_space.contains(
            env.single_observation_space.sample()))

    def test_a_seed_reproduces_the_episodes(self):
        env = self.make_env(envs=2, scenario="training")
        other = self.make_env(envs=2, scenario="training")
        actions = np.full(env.action_space.shape, 0.25, dtype=np.float32)
        runs = []
        for e in (env, other, env):
            obs, _ = e.reset(seed=77)
            steps = [obs]
            for _ in range(5):
                steps.append(e.step(actions)[0])
            runs.append(steps)
        for a, b, c in zip(*runs):
            np.testing.assert_array_equal(a, b)
            np.testing.assert_array_equal(a, c)
        different, _ = env.reset(seed=78)
        self.assertFalse(np.array_equal(different, runs[0][0]))

    def test_close(self):
        env = self.make_env(envs=1, scenario="learn-chase")
        self.assertFalse(env.closed)
        env.close()
        self.assertTrue(env.closed)
        env.close()
        self.assertTrue(env.closed)
        self.assertIs(env.unwrapped, env)


class AutoresetTest(WorldServerCase):
    """Same-step autoreset with final_observation / final_info."""

    def test_timeouts_are_truncations_reset_in_the_same_step(self):
        n = 3
        env = self.make_env(envs=n, scenario="training", max_steps=4, seed=30)
        env.reset()
        zeros = np.zeros(env.action_space.shape, dtype=np.float32)
        for _ in range(3):
            _, _, terminations, truncations, infos = env.step(zeros)
            self.assertFalse(terminations.any() or truncations.any())
            self.assertFalse(infos["_final_observation"].any())
            self.assertFalse(infos["_final_info"].any())
            self.assertTrue(all(f is None for f in infos["final_observation"]))
        # Step 4: every episode times out.
        obs, rewards, terminations, truncations, infos = env.step(zeros)
        self.assertTrue(truncations.all())
        self.assertFalse(terminations.any())
        self.assertTrue(np.all(np.isfinite(rewards)))
        np.testing.assert_array_equal(infos["_final_observation"],
                                      terminations | truncations)
        np.testing.assert_array_equal(infos["_final_info"],
                                      terminations | truncations)
        self.assertEqual(infos["final_observation"].shape, (n,))
        self.assertEqual(infos["final_info"].shape, (n,))
        # The returned observations are the next episodes' first ones: those
        # of a fresh batch's envs n..2n-1 (episodes n..2n-1, the same seeds).
        fresh, _ = self.make_env(envs=2 * n, scenario="training", max_steps=4,
                                 seed=30).reset()
        np.testing.assert_array_equal(obs, fresh[n:])
        for k in range(n):
            final = infos["final_observation"][k]
            self.assertTrue(env.single_observation_space.contains(final))
            self.assertFalse(np.array_equal(final, obs[k]))
            self.assertEqual(infos["final_info"][k]["outcome"], "timeout")
            self.assertEqual(infos["final_info"][k]["episode"], k)
        np.testing.assert_array_equal(infos["episode"], np.arange(n, 2 * n))

    def test_only_the_envs_that_ended_have_final_entries(self):
        # Random hunters in the training scenario end at different steps.
        env = self.make_env(envs=4, scenario="training", seed=5)
        twin = self.make_env(envs=4, scenario="training", seed=5,
                             auto_reset=False)
        env.reset()
        twin.reset()
        env.action_space.seed(1)
        for _ in range(500):
            actions = env.action_space.sample()
            obs, _, terminations, truncations, infos = env.step(actions)
            twin_obs = twin.step(actions)[0]
            done = terminations | truncations
            if done.any():
                break
        self.assertTrue(done.any(), "no episode ended in 500 random steps")
        self.assertFalse(done.all(), "want envs that did not end too")
        np.testing.assert_array_equal(infos["_final_observation"], done)
        for k in range(4):
            if done[k]:
                # Without autoreset, the twin's observation is the final one.
                np.testing.assert_array_equal(infos["final_observation"][k],
                                              twin_obs[k])
                self.assertTrue(env.single_observation_space.contains(
                    infos["final_observation"][k]))
                self.assertNotEqual(infos["final_info"][k]["outcome"],
                                    "running")
                self.assertEqual(terminations[k],
                                 infos["final_info"][k]["outcome"] != "timeout")
            else:
                self.assertIsNone(infos["final_observation"][k])
                self.assertIsNone(infos["final_info"][k])
                np.testing.assert_array_equal(obs[k], twin_obs[k])


if __name__ == "__main__":
    unittest.main()
