"""Tests of the auvhunt package (the Python client) against a real
auvhunt-world.

Every test starts its own server on a free port (``--listen
127.0.0.1:0``), reads the port from its first stdout line and stops it with
SIGTERM. The binary is ``$AUVHUNT_WORLD_BIN`` (default
``/work/dev/build/bin/auvhunt-world``); the tests are skipped if it does not
exist. The stubs are found as ``auvhunt.stubs`` finds them
(``$AUVHUNT_PYTHON_STUBS``, or generated with protoc).

Run: ``AUVHUNT_PYTHON_STUBS=build/python /usr/bin/python3 -m unittest
discover -s clients/python -p "test_*.py"``.
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest
import warnings

import grpc
import numpy as np

import auvhunt
from service_process import run_python, start_service, stop_service
from auvhunt import ParallelEnv, VectorEnv, WorldClient, WorldError

HERE = os.path.dirname(os.path.abspath(__file__))
WORLD_BIN = os.environ.get("AUVHUNT_WORLD_BIN",
                           "/work/dev/build/bin/auvhunt-world")
STOP_TIMEOUT_S = 10.0


def start_server(*flags):
    """Starts auvhunt-world on a free port, with extra ``flags``: returns
    ``(process, address)``."""
    service = start_service(WORLD_BIN, flags)
    return service.process, service.address


def stop_server(process):
    """SIGTERM, then SIGKILL if the server has not exited in time."""
    stop_service(process, STOP_TIMEOUT_S)


def fixed_actions(shape, step):
    """Deterministic actions in [-1, 1] varying with the step."""
    n = int(np.prod(shape))
    phase = np.arange(n, dtype=np.float64) * 0.37 + step * 0.11
    return np.sin(phase).astype(np.float32).reshape(shape)


class StubsTest(unittest.TestCase):
    """The generated stubs load as the subpackage auvhunt.v1, beside (not
    instead of) this package."""

    def test_stubs_are_a_subpackage_of_the_client(self):
        world_pb2, world_pb2_grpc = auvhunt.load_stubs()
        self.assertEqual(world_pb2.__name__, "auvhunt.v1.world_pb2")
        self.assertEqual(world_pb2_grpc.__name__, "auvhunt.v1.world_pb2_grpc")
        self.assertEqual(os.path.dirname(os.path.abspath(auvhunt.__file__)),
                         os.path.join(HERE, "auvhunt"))
        folder = os.environ.get("AUVHUNT_PYTHON_STUBS")
        if folder:
            self.assertTrue(os.path.abspath(world_pb2.__file__).startswith(
                os.path.abspath(folder) + os.sep), world_pb2.__file__)
        self.assertIs(auvhunt.load_stubs()[0], world_pb2, "cached")

    def test_a_folder_without_stubs_is_refused(self):
        done = run_python("import auvhunt; auvhunt.load_stubs()",
                          AUVHUNT_PYTHON_STUBS=tempfile.gettempdir())
        self.assertNotEqual(done.returncode, 0)
        self.assertIn("ImportError", done.stderr)
        self.assertIn("holds no auvhunt/v1/world_pb2.py", done.stderr)

    @unittest.skipUnless(shutil.which("protoc") and
                         shutil.which("grpc_python_plugin"),
                         "protoc or grpc_python_plugin not installed")
    def test_generated_when_none_are_found(self):
        done = run_python(
            "import auvhunt; pb, _ = auvhunt.load_stubs(); "
            "print(pb.__name__, pb.__file__); print(auvhunt.__file__)",
            AUVHUNT_PYTHON_STUBS=None)
        self.assertEqual(done.returncode, 0, done.stderr)
        stub_line, package_line = done.stdout.splitlines()
        self.assertRegex(stub_line,
                         r"^auvhunt\.v1\.world_pb2 \S*auvhunt-stubs-")
        self.assertTrue(package_line.startswith(os.path.join(HERE, "auvhunt")),
                        package_line)


    def test_a_package_holding_its_stubs_imports_them(self):
        # An installed package's layout: auvhunt/v1/ inside the package.
        # Its stubs win over AUVHUNT_PYTHON_STUBS (here a folder without
        # any, which would be refused if it were looked at).
        root = tempfile.mkdtemp(prefix="auvhunt-packaged-")
        self.addCleanup(shutil.rmtree, root)
        shutil.copytree(os.path.join(HERE, "auvhunt"),
                        os.path.join(root, "auvhunt"),
                        ignore=shutil.ignore_patterns("__pycache__"))
        source = os.path.dirname(auvhunt.load_stubs()[0].__file__)
        shutil.copytree(source, os.path.join(root, "auvhunt", "v1"),
                        ignore=shutil.ignore_patterns("__pycache__"))
        with open(os.path.join(root, "auvhunt", "v1", "__init__.py"), "w",
                  encoding="utf-8"):
            pass
        env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1",
                   AUVHUNT_PYTHON_STUBS=tempfile.gettempdir())
        done = subprocess.run(
            [sys.executable, "-c",
             "import auvhunt, auvhunt.stubs as s\n"
             "print(auvhunt.load_stubs()[0].__file__)\n"
             "print(auvhunt.load_learner_stubs()[1].__file__)\n"
             "print(s.packaged_stubs())"],
            cwd=root, env=env, capture_output=True, text=True, timeout=60,
            check=False)
        self.assertEqual(done.returncode, 0, done.stderr)
        world, learner_grpc, packaged = done.stdout.splitlines()
        self.assertEqual(world, os.path.join(root, "auvhunt", "v1",
                                             "world_pb2.py"))
        self.assertEqual(learner_grpc, os.path.join(
            root, "auvhunt", "v1", "learner_pb2_grpc.py"))
        self.assertEqual(packaged, "True")
        # The source tree holds none: it looks them up.
        self.assertFalse(auvhunt.stubs.packaged_stubs())


class ConfigNamesTest(unittest.TestCase):
    """The settings' names are the CLI's; old names warn; unknown names
    list the valid ones (no server needed: the names are checked before
    any call)."""

    def test_every_name_is_a_cli_flag_or_a_world_config_field(self):
        world_pb2, _ = auvhunt.load_stubs()
        fields = set(world_pb2.WorldConfig.DESCRIPTOR.fields_by_name)
        mapped = auvhunt.config.world_config_fields(
            {name: 1 for name in auvhunt.CONFIG_FIELDS})
        self.assertEqual(set(mapped), fields,
                         "every WorldConfig field has exactly one name")
        for old, new in auvhunt.CONFIG_ALIASES.items():
            self.assertIn(old, fields)
            self.assertIn(new, auvhunt.CONFIG_FIELDS)
        for name, flag in (("envs", "num_envs"), ("delay", "latency"),
                           ("loss", "loss_probability"),
                           ("extra_latency", "extra_latency_max"),
                           ("delay_warmup", "warmup")):
            self.assertEqual(auvhunt.config.world_config_fields({name: 1}),
                             {flag: 1})

    def test_old_names_warn_and_map(self):
        for old, new in auvhunt.CONFIG_ALIASES.items():
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                out = auvhunt.config.canonical_config({old: 3}, "create_world")
            self.assertEqual(out, {new: 3})
            self.assertEqual(len(caught), 1)
            self.assertIs(caught[0].category, DeprecationWarning)
            self.assertIn("%r is deprecated; it is %r" % (old, new),
                          str(caught[0].message))
            self.assertIn("--" + new.replace("_", "-"), str(caught[0].message))
        with self.assertRaises(TypeError) as raised:
            auvhunt.config.canonical_config({"latency": 1, "delay": 2},
                                            "VectorEnv")
        self.assertIn("'latency' and 'delay' are the same setting",
                      str(raised.exception))

    def test_an_unknown_name_lists_the_valid_ones(self):
        with self.assertRaises(TypeError) as raised:
            auvhunt.config.canonical_config({"los": 0.1, "colour": 1},
                                            "create_world")
        message = str(raised.exception)
        self.assertIn("create_world: unknown config name(s) 'colour', "
                      "'los' (did you mean 'loss'?)", message)
        self.assertIn("the names are " + ", ".join(auvhunt.CONFIG_FIELDS),
                      message)


class ServedSettingsTest(unittest.TestCase):
    """A server that did not read the expert or predictor asked for (one
    older than the setting answers "") is refused, and its world destroyed."""

    class FakeClient:  # what WorldClient._check_served uses of the client
        address = "127.0.0.1:9"

        def __init__(self):
            self.destroyed = []

        def destroy_world(self, world_id):
            self.destroyed.append(world_id)

    class Reply:
        world_id, expert, predictor = "w1", "", ""

    def check(self, config, **answered):
        fake, reply = self.FakeClient(), self.Reply()
        for name, value in answered.items():
            setattr(reply, name, value)
        WorldClient._check_served(fake, config, reply)
        return fake

    def test_what_was_asked_must_be_served(self):
        self.check({})
        self.check({"predictor": "hold"})
        self.check({"predictor": "kalman"}, predictor="kalman")
        # The earlier name of an expert is served by today's.
        self.check({"expert": "scripted"}, expert="scripted-v1")
        for config in ({"predictor": "kalman"}, {"expert": "scripted-v2"}):
            fake = self.FakeClient()
            with self.assertRaises(WorldError) as raised:
                WorldClient._check_served(fake, config, self.Reply())
            name = next(iter(config))
            self.assertEqual(raised.exception.code_name, "FAILED_PRECONDITION")
            self.assertIn("%s: the server at 127.0.0.1:9 does not serve %r"
                          % (name, config[name]), str(raised.exception))
            self.assertEqual(fake.destroyed, ["w1"])


@unittest.skipUnless(os.path.isfile(WORLD_BIN),
                     "auvhunt-world not built at %s" % WORLD_BIN)
class WorldServerTestCase(unittest.TestCase):
    """Starts a server per test; closes what the test opened."""

    def setUp(self):
        self.server, self.address = start_server()
        self.client = WorldClient(self.address, timeout=30.0)
        self._envs = []

    def tearDown(self):
        for env in self._envs:
            env.close()
        self.client.close()
        stop_server(self.server)

    def make_env(self, **kwargs):
        """A VectorEnv on the test's server, closed in tearDown."""
        env = VectorEnv(self.address, **kwargs)
        self._envs.append(env)
        return env


