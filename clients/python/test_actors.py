"""Tests of ``auvhunt.load_actor``, the numpy loader of exported actors.

Synthetic actors written here check the file layout, the network, the
residual rule and the refusals; the shipped actors under ``results/`` check
that each is loaded or refused by name; and episodes of shipped actors
(plain ones, and residual ones on the expert the world serves) run through
a real ``auvhunt-world`` with the numpy actions are compared with the same
episodes run by ``auvhunt run --policy learned`` (C++): the same outcome
and length, and the same hunters' states step by step (float32 tolerance).

The binaries are ``$AUVHUNT_WORLD_BIN`` and ``$AUVHUNT_CLI_BIN`` (default:
``auvhunt`` beside the world binary); those tests are skipped if either is
not built.
"""

import glob
import json
import os
import shutil
import subprocess
import tempfile
import unittest

import numpy as np

import auvhunt
from auvhunt import ActorError, VectorEnv, load_actor
from service_process import start_service, stop_service

HERE = os.path.dirname(os.path.abspath(__file__))
RESULTS = os.path.normpath(os.path.join(HERE, os.pardir, os.pardir, "results"))
WORLD_BIN = os.environ.get("AUVHUNT_WORLD_BIN",
                           "/work/dev/build/bin/auvhunt-world")
CLI_BIN = os.environ.get("AUVHUNT_CLI_BIN") or os.path.join(
    os.path.dirname(WORLD_BIN), "auvhunt")
FROZEN_SEED = 1_000_000  # docs/model.md#evaluation-protocols


def write_actor(folder, num_hunters=2, obs_dim=5, hidden=4, members=1,
                outputs=6, seed=0, **fields):
    """Writes a random actor (actors.json v2 without a spec, actors.bin);
    returns its layers [(weight [E, in, out], bias [E, out])]."""
    os.makedirs(folder, exist_ok=True)
    rng = np.random.default_rng(seed)
    dims = (obs_dim, hidden, hidden, outputs)
    layers = [(rng.normal(size=(members, dims[l], dims[l + 1]))
               .astype(np.float32),
               rng.normal(size=(members, dims[l + 1])).astype(np.float32))
              for l in range(3)]
    with open(os.path.join(folder, "actors.bin"), "wb") as f:
        for weight, bias in layers:
            f.write(weight.astype("<f4").tobytes())
            f.write(bias.astype("<f4").tobytes())
    description = {
        "format": "auvhunt.actors.v1", "algorithm": "sac",
        "scenario": "learn-chase", "num_hunters": num_hunters,
        "obs_dim": obs_dim, "hidden": hidden, "members": members,
        "outputs": outputs, "observation": ["o%d" % i for i in range(obs_dim)],
        "latency": 3, "update_period": 1, "reward": "shaped",
        "relative_bearing": True, "predictor": "hold"}
    description.update(fields)
    with open(os.path.join(folder, "actors.json"), "w", encoding="utf-8") as f:
        json.dump(description, f)
    return layers


def reference_actions(layers, obs, members):
    """The network, one hunter's row at a time, in float64."""
    n, h, _ = obs.shape
    out = np.zeros((n, h, 3))
    for k in range(n):
        for i in range(h):
            e = 0 if members == 1 else i
            y = obs[k, i].astype(np.float64)
            for l, (weight, bias) in enumerate(layers):
                y = y @ weight[e].astype(np.float64) + bias[e]
                if l < 2:
                    y = np.maximum(y, 0.0)
            out[k, i] = np.tanh(y[:3])
    return out


def write_residual_actor(folder, base="scripted-v2", scale=0.3,
                         num_hunters=2, world_obs_dim=4, **fields):
    """Writes a random residual actor (its observation: the world's
    ``o0 ...`` then the base's actions); returns its layers."""
    names = (["o%d" % i for i in range(world_obs_dim)]
             + list(auvhunt.actors.RESIDUAL_OBSERVATION))
    fields.setdefault("residual", {"base": base, "scale": scale})
    fields.setdefault("observation", names)
    return write_actor(folder, num_hunters=num_hunters,
                       obs_dim=world_obs_dim + 3, **fields)


