"""Tests of ``auvhunt.LearnerClient`` against a real auvhunt-learner.

Every test starts its own server on a free port (``--listen
127.0.0.1:0``) with a temporary ``--runs`` folder, reads the port from its
first stdout line and stops it with SIGTERM. The binary is
``$AUVHUNT_LEARNER_BIN`` (default ``/work/dev/build/bin/auvhunt-learner``);
the tests are skipped if it does not exist. The stubs are found as
``auvhunt.stubs`` finds them (``$AUVHUNT_PYTHON_STUBS``, or generated with
protoc).

Run: ``AUVHUNT_PYTHON_STUBS=build/python
AUVHUNT_LEARNER_BIN=build/bin/auvhunt-learner /usr/bin/python3 -m unittest
discover -s clients/python -p "test_*.py"``.
"""

import dataclasses
import os
import shutil
import tempfile
import unittest

import grpc

import auvhunt
from service_process import run_python, start_service, stop_service
from auvhunt import (EvaluateProgress, EvaluationSummary, LearnerClient,
                     LearnerError, RunInfo, RunProgress)

HERE = os.path.dirname(os.path.abspath(__file__))
LEARNER_BIN = os.environ.get("AUVHUNT_LEARNER_BIN",
                             "/work/dev/build/bin/auvhunt-learner")
STOP_TIMEOUT_S = 30.0
TOKEN = "learner-test-token"


def start_learner(runs_dir, *flags):
    """Starts auvhunt-learner on a free port with ``--runs runs_dir`` and
    extra ``flags``, its output in files beside ``runs_dir``: returns
    ``(process, address)``."""
    service = start_service(LEARNER_BIN, ["--runs", runs_dir, *flags],
                            log_dir=os.path.dirname(runs_dir))
    return service.process, service.address


def stop_learner(process):
    """SIGTERM (the server checkpoints its running runs and stops), then
    SIGKILL if it has not exited in time."""
    stop_service(process, STOP_TIMEOUT_S)


class LearnerStubsTest(unittest.TestCase):
    """The learner's stubs load beside the world's, in auvhunt.v1."""

    def test_learner_stubs_are_a_subpackage_of_the_client(self):
        learner_pb2, learner_pb2_grpc = auvhunt.load_learner_stubs()
        self.assertEqual(learner_pb2.__name__, "auvhunt.v1.learner_pb2")
        self.assertEqual(learner_pb2_grpc.__name__,
                         "auvhunt.v1.learner_pb2_grpc")
        self.assertTrue(hasattr(learner_pb2_grpc, "LearnerServiceStub"))
        world_pb2, _ = auvhunt.load_stubs()
        self.assertEqual(os.path.dirname(learner_pb2.__file__),
                         os.path.dirname(world_pb2.__file__))
        self.assertIs(auvhunt.load_learner_stubs()[0], learner_pb2, "cached")

    def test_a_folder_without_stubs_is_refused(self):
        done = run_python("import auvhunt; auvhunt.load_learner_stubs()",
                          AUVHUNT_PYTHON_STUBS=tempfile.gettempdir())
        self.assertNotEqual(done.returncode, 0)
        self.assertIn("ImportError", done.stderr)
        self.assertIn("holds no auvhunt/v1/learner_pb2.py", done.stderr)

    @unittest.skipUnless(shutil.which("protoc") and
                         shutil.which("grpc_python_plugin"),
                         "protoc or grpc_python_plugin not installed")
    def test_both_generated_once_when_none_are_found(self):
        done = run_python(
            "import os, auvhunt\n"
            "world, _ = auvhunt.load_stubs()\n"
            "learner, _ = auvhunt.load_learner_stubs()\n"
            "print(learner.__name__)\n"
            "print(os.path.dirname(world.__file__) == "
            "os.path.dirname(learner.__file__))\n"
            "print(learner.__file__)\n",
            AUVHUNT_PYTHON_STUBS=None)
        self.assertEqual(done.returncode, 0, done.stderr)
        name, same_folder, path = done.stdout.splitlines()
        self.assertEqual(name, "auvhunt.v1.learner_pb2")
        self.assertEqual(same_folder, "True")
        self.assertIn("auvhunt-stubs-", path)