class WorldClientTest(WorldServerTestCase):
    """The WorldClient wrapper."""

    def test_list_scenarios(self):
        scenarios = {s["name"]: s for s in self.client.list_scenarios()}
        for name in ("training", "test-a", "test-b", "test-a-current"):
            self.assertIn(name, scenarios)
        self.assertEqual(scenarios["training"]["num_hunters"], 6)
        layout = json.loads(scenarios["training"]["layout_json"])
        self.assertIn("hunters", layout)

    def test_validate_layout(self):
        scenarios = {s["name"]: s for s in self.client.list_scenarios()}
        layout = json.loads(scenarios["training"]["layout_json"])
        good = self.client.validate_layout(layout)
        self.assertTrue(good["valid"], good["error"])
        self.assertTrue(good["normalized_json"])
        layout["obstacles"][3]["rect"][2] = -5
        bad = self.client.validate_layout(json.dumps(layout))
        self.assertFalse(bad["valid"])
        self.assertIn("obstacles[3].rect[2]", bad["error"])

    def test_create_world_spec(self):
        world_id, spec = self.client.create_world("training", envs=3,
                                                  seed=5)
        self.assertEqual((spec.num_envs, spec.num_hunters,
                          spec.observation_dim, spec.action_dim),
                         (3, 6, 40, 3))
        self.assertEqual(spec.global_state_dim, 6 * 7 + 6 + 1)
        self.assertEqual(spec.observation_low.shape, (40,))
        again = self.client.get_spec(world_id)
        self.assertEqual(again.observation_names, spec.observation_names)
        self.client.destroy_world(world_id)

    def test_spec_carries_the_episode_configuration(self):
        world_id, spec = self.client.create_world(
            "learn-chase", delay=4, reward="progress", relative_bearing=True,
            loss=0.25)
        self.assertEqual(spec.env_spec["format"], "auvhunt.env_spec.v1")
        self.assertEqual(spec.episode["delay"]["latency"], 4)
        self.assertEqual(spec.episode["delay"]["loss_probability"], 0.25)
        self.assertEqual(spec.episode["reward"], "progress")
        self.assertTrue(spec.episode["relative_bearing"])
        self.assertEqual(spec.episode["max_steps"], 150)  # the layout's, resolved
        self.assertEqual(spec.env_spec["volume"]["max"], [200.0, 200.0, 200.0])
        names = [f["name"] for f in spec.env_spec["observation"]]
        self.assertEqual(names, spec.observation_names)
        self.assertEqual(self.client.get_spec(world_id).env_spec, spec.env_spec)
        self.client.destroy_world(world_id)

    def test_the_cli_names_reach_the_world(self):
        world_id, spec = self.client.create_world(
            "training", envs=2, delay=3, update_period=2, delay_warmup="hold",
            loss=0.1, extra_latency=1, reward="team", team_potential=True,
            evader_velocity=True, ring_progress=True, ring_gaps=True)
        self.assertEqual(spec.num_envs, 2)
        self.assertEqual(spec.episode["delay"], {
            "latency": 3, "update_period": 2, "warmup": "hold",
            "loss_probability": 0.1, "extra_latency_max": 1})
        self.assertEqual(spec.episode["reward"], "team")
        self.assertTrue(spec.episode["team_potential"])
        self.assertEqual(spec.observation_dim, 40 + 2 + 1 + 3)
        self.client.destroy_world(world_id)

    def test_old_names_still_work_with_a_warning(self):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            world_id, spec = self.client.create_world(
                "training", num_envs=2, latency=5, loss_probability=0.2)
            env = self.make_env(scenario="learn-chase", num_envs=3,
                                extra_latency_max=2)
        self.assertEqual((spec.num_envs, spec.episode["delay"]["latency"],
                          spec.episode["delay"]["loss_probability"]),
                         (2, 5, 0.2))
        self.assertEqual((env.num_envs,
                          env.spec.episode["delay"]["extra_latency_max"]),
                         (3, 2))
        messages = [str(w.message) for w in caught
                    if w.category is DeprecationWarning]
        self.assertEqual(len(messages), 5, messages)
        self.assertIn("create_world: 'latency' is deprecated; it is 'delay' "
                      "(the CLI's --delay)", messages)
        self.assertIn("VectorEnv: 'num_envs' is deprecated; it is 'envs' "
                      "(the CLI's --envs)", messages)
        # The warnings point at the caller's line, not the package's.
        self.assertTrue(all(w.filename == __file__ for w in caught
                            if w.category is DeprecationWarning))
        self.client.destroy_world(world_id)

    def test_a_generated_set_of_layouts(self):
        # The server makes the set from its name; episode e runs on layout
        # (e + layout_offset) mod COUNT, and its trajectory names that layout.
        world_id, spec = self.client.create_world(
            "gen:5000000:3", envs=1, max_steps=2, layout_offset=1,
            keep_trajectories=1)
        self.assertEqual(spec.num_hunters, 6)
        self.assertTrue(json.loads(spec.layout_json)["name"]
                        .startswith("gen-5000000-reach-"))
        self.client.reset(world_id)
        for _ in range(2):
            self.client.step(world_id, np.zeros((1, 6, 3)))
        summary, trajectory = self.client.get_trajectory(world_id)
        self.assertEqual(summary["episode"], 0)
        self.assertTrue(trajectory["layout"]["name"]
                        .startswith("gen-5000001-reach-"))
        self.client.destroy_world(world_id)
        with self.assertRaises(WorldError) as caught:
            self.client.create_world("gen:5000000:0")
        self.assertEqual(caught.exception.code,
                         grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("COUNT must be in [1, 10000]", caught.exception.message)

    def test_unknown_world_is_not_found(self):
        for call in (lambda: self.client.get_spec("no-such-world"),
                     lambda: self.client.step("no-such-world",
                                              np.zeros((1, 6, 3))),
                     lambda: self.client.destroy_world("no-such-world")):
            with self.assertRaises(WorldError) as caught:
                call()
            self.assertEqual(caught.exception.code, grpc.StatusCode.NOT_FOUND)
            self.assertIn("NOT_FOUND", str(caught.exception))
            self.assertIn("no-such-world", str(caught.exception))

    def test_bad_config_is_invalid_argument(self):
        with self.assertRaises(WorldError) as caught:
            self.client.create_world("training", delay_warmup="sometimes")
        self.assertEqual(caught.exception.code,
                         grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("config.warmup", caught.exception.message)
        with self.assertRaises(TypeError):
            self.client.create_world("training", no_such_field=1)

    def test_every_backend_steps_the_same_episodes(self):
        # test-a-moving: two obstacles move; exact and bullet agree.
        results = []
        for backend in ("exact", "bullet"):
            world_id, _ = self.client.create_world(
                "test-a-moving", envs=2, seed=7, jitter=True,
                backend=backend)
            obs = self.client.reset(world_id)
            steps = [obs]
            for _ in range(20):
                steps.append(self.client.step(world_id,
                                              np.full((2, 6, 3), 0.3)))
            results.append(steps)
            self.client.destroy_world(world_id)
        for a, b in zip(*results):
            np.testing.assert_array_equal(a.observation, b.observation)
        # The geometry queries take the time too: W1 of test-a-moving has
        # moved 10 m east after 10 s.
        near = [self.client.cast_sonar((140, 200, 50, 0),
                                       scenario="test-a-moving", time_s=t)
                ["nearest"] for t in (0.0, 10.0)]
        self.assertAlmostEqual(near[1] - near[0], 10.0, delta=0.05)
        with self.assertRaises(WorldError) as caught:
            self.client.create_world("training", backend="raytracer")
        self.assertEqual(caught.exception.code,
                         grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("config.backend", caught.exception.message)

    def test_geometry_queries(self):
        sonar = self.client.cast_sonar((100, 200, 80, 0), scenario="training")
        self.assertEqual(sonar["bearing"].shape, sonar["distance"].shape)
        self.assertTrue(sonar["hit"].any())
        self.assertAlmostEqual(sonar["nearest"], sonar["distance"].min())
        motion = self.client.check_motion((50, 55, 65), (60, 55, 65),
                                          scenario="training")
        self.assertFalse(motion["collides"])
        self.assertEqual(motion["first_contact"], 1.0)

    def test_trajectory_after_an_episode(self):
        # Recording is off unless asked for.
        quiet = self.make_env(envs=1, max_steps=3)
        quiet.reset()
        for _ in range(3):
            quiet.step(np.zeros(quiet.action_shape))
        with self.assertRaises(WorldError) as caught:
            quiet.get_trajectory()
        self.assertEqual(caught.exception.code, grpc.StatusCode.NOT_FOUND)
        env = self.make_env(envs=1, max_steps=3, keep_trajectories=1)
        env.reset()
        with self.assertRaises(WorldError) as caught:
            env.get_trajectory()
        self.assertEqual(caught.exception.code, grpc.StatusCode.NOT_FOUND)
        for _ in range(3):
            env.step(np.zeros(env.action_shape))
        summary, trajectory = env.get_trajectory()
        self.assertEqual(summary["outcome"], "timeout")
        self.assertEqual(summary["steps"], 3)
        self.assertEqual(trajectory["format"], "auvhunt.trajectory.v1")


class VectorEnvTest(WorldServerTestCase):
    """The Gymnasium-style vector env."""

    def test_reset_shapes(self):
        env = self.make_env(envs=3, seed=1)
        obs, info = env.reset()
        self.assertEqual(obs.shape, (3, 6, 40))
        self.assertEqual(obs.dtype, np.float32)
        np.testing.assert_array_equal(info["episode"], [0, 1, 2])
        self.assertEqual(info["information_age"].shape, (3, 6, 5))
        self.assertNotIn("global_state", info)

    def test_step_shapes_and_dtypes(self):
        env = self.make_env(envs=2, seed=3, want_global_state=True)
        env.reset()
        obs, reward, terminated, truncated, info = env.step(
            env.sample_actions(np.random.default_rng(0)))
        self.assertEqual((obs.shape, obs.dtype), ((2, 6, 40), np.float32))
        self.assertEqual((reward.shape, reward.dtype), ((2, 6), np.float32))
        self.assertEqual((terminated.shape, terminated.dtype), ((2,), bool))
        self.assertEqual((truncated.shape, truncated.dtype), ((2,), bool))
        self.assertTrue(np.all(np.isfinite(reward)))
        self.assertTrue(np.all(np.isfinite(obs)))
        self.assertEqual(info["final_observation"].shape, (2,))
        self.assertEqual(list(info["final_observation"]), [None, None])
        self.assertEqual(list(info["final_info"]), [None, None])
        self.assertEqual(info["_final_observation"].dtype, bool)
        self.assertEqual(info["reward_terms"].shape,
                         (2, 6, len(env.spec.reward_terms)))
        self.assertEqual(info["information_age"].shape, (2, 6, 5))
        self.assertEqual(info["global_state"].shape,
                         (2, env.spec.global_state_dim))
        self.assertEqual(info["final_global_state"].shape,
                         (2, env.spec.global_state_dim))
        self.assertEqual(info["episode"].dtype, np.int64)
        self.assertEqual(list(info["outcome"]), ["running", "running"])
        self.assertEqual(info["ended"], [])

    def test_a_served_expert_labels_every_observation(self):
        env = self.make_env(envs=2, seed=3, expert="scripted-v2")
        obs, info = env.reset()
        self.assertEqual(info["expert_action"].shape, (2, 6, 3))
        self.assertEqual(info["expert_action"].dtype, np.float32)
        outcomes = []
        for _ in range(2000):
            self.assertTrue(np.all(np.abs(info["expert_action"]) <= 1.0))
            obs, _, _, _, info = env.step(info["expert_action"])
            outcomes += [e["outcome"] for e in info["ended"]]
            if len(outcomes) >= 4:
                break
        # Driven by its actions the world runs the scripted hunters, which
        # capture most training episodes.
        self.assertGreaterEqual(outcomes.count("capture"), 2, outcomes)
        plain = self.make_env(envs=1, seed=3)
        _, plain_info = plain.reset()
        self.assertNotIn("expert_action", plain_info)

    def test_the_planner_hunters_are_served_as_an_expert_too(self):
        env = self.make_env(envs=2, seed=3, expert="ompl-v2")
        obs, info = env.reset()
        self.assertEqual(info["expert_action"].shape, (2, 6, 3))
        outcomes = []
        for _ in range(2000):
            obs, _, _, _, info = env.step(info["expert_action"])
            outcomes += [e["outcome"] for e in info["ended"]]
            if len(outcomes) >= 2:
                break
        # Driven by its actions the world runs the planner hunters, which
        # capture most training episodes.
        self.assertGreaterEqual(outcomes.count("capture"), 1, outcomes)
        with self.assertRaises(auvhunt.WorldError) as refused:
            self.make_env(envs=17, seed=3, expert="ompl-v2")
        self.assertIn("config.expert", str(refused.exception))

    def test_spaces_hold_the_observations(self):
        env = self.make_env(envs=2, seed=6, scenario="test-a")
        self.assertEqual(env.observation_space.shape, (2, 6, 40))
        self.assertEqual(env.single_observation_space.shape, (6, 40))
        self.assertEqual(env.action_space.shape, env.action_shape)
        np.testing.assert_array_equal(env.single_observation_space.low[0],
                                      env.spec.observation_low)
        obs, _ = env.reset()
        self.assertTrue(env.observation_space.contains(obs))
        self.assertFalse(env.observation_space.contains(obs[:1]))
        outside = obs.copy()
        outside[1, 2, 0] = env.spec.observation_high[0] + 1.0
        self.assertFalse(env.observation_space.contains(outside))
        for _ in range(30):
            obs = env.step(env.action_space.sample())[0]
            self.assertTrue(env.observation_space.contains(obs))

    def test_same_seed_same_observations(self):
        first = self.make_env(envs=2, seed=42, jitter=True)
        second = self.make_env(envs=2, seed=42, jitter=True)
        obs_a, _ = first.reset()
        obs_b, _ = second.reset()
        np.testing.assert_array_equal(obs_a, obs_b)
        for step in range(50):
            actions = fixed_actions(first.action_shape, step)
            obs_a, reward_a = first.step(actions)[:2]
            obs_b, reward_b = second.step(actions)[:2]
        np.testing.assert_array_equal(obs_a, obs_b)
        np.testing.assert_array_equal(reward_a, reward_b)

    def test_defaults_train_on_jittered_episodes_of_their_own(self):
        env = self.make_env(envs=2)
        self.assertEqual(env.seed, auvhunt.vector_env.TRAINING_SEED)
        self.assertTrue(env.spec.episode["jitter"])
        self.assertGreater(env.seed, 2_000_000 + 10**9)  # past evaluation and demo seeds
        obs, _ = env.reset()
        self.assertFalse(np.array_equal(obs[0], obs[1]), "jittered starts differ")
        unjittered = self.make_env(envs=2, jitter=False)
        self.assertFalse(unjittered.spec.episode["jitter"])
        with self.assertRaises(TypeError) as raised:
            self.make_env(envs=1, latncy=2)
        self.assertIn("'latncy' (did you mean 'delay'?)", str(raised.exception))
        self.assertIn("the names are envs, seed, jitter, delay,",
                      str(raised.exception))

    def test_batch_equals_single_runs(self):
        # docs/simulation.md#batches-auto-reset-and-seeds: a batch of N equals N
        # single runs with seeds seed + k.
        batch = self.make_env(envs=3, seed=10, jitter=True)
        single = self.make_env(envs=1, seed=11, jitter=True)
        obs_batch, _ = batch.reset()
        obs_single, _ = single.reset()
        np.testing.assert_array_equal(obs_batch[1], obs_single[0])
        for step in range(20):
            actions = fixed_actions(batch.action_shape, step)
            obs_batch = batch.step(actions)[0]
            obs_single = single.step(actions[1:2])[0]
        np.testing.assert_array_equal(obs_batch[1], obs_single[0])

    def test_reset_with_seed(self):
        env = self.make_env(envs=2, seed=0, jitter=True)
        obs0, _ = env.reset()
        other = self.make_env(envs=2, seed=7, jitter=True)
        obs7, _ = other.reset()
        world = env.world_id
        obs, info = env.reset(seed=7)
        self.assertNotEqual(env.world_id, world)
        self.assertEqual(env.seed, 7)
        np.testing.assert_array_equal(obs, obs7)
        self.assertFalse(np.array_equal(obs, obs0))
        np.testing.assert_array_equal(info["episode"], [0, 1])
        # Without a seed: fresh episodes with the next numbers.
        _, info = env.reset()
        np.testing.assert_array_equal(info["episode"], [2, 3])
        # The same seed again: numbering restarts, same world.
        obs, info = env.reset(seed=7)
        np.testing.assert_array_equal(obs, obs7)
        np.testing.assert_array_equal(info["episode"], [0, 1])

    def test_auto_reset(self):
        n = 3
        env = self.make_env(envs=n, seed=2, max_steps=5, jitter=True)
        obs, info = env.reset()
        np.testing.assert_array_equal(info["episode"], np.arange(n))
        zeros = np.zeros(env.action_shape, dtype=np.float32)
        for _ in range(4):
            obs, _, terminated, truncated, info = env.step(zeros)
            self.assertFalse(terminated.any() or truncated.any())
            self.assertEqual(info["ended"], [])
        last = obs
        obs, reward, terminated, truncated, info = env.step(zeros)
        self.assertTrue(truncated.all())
        self.assertFalse(terminated.any())
        self.assertEqual(list(info["outcome"]), ["timeout"] * n)
        self.assertTrue(info["_final_observation"].all())
        np.testing.assert_array_equal(info["episode"], np.arange(n, 2 * n))
        self.assertTrue(np.all(np.isfinite(reward)))
        for k in range(n):
            self.assertFalse(np.array_equal(info["final_observation"][k],
                                            obs[k]))
            self.assertFalse(np.array_equal(info["final_observation"][k],
                                            last[k]))
        self.assertEqual([e["env"] for e in info["ended"]], list(range(n)))
        for e in info["ended"]:
            self.assertEqual(e["outcome"], "timeout")
            self.assertEqual(e["steps"], 5)
            self.assertEqual(e["episode"], e["env"])
            self.assertEqual(e["seed"], 2 + e["episode"])
        # The new episode's first observation is that of a fresh start.
        fresh, _ = self.make_env(envs=2 * n, seed=2, max_steps=5,
                                 jitter=True).reset()
        np.testing.assert_array_equal(obs, fresh[n:])

    def test_final_rows_go_to_their_envs(self):
        # Envs end at different steps; an env stepped without auto-reset
        # keeps its last observation, which must be the auto-reset env's
        # final_observation for the env that ended, and only for it.
        auto = self.make_env(envs=4, seed=0, want_global_state=True)
        manual = self.make_env(envs=4, seed=0, want_global_state=True,
                               auto_reset=False)
        auto.reset()
        manual.reset()
        rng = np.random.default_rng(0)
        for _ in range(500):
            actions = auto.sample_actions(rng)
            obs, _, terminated, truncated, info = auto.step(actions)
            obs_manual, _, _, _, info_manual = manual.step(actions)
            if info["ended"]:
                break
        ended = [e["env"] for e in info["ended"]]
        self.assertTrue(ended, "no episode ended in 500 random steps")
        self.assertLess(len(ended), 4, "want envs that did not end too")
        np.testing.assert_array_equal(info["_final_observation"],
                                      terminated | truncated)
        for k in range(4):
            if k in ended:
                np.testing.assert_array_equal(info["final_observation"][k],
                                              obs_manual[k])
                np.testing.assert_array_equal(info["final_global_state"][k],
                                              info_manual["global_state"][k])
                self.assertFalse(np.array_equal(obs[k], obs_manual[k]))
            else:
                self.assertIsNone(info["final_observation"][k])
                self.assertFalse(info["final_global_state"][k].any())
                np.testing.assert_array_equal(obs[k], obs_manual[k])

    def test_lossy_channel_ages_per_link(self):
        # Packet loss and extra latency: each link holds its own step, and
        # an ended episode's final ages are those of its last observation.
        lossy = dict(envs=2, seed=4, max_steps=12, loss=0.5,
                     extra_latency=2)
        auto = self.make_env(**lossy)
        manual = self.make_env(auto_reset=False, **lossy)
        auto.reset()
        manual.reset()
        zeros = np.zeros(auto.action_shape, dtype=np.float32)
        for _ in range(12):
            _, _, _, truncated, info = auto.step(zeros)
            _, _, _, _, info_manual = manual.step(zeros)
        self.assertTrue(truncated.all())
        np.testing.assert_array_equal(info["final_information_age"],
                                      info_manual["information_age"])
        self.assertGreater(len(np.unique(info_manual["information_age"])), 2)
        with self.assertRaises(WorldError) as caught:
            self.client.create_world(scenario="training", loss=1.0)
        self.assertEqual(caught.exception.code, grpc.StatusCode.INVALID_ARGUMENT)
        self.assertIn("loss_probability", caught.exception.message)

    def test_bad_actions(self):
        env = self.make_env(envs=2)
        obs_before, _ = env.reset()
        bad = {
            "wrong count": np.zeros((2, 6, 2)),
            "nan": np.where(np.arange(36).reshape(2, 6, 3) == 7, np.nan, 0.0),
            "inf": np.full((2, 6, 3), np.inf),
        }
        for what, actions in bad.items():
            with self.subTest(what):
                with self.assertRaises(WorldError) as caught:
                    env.step(actions)
                error = caught.exception
                self.assertEqual(error.code, grpc.StatusCode.INVALID_ARGUMENT)
                self.assertIn("actions", error.message)
                self.assertIn("INVALID_ARGUMENT", str(error))
                self.assertIn("actions", str(error))
        # A refused request changed nothing: the next step is the first.
        twin = self.make_env(envs=2)
        obs_twin, _ = twin.reset()
        np.testing.assert_array_equal(obs_before, obs_twin)
        zeros = np.zeros(env.action_shape)
        np.testing.assert_array_equal(env.step(zeros)[0], twin.step(zeros)[0])

    def test_close_destroys_world(self):
        env = VectorEnv(self.address, envs=1)
        world_id = env.world_id
        env.close()
        env.close()
        with self.assertRaises(WorldError) as caught:
            self.client.get_spec(world_id)
        self.assertEqual(caught.exception.code, grpc.StatusCode.NOT_FOUND)

    def test_context_manager(self):
        with VectorEnv(self.address, scenario="test-b", envs=1) as env:
            world_id = env.world_id
            self.assertEqual(env.reset()[0].shape, (1, 6, 40))
        with self.assertRaises(WorldError):
            self.client.get_spec(world_id)


class ParallelEnvTest(WorldServerTestCase):
    """The PettingZoo-parallel-style view."""

    def test_round_trip(self):
        venv = self.make_env(envs=1, seed=4, max_steps=3)
        env = ParallelEnv(venv)
        agents = ["hunter_%d" % i for i in range(6)]
        self.assertEqual(env.possible_agents, agents)
        observations, infos = env.reset()
        self.assertEqual(env.agents, agents)
        self.assertEqual(sorted(observations), sorted(agents))
        self.assertEqual(observations["hunter_2"].shape, (40,))
        self.assertEqual(infos["hunter_0"]["episode"], 0)
        actions = {a: np.array([0.5, 0.0, -0.5]) for a in agents}
        for step in range(3):
            observations, rewards, terminations, truncations, infos = (
                env.step(actions))
            self.assertEqual(sorted(rewards), sorted(agents))
            self.assertTrue(all(isinstance(r, float)
                                for r in rewards.values()))
            self.assertEqual(set(terminations.values()), {False})
            self.assertEqual(set(truncations.values()), {step == 2})
        self.assertEqual(env.agents, [])
        self.assertEqual(infos["hunter_0"]["outcome"], "timeout")
        self.assertEqual(infos["hunter_0"]["episode_summary"]["steps"], 3)
        self.assertEqual(sorted(infos["hunter_1"]["reward_terms"]),
                         sorted(venv.spec.reward_terms))
        with self.assertRaises(RuntimeError):
            env.step(actions)
        observations, infos = env.reset()
        self.assertEqual(infos["hunter_0"]["episode"], 1)
        self.assertEqual(env.agents, agents)
        # Mid-episode reset: the env restarts with the next episode number.
        env.step(actions)
        observations, infos = env.reset()
        self.assertEqual(infos["hunter_0"]["episode"], 2)

    def test_matches_vector_env(self):
        venv = self.make_env(envs=1, seed=9)
        env = ParallelEnv(venv)
        reference = self.make_env(envs=1, seed=9)
        observations, _ = env.reset()
        obs, _ = reference.reset()
        actions = fixed_actions(reference.action_shape, 0)
        observations, rewards = env.step(
            {"hunter_%d" % i: actions[0, i] for i in range(6)})[:2]
        obs, reward = reference.step(actions)[:2]
        for i in range(6):
            np.testing.assert_array_equal(observations["hunter_%d" % i],
                                          obs[0, i])
            self.assertEqual(rewards["hunter_%d" % i], float(reward[0, i]))


class ExampleTest(WorldServerTestCase):
    """example.py end to end."""

    def test_example_runs(self):
        env = dict(os.environ)
        stubs = auvhunt.load_stubs()[0].__file__
        env.setdefault("AUVHUNT_PYTHON_STUBS",
                       os.path.dirname(os.path.dirname(os.path.dirname(
                           os.path.abspath(stubs)))))
        env["PYTHONDONTWRITEBYTECODE"] = "1"
        done = subprocess.run(
            [sys.executable, os.path.join(HERE, "example.py"),
             "--address", self.address, "--steps", "300"],
            capture_output=True, text=True, timeout=120, env=env, check=False)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertIn("episodes ended in 300 steps", done.stdout)
        # Random hunters in the training scenario hit something in 300 steps.
        self.assertRegex(done.stdout, r"episode +\d+ +\w+ +steps +\d+")

    def test_example_help(self):
        done = subprocess.run(
            [sys.executable, os.path.join(HERE, "example.py"), "--help"],
            capture_output=True, text=True, timeout=60, check=False)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertIn("--address", done.stdout)


class SecureServerTest(unittest.TestCase):
    """A server behind TLS and bearer tokens, with a certificate made by
    Debian's openssl at test time."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="auvhunt-tls-")
        self.cert = os.path.join(self.dir, "server.pem")
        self.key = os.path.join(self.dir, "server.key")
        subprocess.run(
            ["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes",
             "-days", "1", "-subj", "/CN=server", "-addext",
             "subjectAltName=IP:127.0.0.1", "-keyout", self.key, "-out",
             self.cert], check=True, capture_output=True)
        self.tokens = {}
        for name in ("server", "alpha", "beta", "wrong"):
            path = os.path.join(self.dir, name + ".token")
            text = ("alpha-token\nbeta-token\n" if name == "server"
                    else name + "-token\n")
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
            self.tokens[name] = path
        self.server, self.address = start_server(
            "--tls-cert", self.cert, "--tls-key", self.key,
            "--auth-token-file", self.tokens["server"])

    def tearDown(self):
        stop_server(self.server)
        shutil.rmtree(self.dir)

    def client(self, token):
        return WorldClient(self.address, timeout=10.0, tls_ca_file=self.cert,
                           auth_token_file=self.tokens.get(token))

    def test_tokens_guard_calls_and_worlds(self):
        with self.client("alpha") as alpha, self.client("beta") as beta:
            world_id, spec = alpha.create_world("training", envs=1)
            self.assertRegex(world_id, r"^w[0-9a-f]{32}$")
            alpha.reset(world_id)
            alpha.step(world_id, np.zeros((1, spec.num_hunters, 3)))
            with self.assertRaises(WorldError) as caught:
                beta.step(world_id, np.zeros((1, spec.num_hunters, 3)))
            self.assertEqual(caught.exception.code, grpc.StatusCode.NOT_FOUND)
            for token in (None, "wrong"):
                with self.client(token) as stranger:
                    with self.assertRaises(WorldError) as caught:
                        stranger.list_scenarios()
                    self.assertEqual(caught.exception.code,
                                     grpc.StatusCode.UNAUTHENTICATED)
                    self.assertIn("authorization", str(caught.exception))
            alpha.destroy_world(world_id)


if __name__ == "__main__":
    unittest.main()