class LoaderTest(unittest.TestCase):
    """The file layout, the network and the refusals, on actors written
    here."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="auvhunt-actors-")
        self.addCleanup(shutil.rmtree, self.dir)

    def folder(self, name):
        """A folder in the test's temporary folder."""
        return os.path.join(self.dir, name)

    def test_shared_and_per_hunter_networks(self):
        obs = np.random.default_rng(1).normal(size=(4, 3, 5)).astype(np.float32)
        for members, outputs in ((1, 6), (3, 6), (1, 3), (3, 3)):
            with self.subTest(members=members, outputs=outputs):
                path = self.folder("m%d-o%d" % (members, outputs))
                layers = write_actor(path, num_hunters=3, members=members,
                                     outputs=outputs, seed=members + outputs)
                actor = load_actor(path)
                self.assertEqual((actor.num_hunters, actor.obs_dim,
                                  actor.members, actor.outputs),
                                 (3, 5, members, outputs))
                actions = actor.act(obs)
                self.assertEqual((actions.shape, actions.dtype),
                                 ((4, 3, 3), np.float32))
                np.testing.assert_allclose(
                    actions, reference_actions(layers, obs, members),
                    rtol=1e-5, atol=1e-6)
                # One env's [H, D], and the object as a function.
                np.testing.assert_allclose(actor(obs[2]), actions[2],
                                           rtol=0, atol=1e-6)
                if members == 3:
                    # Each hunter has its own network.
                    same = np.repeat(obs[:1, :1], 3, axis=1)
                    per_hunter = actor(same)[0]
                    self.assertFalse(np.allclose(per_hunter[0], per_hunter[1]))

    def test_a_run_folder_is_read_at_its_latest_checkpoint(self):
        run = self.folder("run")
        write_actor(os.path.join(run, "checkpoints", "ckpt-000001"), seed=1)
        newest = os.path.join(run, "checkpoints", "ckpt-000002")
        write_actor(newest, seed=2)
        with open(os.path.join(run, "latest"), "w", encoding="utf-8") as f:
            f.write("ckpt-000002\n")
        self.assertEqual(load_actor(run).folder, newest)
        with open(os.path.join(run, "latest"), "w", encoding="utf-8") as f:
            f.write("ckpt-000009\n")
        with self.assertRaises(ActorError) as raised:
            load_actor(run)
        self.assertIn("ckpt-000009", str(raised.exception))

    def test_the_episode_settings_come_with_the_actors(self):
        path = self.folder("v1")
        write_actor(path, loss_probability=0.2, extra_latency_max=1)
        self.assertEqual(load_actor(path).world_config, {
            "delay": 3, "update_period": 1, "loss": 0.2, "extra_latency": 1,
            "reward": "shaped", "relative_bearing": True})
        path = self.folder("v2")
        write_actor(path, format="auvhunt.actors.v2", env_spec={"episode": {
            "delay": {"latency": 4, "update_period": 2, "warmup": "hold",
                      "loss_probability": 0.0, "extra_latency_max": 0},
            "reward": "team", "team_potential": True, "relative_bearing": True,
            "evader_velocity": True, "ring_progress": False}})
        config = load_actor(path).world_config
        self.assertEqual(config["delay"], 4)
        self.assertEqual(config["delay_warmup"], "hold")
        self.assertTrue(config["evader_velocity"])
        self.assertFalse(config["ring_gaps"])
        self.assertEqual(set(config) - set(auvhunt.CONFIG_FIELDS), set())

    def test_what_cannot_be_evaluated_is_refused_by_name(self):
        cases = {
            "predictor": (dict(predictor="ssig"),
                          "predictor: the actors were trained on observations "
                          "through the learned 'ssig' predictor"),
            "unknown predictor": (dict(predictor="kalmann"),
                                  "predictor: unknown 'kalmann'"),
            "format": (dict(format="auvhunt.actors.v9"),
                       'format: unknown "auvhunt.actors.v9"'),
            "sizes": (dict(members=2), "inconsistent sizes"),
            "names": (dict(observation=["a"]), "inconsistent sizes"),
        }
        for name, (fields, message) in cases.items():
            with self.subTest(name):
                path = self.folder(name)
                write_actor(path, num_hunters=3, **fields)
                with self.assertRaises(ActorError) as raised:
                    load_actor(path)
                self.assertIn(message, str(raised.exception))
                self.assertIn(os.path.join(path, "actors.json"),
                              str(raised.exception))
        residual_cases = {
            "no base": (dict(residual={"scale": 0.3}),
                        "residual: base: a scripted variant's name is "
                        "required"),
            "scale 0": (dict(residual={"base": "scripted", "scale": 0.0}),
                        "residual: scale: must be in (0, 1], got 0.0"),
            "names": (dict(observation=["o0", "o1", "o2", "o3", "a", "b",
                                        "c"]),
                      "residual: the observation must end with the base's "
                      "actions base_du, base_dw, base_dpsi, it ends with a, "
                      "b, c"),
            # A residual team behind a learned predictor is refused by it,
            # and one behind a served slot too: its base read the world's
            # own observations.
            "predictor": (dict(predictor="mlp"),
                          "predictor: the actors were trained on "
                          "observations through the learned 'mlp' "
                          "predictor"),
            "served predictor": (dict(predictor="kalman"),
                                 "predictor: residual actors behind the "
                                 "'kalman' slot add to a base that acts on "
                                 "the world's own observations"),
        }
        for name, (fields, message) in residual_cases.items():
            with self.subTest("residual " + name):
                path = self.folder("residual-" + name)
                write_residual_actor(path, **fields)
                with self.assertRaises(ActorError) as raised:
                    load_actor(path)
                self.assertIn(message, str(raised.exception))
                self.assertIn(os.path.join(path, "actors.json"),
                              str(raised.exception))

    def test_residual_actors_add_a_scaled_correction_to_their_base(self):
        rng = np.random.default_rng(3)
        for members in (1, 3):
            with self.subTest(members=members):
                path = self.folder("residual-m%d" % members)
                layers = write_residual_actor(
                    path, base="scripted", scale=0.25, num_hunters=3,
                    members=members, seed=7 + members)
                actor = load_actor(path)
                self.assertTrue(actor.is_residual)
                # actors.json's earlier name for the base, read as today's.
                self.assertEqual((actor.residual_base, actor.residual_scale),
                                 ("scripted-v1", 0.25))
                self.assertEqual(actor.world_config["expert"], "scripted-v1")
                self.assertEqual((actor.obs_dim, actor.world_obs_dim), (7, 4))
                self.assertEqual(actor.world_observation_names,
                                 ["o0", "o1", "o2", "o3"])
                obs = rng.normal(size=(5, 3, 4)).astype(np.float32)
                # Some base actions beyond [-1, 1]: the network sees them
                # clipped, the sum takes them as they are.
                base = rng.uniform(-1.5, 1.5, size=(5, 3, 3)).astype(np.float32)
                widened = np.concatenate([obs, np.clip(base, -1, 1)], axis=-1)
                expected = np.clip(
                    base + 0.25 * reference_actions(layers, widened, members),
                    -1.0, 1.0)
                actions = actor.act(obs, base)
                self.assertEqual((actions.shape, actions.dtype),
                                 ((5, 3, 3), np.float32))
                np.testing.assert_allclose(actions, expected, rtol=1e-5,
                                           atol=1e-6)
                self.assertTrue(np.any(np.abs(actions) == 1.0))
                np.testing.assert_allclose(actor(obs[1], base[1]), actions[1],
                                           rtol=0, atol=1e-6)
                with self.assertRaises(ActorError) as raised:
                    actor.act(obs)
                self.assertIn("base_action: the residual actors add to the "
                              "actions of the scripted hunters 'scripted-v1'",
                              str(raised.exception))
                with self.assertRaises(ActorError) as raised:
                    actor.act(obs, base[:, :2])
                self.assertIn("base_action: shape (5, 2, 3)",
                              str(raised.exception))
                with self.assertRaises(ActorError) as raised:
                    actor.act(widened, base)  # the world's observation only
                self.assertIn("the actors take [..., 3, 4]",
                              str(raised.exception))
        plain = self.folder("plain")
        write_actor(plain)
        with self.assertRaises(ActorError) as raised:
            load_actor(plain).act(np.zeros((2, 5)), np.zeros((2, 3)))
        self.assertIn("base_action: these actors are not residual",
                      str(raised.exception))

    def test_broken_files_are_refused(self):
        with self.assertRaises(ActorError) as raised:
            load_actor(self.folder("nothing"))
        self.assertIn("no exported actors here", str(raised.exception))
        path = self.folder("truncated")
        write_actor(path)
        with open(os.path.join(path, "actors.bin"), "r+b") as f:
            f.truncate(100)
        with self.assertRaises(ActorError) as raised:
            load_actor(path)
        self.assertIn("actors.bin: truncated (25 numbers", str(raised.exception))
        with open(os.path.join(path, "actors.json"), "w", encoding="utf-8") as f:
            f.write("{,}")
        with self.assertRaises(ActorError) as raised:
            load_actor(path)
        self.assertIn("actors.json: not JSON", str(raised.exception))

    def test_shapes_and_specs_are_checked(self):
        path = self.folder("actor")
        write_actor(path)
        actor = load_actor(path)
        with self.assertRaises(ActorError) as raised:
            actor.act(np.zeros((1, 2, 6)))
        self.assertIn("the actors take [..., 2, 5]", str(raised.exception))

        class FakeSpec:  # the fields check_compatible reads
            num_hunters, observation_dim = 2, 5
            observation_names = ["o0", "o1", "oX", "o3", "o4"]

        with self.assertRaises(ActorError) as raised:
            actor.check_compatible(FakeSpec())
        self.assertEqual(str(raised.exception),
                         'observation[2]: the actors have "o2", this world "oX"')
        FakeSpec.observation_names = actor.observation_names
        actor.check_compatible(FakeSpec())
        FakeSpec.num_hunters = 6
        with self.assertRaises(ActorError):
            actor.check_compatible(FakeSpec())

        # A residual team: the world's observation, and its base served.
        path = self.folder("residual")
        write_residual_actor(path, base="scripted-v2", world_obs_dim=5)
        actor = load_actor(path)
        FakeSpec.num_hunters = 2
        FakeSpec.observation_names = ["o0", "o1", "o2", "o3", "o4"]
        actor.check_compatible(FakeSpec(), expert="scripted-v2")

        class FakeEnv:  # what check_compatible reads of a VectorEnv
            spec, expert = FakeSpec(), "scripted-v2"

        actor.check_compatible(FakeEnv())
        # The earlier name of a base names the same hunters.
        old = self.folder("residual-old-name")
        write_residual_actor(old, base="scripted", world_obs_dim=5)
        for expert in ("scripted", "scripted-v1"):
            FakeEnv.expert = expert
            load_actor(old).check_compatible(FakeEnv())
        for expert, named in ((None, "none"), ("scripted", '"scripted"')):
            FakeEnv.expert = expert
            self.assert_incompatible(
                actor, FakeEnv(),
                'expert: the residual actors add to the actions of '
                '"scripted-v2", this world\'s expert is %s (make the world '
                'with expert="scripted-v2", as world_config has it)' % named)
        with self.assertRaises(ActorError) as raised:
            actor.check_compatible(FakeSpec())  # a Spec says no expert
        self.assertIn("a Spec does not say what its world serves",
                      str(raised.exception))

    def assert_incompatible(self, actor, world, message):
        """check_compatible refuses ``world`` with exactly ``message``."""
        with self.assertRaises(ActorError) as raised:
            actor.check_compatible(world)
        self.assertEqual(str(raised.exception), message)

    def test_actors_behind_a_predictor_slot_ask_the_world_for_it(self):
        path = self.folder("kalman")
        write_actor(path, predictor="kalman")
        actor = load_actor(path)
        self.assertEqual(actor.predictor, "kalman")
        self.assertEqual(actor.world_config["predictor"], "kalman")
        self.assertIn("kalman", auvhunt.actors.SERVED_PREDICTORS)

        class FakeSpec:
            num_hunters, observation_dim = 2, 5
            observation_names = actor.observation_names

        class FakeEnv:  # what check_compatible reads of a VectorEnv
            spec, expert, predictor = FakeSpec(), None, "kalman"

        actor.check_compatible(FakeEnv())
        actor.check_compatible(FakeSpec(), predictor="kalman")
        for served in ("hold", "dead_reckoning"):
            FakeEnv.predictor = served
            self.assert_incompatible(
                actor, FakeEnv(),
                'predictor: the actors were trained behind the "kalman" '
                'slot, this world serves "%s" (make the world with '
                'predictor="kalman", as world_config has it)' % served)
        # Plain actors want no slot, and their world_config names none.
        plain = self.folder("plain")
        write_actor(plain)
        self.assertNotIn("predictor", load_actor(plain).world_config)
        FakeEnv.predictor = "oracle"
        with self.assertRaises(ActorError):
            load_actor(plain).check_compatible(FakeEnv())