class RecordsTest(unittest.TestCase):
    """The proto's messages as plain dataclasses."""

    def test_messages_become_records(self):
        pb, _ = auvhunt.load_learner_stubs()
        run = RunInfo.from_message(pb.Run(
            run_id="run-000007", state=pb.RUN_STATE_INTERRUPTED,
            args=["--out", "/srv/runs/run-000007"], algorithm="mappo",
            env_steps_target=20000000, newest_checkpoint="ckpt-000100"))
        self.assertEqual(run, RunInfo(
            run_id="run-000007", state="interrupted", message="",
            algorithm="mappo", scenario="", episodes=0, episodes_target=0,
            env_steps_target=20000000, created_unix_s=0.0,
            newest_checkpoint="ckpt-000100"))
        with self.assertRaises(dataclasses.FrozenInstanceError):
            run.state = "running"
        self.assertEqual(
            [auvhunt.runs.run_state_name(v) for v in range(6)],
            ["unspecified", "running", "finished", "stopped", "failed",
             "interrupted"])
        self.assertEqual(auvhunt.runs.run_state_name(99), "state_99")
        progress = EvaluateProgress.from_message(pb.EvaluateProgress(
            episodes_done=3, episodes=3, summary=pb.EvaluationSummary(
                episodes=3, successes=2, outcomes={"capture": 2,
                                                   "timeout": 1},
                notes=["adopted --delay 2"])))
        self.assertEqual(progress.summary.outcomes,
                         {"capture": 2, "timeout": 1})
        self.assertEqual(progress.summary.notes, ["adopted --delay 2"])
        self.assertIsNone(EvaluateProgress.from_message(
            pb.EvaluateProgress(episodes_done=1, episodes=3)).summary)


@unittest.skipUnless(os.path.isfile(LEARNER_BIN),
                     "auvhunt-learner not built at %s" % LEARNER_BIN)
class LearnerServerTestCase(unittest.TestCase):
    """Starts a server per test on a temporary --runs folder; closes what
    the test opened."""

    server_flags = ()

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="auvhunt-py-learner-")
        self.runs = os.path.join(self.dir, "runs")
        os.mkdir(self.runs)
        self.server, self.address = start_learner(self.runs,
                                                  *self.server_flags)
        self.client = LearnerClient(self.address, timeout=60.0)
        self.client.wait_ready()

    def tearDown(self):
        self.client.close()
        stop_learner(self.server)
        shutil.rmtree(self.dir, ignore_errors=True)

    def assertRefused(self, code, call, *args, **kwargs):
        """Runs ``call`` and checks that it raises LearnerError with
        ``code``; returns the error."""
        with self.assertRaises(LearnerError) as caught:
            call(*args, **kwargs)
        self.assertEqual(caught.exception.code, code, str(caught.exception))
        return caught.exception


class LearnerClientTest(LearnerServerTestCase):
    """The LearnerClient wrapper."""

    def test_a_short_run_watched_evaluated_and_exported(self):
        run = self.client.start_run(
            scenario="learn-chase", episodes=6,
            options={"hidden": "32", "eval-every": "0"})
        self.assertIsInstance(run, RunInfo)
        self.assertTrue(run.run_id)
        self.assertEqual(run.state, "running")
        self.assertEqual(run.algorithm, "sac")
        self.assertEqual(run.scenario, "learn-chase")
        self.assertEqual(run.episodes_target, 6)
        # A plain record: no protobuf, and no argv inside.
        names = [f.name for f in dataclasses.fields(run)]
        self.assertNotIn("args", names)
        self.assertEqual(dataclasses.asdict(run)["run_id"], run.run_id)

        progress = list(self.client.watch_run(run.run_id, interval_s=0.1))
        self.assertTrue(progress)
        self.assertTrue(all(isinstance(p, RunProgress) for p in progress))
        last = progress[-1]
        self.assertEqual(last.state, "finished", last.message)
        self.assertEqual(last.episodes_target, 6)
        # Episodes end a batch of envs at a time: the last batch may go past.
        self.assertGreaterEqual(last.episode, 6)
        self.assertEqual(last.level, -1, "no curriculum")

        finished = self.client.get_run(run.run_id)
        self.assertEqual(finished.state, "finished")
        self.assertTrue(finished.newest_checkpoint)
        self.assertGreaterEqual(finished.episodes, 6)
        listed = self.client.list_runs()
        self.assertEqual([r for r in listed if r.run_id == run.run_id],
                         [finished])

        seen = []
        summary = self.client.evaluate(run.run_id, scenario="learn-chase",
                                       episodes=10, on_progress=seen.append)
        self.assertIsInstance(summary, EvaluationSummary)
        self.assertEqual(summary.episodes, 10)
        self.assertEqual(summary.protocol, "frozen")
        self.assertTrue(summary.table.strip())
        self.assertIsInstance(summary.outcomes, dict)
        self.assertEqual(sum(summary.outcomes.values()), 10)
        self.assertIsInstance(summary.notes, list)
        self.assertLessEqual(summary.success_low, summary.success)
        self.assertTrue(seen)
        self.assertTrue(all(isinstance(p, EvaluateProgress) for p in seen))
        self.assertEqual(seen[-1].summary, summary)
        self.assertTrue(all(p.summary is None for p in seen[:-1]))

        out = os.path.join(self.dir, "policy")
        written = self.client.export_policy(run.run_id, out)
        names = sorted(os.path.basename(p) for p in written)
        self.assertIn("actors.json", names)
        self.assertIn("actors.bin", names)
        for path in written:
            self.assertEqual(os.path.dirname(path), out)
            self.assertTrue(os.path.isfile(path), path)
        self.assertGreater(os.path.getsize(os.path.join(out, "actors.bin")),
                           0)
        # The exported actors, sent back, are the run's own team.
        uploaded = self.client.evaluate(actors_dir=out, scenario="learn-chase",
                                        episodes=10)
        self.assertEqual(uploaded.outcomes, summary.outcomes)
        self.assertEqual(uploaded.mean_reward_per_step,
                         summary.mean_reward_per_step)

    def test_stop_and_resume(self):
        run = self.client.start_run(
            scenario="learn-chase", episodes=100000,
            options={"hidden": "32", "eval-every": "0"})
        self.assertEqual(run.state, "running")
        self.assertRefused(grpc.StatusCode.FAILED_PRECONDITION,
                           self.client.resume_run, run.run_id)
        watch = self.client.watch_run(run.run_id, interval_s=0.05)
        for progress in watch:
            self.assertEqual(progress.state, "running", progress.message)
            if progress.episode > 0:
                break
        watch.close()

        stopped = self.client.stop_run(run.run_id)
        self.assertEqual(stopped.state, "stopped", stopped.message)
        self.assertTrue(stopped.newest_checkpoint)
        self.assertRefused(grpc.StatusCode.FAILED_PRECONDITION,
                           self.client.stop_run, run.run_id)
        resumed = self.client.resume_run(run.run_id)
        self.assertEqual(resumed.state, "running")
        self.assertRefused(grpc.StatusCode.FAILED_PRECONDITION,
                           self.client.delete_run, run.run_id)
        self.assertEqual(self.client.stop_run(run.run_id).state, "stopped")
        self.client.delete_run(run.run_id)
        self.assertRefused(grpc.StatusCode.NOT_FOUND,
                           self.client.get_run, run.run_id)
        self.assertNotIn(run.run_id,
                         [r.run_id for r in self.client.list_runs()])

    def test_bad_requests_are_refused_with_their_codes(self):
        error = self.assertRefused(grpc.StatusCode.INVALID_ARGUMENT,
                                   self.client.start_run,
                                   algorithm="q-learning",
                                   scenario="learn-chase")
        self.assertTrue(error.message.startswith("algorithm"), error.message)
        self.assertEqual(error.rpc, "StartRun")
        self.assertIn("INVALID_ARGUMENT", str(error))

        error = self.assertRefused(grpc.StatusCode.NOT_FOUND,
                                   self.client.get_run, "run-999999")
        self.assertEqual(error.code_name, "NOT_FOUND")
        self.assertRefused(grpc.StatusCode.NOT_FOUND,
                           lambda: list(self.client.watch_run("run-999999")))
        self.assertRefused(grpc.StatusCode.INVALID_ARGUMENT,
                           self.client.evaluate)
        self.assertEqual(self.client.list_runs(), [], "nothing was started")

    def test_upload_demos_in_chunks(self):
        path = os.path.join(self.dir, "some.demos")
        size = 5 * 1024 * 1024 + 123
        with open(path, "wb") as f:
            f.write(os.urandom(size))
        name, stored = self.client.upload_demos(path)
        self.assertEqual((name, stored), ("some.demos", size))
        with open(os.path.join(self.runs, "demos", "some.demos"), "rb") as f:
            with open(path, "rb") as g:
                self.assertEqual(f.read(), g.read())
        self.assertEqual(self.client.upload_demos(path, name="other.demos"),
                         ("other.demos", size))
        self.assertRefused(grpc.StatusCode.INVALID_ARGUMENT,
                           self.client.upload_demos, path, name="../x")


    def test_a_ladder_uploaded_is_named_by_a_run_and_its_level_watched(self):
        error = self.assertRefused(
            grpc.StatusCode.INVALID_ARGUMENT, self.client.upload_curriculum,
            {"levels": [{"start_scale": 7}]}, name="bad.json")
        self.assertIn("levels[0].start_scale", str(error))
        easy = {"levels": [{"capture_radius_m": 10000, "max_gap_deg": "none"}, {}],
                "window": 2, "promote_at": 1, "replay": 0}
        self.assertEqual(self.client.upload_curriculum(easy, name="easy.json"),
                         ("easy.json", 2))
        run = self.client.start_run(
            scenario="learn-chase", episodes=8,
            options={"hidden": "32", "eval-every": "0", "envs": "2",
                     "curriculum": "easy.json"})
        progress = list(self.client.watch_run(run.run_id, interval_s=0.1))
        self.assertEqual(progress[-1].state, "finished", progress[-1].message)
        self.assertEqual(max(p.level for p in progress), 1)