@unittest.skipUnless(os.path.isdir(RESULTS), "no results/ folder")
class ShippedActorsTest(unittest.TestCase):
    """Every exported actor under results/ is loaded or refused by name."""

    def test_each_is_loaded_or_refused_by_name(self):
        folders = sorted({os.path.dirname(p) for p in glob.glob(
            os.path.join(RESULTS, "**", "actors.json"), recursive=True)})
        self.assertGreater(len(folders), 10)
        loaded = refused = residual = predicted = 0
        for folder in folders:
            # The actors the CLI's --checkpoint would read there.
            read = auvhunt.actors.actor_folder(folder)
            with open(os.path.join(read, "actors.json"), encoding="utf-8") as f:
                description = json.load(f)
            loadable = (description.get("predictor", "hold")
                        in auvhunt.actors.SERVED_PREDICTORS)
            try:
                actor = load_actor(folder)
            except ActorError as error:
                self.assertFalse(loadable, "%s: %s" % (folder, error))
                self.assertRegex(str(error), r"actors\.json: predictor: ")
                refused += 1
                continue
            self.assertTrue(loadable, folder)
            predicted += actor.predictor != "hold"
            self.assertEqual(actor.folder, read)
            self.assertEqual(actor.is_residual, "residual" in description)
            obs = np.zeros((1, actor.num_hunters, actor.world_obs_dim))
            if actor.is_residual:
                residual += 1
                actions = actor(obs, np.zeros((1, actor.num_hunters, 3)))
            else:
                actions = actor(obs)
            self.assertTrue(np.all(np.isfinite(actions)), folder)
            self.assertTrue(np.all(np.abs(actions) <= 1.0), folder)
            loaded += 1
        self.assertGreater(loaded, 10)
        self.assertGreater(refused, 0)
        self.assertGreater(residual, 0)
        self.assertGreater(predicted, 0)