class LearnerTokenTest(LearnerServerTestCase):
    """A bearer token goes with every call."""

    def setUp(self):
        self.token_dir = tempfile.mkdtemp(prefix="auvhunt-py-learner-token-")
        token_file = os.path.join(self.token_dir, "tokens")
        with open(token_file, "w", encoding="utf-8") as f:
            f.write(TOKEN + "\n")
        self.server_flags = ("--auth-token-file", token_file)
        super().setUp()

    def tearDown(self):
        super().tearDown()
        shutil.rmtree(self.token_dir, ignore_errors=True)

    def test_token_is_sent(self):
        self.assertRefused(grpc.StatusCode.UNAUTHENTICATED,
                           self.client.list_runs)
        with LearnerClient(self.address, token="wrong") as stranger:
            self.assertRefused(grpc.StatusCode.UNAUTHENTICATED,
                               stranger.list_runs)
        with LearnerClient(self.address, token=TOKEN) as owner:
            self.assertEqual(owner.list_runs(), [])
            self.assertRefused(grpc.StatusCode.NOT_FOUND,
                               owner.get_run, "run-999999")
            self.assertRefused(
                grpc.StatusCode.NOT_FOUND,
                lambda: list(owner.watch_run("run-999999")))


if __name__ == "__main__":
    unittest.main()