@unittest.skipUnless(os.path.isfile(WORLD_BIN) and os.path.isfile(CLI_BIN),
                     "auvhunt-world or auvhunt not built (%s, %s)"
                     % (WORLD_BIN, CLI_BIN))
@unittest.skipUnless(os.path.isdir(RESULTS), "no results/ folder")
class AgreementWithCppTest(unittest.TestCase):
    """Episodes driven by the numpy actor equal ``auvhunt run --policy
    learned``'s."""

    # (run folder under results/, scenario, frozen episode): a shared SAC
    # team, a team of one network per hunter (auvhunt.actors.v1), a MADDPG
    # team (3 outputs) and a 256-unit team on the evader-velocity variant.
    CASES = (
        ("m0-clone-learn-chase", "learn-chase", 0),
        ("learn-chase/L2-hold-ensemble", "learn-chase", 0),
        ("maddpg-fixes-training-s1", "training", 0),
        ("dagger-v2-training-s1", "training", 1),
    )
    # Steps over which the hunters' states must agree to float32 rounding
    # (later, an episode's own sensitivity may grow the differences that
    # float32 rounding starts: Eigen and numpy sum in different orders).
    CLOSE_STEPS = 40

    @classmethod
    def setUpClass(cls):
        cls.service = start_service(WORLD_BIN, [])
        cls.dir = tempfile.mkdtemp(prefix="auvhunt-agreement-")

    @classmethod
    def tearDownClass(cls):
        stop_service(cls.service.process, 10.0)
        shutil.rmtree(cls.dir, ignore_errors=True)

    def cpp_episode(self, folder, scenario, episode):
        """The trajectory of frozen episode ``episode`` as the CLI runs it."""
        out = os.path.join(self.dir, "%s-%d.json"
                           % (os.path.basename(folder), episode))
        done = subprocess.run(
            [CLI_BIN, "run", "--policy", "learned", "--checkpoint", folder,
             "--scenario", scenario, "--protocol", "frozen", "--envs", "1",
             "--episodes", str(episode + 1), "--trajectory-out", out,
             "--trajectory-episode", str(episode), "-q"],
            capture_output=True, text=True, timeout=120, check=False)
        self.assertEqual(done.returncode, 0, done.stderr)
        with open(out, encoding="utf-8") as f:
            return json.load(f)

    def numpy_episode(self, actor, scenario, episode):
        """The same episode in a world of the server, the numpy actor
        acting (a residual one on the expert the world serves, its base);
        returns its summary and trajectory, and the largest correction a
        residual actor made to its base's actions."""
        correction = 0.0
        with VectorEnv(self.service.address, scenario=scenario, envs=1,
                       seed=FROZEN_SEED + episode, jitter=True,
                       keep_trajectories=1, **actor.world_config) as env:
            actor.check_compatible(env)
            obs, info = env.reset()
            for _ in range(env.spec.max_steps):
                if actor.is_residual:
                    base = info["expert_action"]
                    actions = actor(obs, base)
                    correction = max(correction, float(np.max(np.abs(
                        actions - np.clip(base, -1.0, 1.0)))))
                else:
                    actions = actor(obs)
                self.assertTrue(env.action_space.contains(actions))
                obs, _, terminated, truncated, info = env.step(actions)
                if terminated[0] or truncated[0]:
                    break
            summary, trajectory = env.get_trajectory()
            return summary, trajectory, correction

    def assert_episodes_agree(self, name, scenario, episode, close_steps):
        """The numpy actor's episode equals the CLI's: outcome and length,
        and states to float32 rounding over its first ``close_steps``
        steps; returns the numpy actor's largest correction to a base."""
        folder = os.path.join(RESULTS, name)
        actor = load_actor(folder)
        cpp = self.cpp_episode(folder, scenario, episode)
        summary, mine, correction = self.numpy_episode(actor, scenario,
                                                       episode)
        self.assertEqual(summary["seed"], cpp["seed"])
        self.assertEqual((summary["outcome"], summary["steps"]),
                         (cpp["outcome"], cpp["steps"]))
        ours = np.array([f["hunters"] for f in mine["frames"]])
        theirs = np.array([f["hunters"] for f in cpp["frames"]])
        self.assertEqual(ours.shape, theirs.shape)
        np.testing.assert_array_equal(ours[0], theirs[0])
        # One step: the actions alone differ, by float32 rounding.
        np.testing.assert_allclose(ours[1], theirs[1], rtol=0, atol=1e-5)
        np.testing.assert_allclose(ours[:close_steps], theirs[:close_steps],
                                   rtol=0, atol=1e-3)
        return correction

    def test_episodes_agree(self):
        for name, scenario, episode in self.CASES:
            with self.subTest(name):
                self.assert_episodes_agree(name, scenario, episode,
                                           self.CLOSE_STEPS)

    # Residual SAC teams (actors.json "residual": their base, scale 0.3) on
    # scripted-v2 and on scripted: frozen episode 2 of the first ends in a
    # hunter collision, the others in captures.
    RESIDUAL_CASES = (
        ("residual-v2-training-s1", "training", 0),
        ("residual-v2-training-s1", "training", 2),
        ("residual-training-s1", "training", 3),
    )
    # The scripted base's thresholds make these episodes more sensitive:
    # float32 rounding grows past 1e-3 sooner (and on some episodes, not
    # these, a 1e-7 change in the actions changes the outcome).
    RESIDUAL_CLOSE_STEPS = 20

    def test_residual_episodes_agree(self):
        for name, scenario, episode in self.RESIDUAL_CASES:
            with self.subTest(name=name, episode=episode):
                correction = self.assert_episodes_agree(
                    name, scenario, episode, self.RESIDUAL_CLOSE_STEPS)
                # The actors do correct their base: the episode is theirs,
                # not the scripted hunters'.
                self.assertGreater(correction, 0.01)

    # Teams trained behind a hand-written predictor slot, served with the
    # world: MAPPO from scratch behind dead reckoning (the best from-scratch
    # team, six hunters) and DAgger behind the Kalman filter.
    PREDICTOR_CASES = (
        ("mappo-curriculum-k5-dr-training-s1-lr05/best-level", "training", 0),
        ("dagger-v2-kalman-training-s1", "training", 0),
    )

    def test_predictor_slot_episodes_agree(self):
        for name, scenario, episode in self.PREDICTOR_CASES:
            with self.subTest(name=name, episode=episode):
                self.assertNotEqual(load_actor(os.path.join(
                    RESULTS, name)).predictor, "hold")
                self.assert_episodes_agree(name, scenario, episode,
                                           self.CLOSE_STEPS)

    def test_the_served_slot_rewrites_the_collaborators(self):
        """The same episode's first steps in a world serving kalman and in
        one serving none: the same states, the collaborators' fields
        differ once a packet is older than its step."""
        actor = load_actor(os.path.join(RESULTS,
                                        "dagger-v2-kalman-training-s1"))
        config = dict(actor.world_config)
        observations = {}
        for predictor in ("kalman", "hold"):
            config["predictor"] = predictor
            with VectorEnv(self.service.address, scenario="training", envs=1,
                           seed=FROZEN_SEED, jitter=True,
                           **config) as env:
                self.assertEqual(env.predictor, predictor)
                obs, _ = env.reset()
                seen = [obs]
                for _ in range(6):
                    obs = env.step(np.zeros((1, env.num_hunters, 3),
                                            np.float32))[0]
                    seen.append(obs)
                observations[predictor] = np.array(seen)
        names = actor.world_observation_names
        mates = [k for k, n in enumerate(names) if n.startswith("mate")]
        own = [k for k, n in enumerate(names)
               if not n.startswith("mate") and not n.startswith("centroid")]
        self.assertTrue(mates, names)
        np.testing.assert_array_equal(observations["kalman"][..., own],
                                      observations["hold"][..., own])
        self.assertFalse(np.array_equal(observations["kalman"][..., mates],
                                        observations["hold"][..., mates]))
        with self.assertRaises(auvhunt.WorldError) as raised:
            VectorEnv(self.service.address, scenario="training", envs=1,
                      predictor="ssig")
        self.assertIn("config.predictor: ssig is a learned predictor",
                      str(raised.exception))

    def test_a_residual_team_needs_its_base_served(self):
        actor = load_actor(os.path.join(RESULTS, "residual-v2-training-s1"))
        self.assertEqual((actor.residual_base, actor.residual_scale),
                         ("scripted-v2", 0.3))
        config = dict(actor.world_config)
        for expert, named in (("scripted", '"scripted"'), ("", "none")):
            config["expert"] = expert
            with self.subTest(expert=expert), VectorEnv(
                    self.service.address, scenario="training", envs=1,
                    **config) as env:
                with self.assertRaises(ActorError) as raised:
                    actor.check_compatible(env)
                self.assertIn('the residual actors add to the actions of '
                              '"scripted-v2", this world\'s expert is '
                              + named, str(raised.exception))
                obs, info = env.reset()
                self.assertEqual("expert_action" in info, bool(expert))
                if not expert:
                    with self.assertRaises(ActorError):
                        actor(obs)  # no base action to add to

if __name__ == "__main__":
    unittest.main()
