"""Tests for auvhunt_plot.py.

Run with Debian's Python (it has matplotlib):
  /usr/bin/python3 -m unittest discover -s /work/main/clients/plot -p 'test_*.py'
"""

import contextlib
import csv
import io
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

sys.dont_write_bytecode = True  # keep the source folder free of __pycache__
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import auvhunt_plot  # noqa: E402

SCRIPT = os.path.join(HERE, "auvhunt_plot.py")
PYTHON = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
MIN_BYTES = 10 * 1024


def synthetic_trajectory(n_hunters=6, frames=50, outcome="capture"):
    """Hunters spiral in on an evader that drifts north-west and sinks."""
    hunters0 = [[50, 55, 65], [150, 100, 100], [400, 200, 90], [400, 400, 50], [430, 330, 130],
                [420, 220, 50], [60, 450, 20], [250, 480, 180]][:n_hunters]
    layout = {
        "name": "unit",
        "volume": {"min": [0, 0, 0], "max": [500, 500, 200]},
        "hunters": [hunters0[0], {"pos": hunters0[1], "heading_deg": 90}] + hunters0[2:],
        "evader": {"start": [350, 55, 65], "goal": [100, 502, 175], "speed_kn": 4},
        "obstacles": [{"rect": [160, 200, 80, 0.3]}, {"rect": [250, 50, 50, 0.5]},
                      {"box": {"min": [60, 300, 40], "max": [110, 340, 160]}}],
        "current": {"speed": 0.5, "direction": [1, 1, 0], "period": 300},
        "capture": {"radius_m": 40, "max_gap_deg": 120, "depth_margin_m": 10},
        "max_steps": 500,
    }
    out = []
    for k in range(frames):
        s = k / (frames - 1)
        ev = [350 - 110 * s, 55 + 180 * s, 65 + 40 * s]
        rows = []
        for i, h in enumerate(hunters0):
            ring = [ev[0] + 30 * math.cos(i * 2 * math.pi / n_hunters),
                    ev[1] + 30 * math.sin(i * 2 * math.pi / n_hunters), ev[2]]
            p = [h[j] + (ring[j] - h[j]) * s ** 0.8 for j in range(3)]
            rows.append(p + [math.atan2(ring[1] - h[1], ring[0] - h[0]), 2.0, 0.1, 0.0])
        out.append({"t": 4 * k, "hunters": rows, "evader": ev, "extra": "ignored"})
    return {"format": "auvhunt.trajectory.v1", "scenario": "training", "seed": 12,
            "outcome": outcome, "steps": 4 * (frames - 1), "layout": layout, "dt": 1.0,
            "frames": out, "end_point": out[-1]["evader"], "writer": {"version": "test"}}


def synthetic_training(episodes=400, good=True):
    rows = []
    for e in range(episodes):
        captured = good and e > 120 and (e * 7919) % 10 < 6
        rows.append({"episode": e,
                     "reward_per_step": -0.5 + (1.2 if good else 0.3) * e / episodes
                     + 0.3 * math.sin(e * 1.7),
                     "steps": 150 + (e * 31) % 120 if captured else 500,
                     "outcome": "capture" if captured else "timeout", "seed": 1000 + e})
    return rows


class PlotTestCase(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory()
        self.tmp = self._tmp.name

    def tearDown(self):
        self._tmp.cleanup()

    def path(self, name):
        return os.path.join(self.tmp, name)

    def write_json(self, name, doc):
        with open(self.path(name), "w", encoding="utf-8") as f:
            json.dump(doc, f)
        return self.path(name)

    def write_csv(self, name, rows):
        with open(self.path(name), "w", newline="", encoding="utf-8") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
        return self.path(name)

    def write_jsonl(self, name, rows):
        with open(self.path(name), "w", encoding="utf-8") as f:
            f.writelines(json.dumps(r) + "\n" for r in rows)
        return self.path(name)

    def run_main(self, *argv):
        """main(argv) in-process; returns (exit status, stderr)."""
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            status = auvhunt_plot.main(list(argv))
        return status, err.getvalue()

    def run_cli(self, *argv):
        env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1", MPLBACKEND="Agg")
        return subprocess.run([PYTHON, SCRIPT, *argv], capture_output=True, text=True, env=env,
                              timeout=120)

    def assert_png(self, path):
        self.assertTrue(os.path.exists(path), path)
        with open(path, "rb") as f:
            self.assertEqual(f.read(8), PNG_SIGNATURE)
        self.assertGreater(os.path.getsize(path), MIN_BYTES)

    def assert_svg(self, path):
        self.assertTrue(os.path.exists(path), path)
        with open(path, encoding="utf-8") as f:
            text = f.read()
        self.assertIn("<svg", text[:2000])
        self.assertTrue(text.rstrip().endswith("</svg>"))
        self.assertGreater(os.path.getsize(path), MIN_BYTES)

    def assert_fails(self, result, *fragments):
        self.assertNotEqual(result.returncode, 0)
        self.assertNotIn("Traceback", result.stderr)
        lines = result.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, result.stderr)
        self.assertTrue(lines[0].startswith("auvhunt_plot: error: "), lines[0])
        for fragment in fragments:
            self.assertIn(fragment, lines[0])


class TrajectoryTest(PlotTestCase):
    def test_png_and_svg_via_cli(self):
        traj = self.write_json("run.json", synthetic_trajectory())
        for out, check in (("run.png", self.assert_png), ("run.svg", self.assert_svg)):
            result = self.run_cli("trajectory", traj, "--out", self.path(out),
                                  "--title", "Trajectories of training scenario")
            self.assertEqual(result.returncode, 0, result.stderr)
            check(self.path(out))

    def test_other_hunter_counts_and_outcomes(self):
        doc = synthetic_trajectory(n_hunters=3, frames=20, outcome="evader_escape")
        del doc["end_point"]  # falls back to the evader's last position
        status, err = self.run_main("trajectory", self.write_json("t3.json", doc),
                                    "--out", self.path("t3.png"))
        self.assertEqual(status, 0, err)
        self.assert_png(self.path("t3.png"))
        doc = synthetic_trajectory(n_hunters=8, frames=2, outcome="timeout")
        status, err = self.run_main("trajectory", self.write_json("t8.json", doc),
                                    "--out", self.path("t8.png"))
        self.assertEqual(status, 0, err)
        self.assert_png(self.path("t8.png"))

    def test_sample_trajectory_renders(self):
        sample = os.path.join(HERE, "sample_trajectory.json")
        with open(sample, encoding="utf-8") as f:
            doc = json.load(f)
        self.assertEqual(doc["format"], "auvhunt.trajectory.v1")
        self.assertTrue(50 <= len(doc["frames"]) <= 70)
        status, err = self.run_main("trajectory", sample, "--out", self.path("sample.png"))
        self.assertEqual(status, 0, err)
        self.assert_png(self.path("sample.png"))

    def test_moving_obstacles_are_tracked(self):
        doc = synthetic_trajectory(frames=5)
        doc["moving_obstacles"] = [0]
        for k, fr in enumerate(doc["frames"]):
            fr["moving_boxes"] = [[100 + k, 100, 0, 120 + k, 120, 200]]
        tr = auvhunt_plot.parse_trajectory(doc)
        self.assertEqual(tr["moving"][0].shape, (5, 6))
        self.assertEqual(tr["moving"][0][4][0], 104.0)
        status, err = self.run_main("trajectory", self.write_json("m.json", doc),
                                    "--out", self.path("m.png"))
        self.assertEqual(status, 0, err)
        self.assert_png(self.path("m.png"))
        del doc["frames"][2]["moving_boxes"]
        self.assert_fails(self.run_cli("trajectory", self.write_json("m2.json", doc),
                                       "--out", self.path("x.png")),
                          "frames[2].moving_boxes", "expected 1 boxes")

    def test_rect_geometry_follows_spec(self):
        layout = auvhunt_plot.parse_layout(
            {"volume": {"min": [0, 0, 0], "max": [500, 500, 200]},
             "obstacles": [{"rect": [160, 200, 80, 0.3]}]})
        lo, hi = layout["obstacles"][0]
        self.assertAlmostEqual(hi[0] - lo[0], 76.63, places=2)  # docs/model.md: W1 is 76.63 x 22.99
        self.assertAlmostEqual(hi[1] - lo[1], 22.99, places=2)
        self.assertAlmostEqual((lo[0] + hi[0]) / 2, 160.0)
        self.assertEqual((lo[2], hi[2]), (0.0, 200.0))  # full depth of the volume

    def test_missing_file(self):
        self.assert_fails(self.run_cli("trajectory", self.path("nope.json"),
                                       "--out", self.path("x.png")), "nope.json", "cannot read")
        self.assertFalse(os.path.exists(self.path("x.png")))

    def test_bad_json(self):
        with open(self.path("bad.json"), "w", encoding="utf-8") as f:
            f.write('{"format": "auvhunt.trajectory.v1", "frames": [')
        self.assert_fails(self.run_cli("trajectory", self.path("bad.json"),
                                       "--out", self.path("x.png")), "bad.json", "bad JSON")

    def test_missing_keys(self):
        doc = synthetic_trajectory(frames=5)
        del doc["frames"]
        self.assert_fails(self.run_cli("trajectory", self.write_json("a.json", doc),
                                       "--out", self.path("x.png")), "missing key 'frames'")
        doc = synthetic_trajectory(frames=5)
        del doc["frames"][3]["evader"]
        self.assert_fails(self.run_cli("trajectory", self.write_json("b.json", doc),
                                       "--out", self.path("x.png")),
                          "frames[3]", "missing key 'evader'")
        doc = synthetic_trajectory(frames=5)
        doc["layout"]["obstacles"][1] = {"rect": [1, 2, "wide", 0.5]}
        status, err = self.run_main("trajectory", self.write_json("c.json", doc),
                                    "--out", self.path("x.png"))
        self.assertEqual(status, 1)
        self.assertIn("layout.obstacles[1].rect[2]", err)

    def test_wrong_format_and_extension(self):
        doc = synthetic_trajectory(frames=5)
        doc["format"] = "something.else"
        status, err = self.run_main("trajectory", self.write_json("f.json", doc),
                                    "--out", self.path("x.png"))
        self.assertEqual(status, 1)
        self.assertIn("format", err)
        status, err = self.run_main("trajectory", self.write_json("g.json", synthetic_trajectory()),
                                    "--out", self.path("x.bogus"))
        self.assertEqual(status, 1)
        self.assertIn("unsupported extension", err)


class TrainingTest(PlotTestCase):
    def test_csv_png_and_svg(self):
        log = self.write_csv("s4ac.csv", synthetic_training())
        result = self.run_cli("training", log, "--out", self.path("train.png"))
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assert_png(self.path("train.png"))
        status, err = self.run_main("training", log, "--out", self.path("train.svg"))
        self.assertEqual(status, 0, err)
        self.assert_svg(self.path("train.svg"))

    def test_overlay_and_separate(self):
        a = self.write_csv("a.csv", synthetic_training())
        b = self.write_jsonl("b.jsonl", synthetic_training(good=False))
        for extra in ([], ["--separate", "--window", "20", "--title", "Fig. 9"]):
            status, err = self.run_main("training", a, b, "--labels", "S4AC", "SAC",
                                        "--out", self.path("cmp.png"), *extra)
            self.assertEqual(status, 0, err)
            self.assert_png(self.path("cmp.png"))

    def test_curriculum_level_panel(self):
        rows = synthetic_training(60)
        for i, r in enumerate(rows):
            r["level"] = min(i // 20, 2)
            if r.get("outcome") == "capture" and r["level"] < 2:
                r["outcome"] = "level_capture"
        log = self.write_csv("curriculum.csv", rows)
        run = auvhunt_plot.load_training(log)
        self.assertEqual(list(run["level"][:3]), [0, 0, 0])
        # A capture at an easier level is a success at its level, never a full-task capture.
        easier = run["level"] < 2
        self.assertFalse(run["capture"][easier].any())
        self.assertTrue((run["level_success"] >= run["capture"]).all())
        status, err = self.run_main("training", log, "--out", self.path("levels.png"))
        self.assertEqual(status, 0, err)
        self.assert_png(self.path("levels.png"))

    def test_a_run_folder_is_named_by_its_folder_and_what_it_trained(self):
        run = self.path("mappo-run-s1")
        os.makedirs(os.path.join(run, "checkpoints", "ckpt-000060"))
        log = os.path.join(run, "metrics.csv")
        with open(log, "w", newline="") as f:
            rows = synthetic_training(60)
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
        self.assertEqual(auvhunt_plot._run_label(log), "mappo-run-s1")
        self.assertIsNone(auvhunt_plot.describe_run(log))  # no checkpoint yet
        with open(os.path.join(run, "latest"), "w") as f:
            f.write("ckpt-000060\n")
        with open(os.path.join(run, "checkpoints", "ckpt-000060", "state.json"), "w") as f:
            json.dump({"algorithm": "mappo", "scenario": "training",
                       "predictor": "dead_reckoning", "curriculum": {"name": "capture"}}, f)
        self.assertEqual(auvhunt_plot.describe_run(log),
                         "mappo on training, predictor dead_reckoning, curriculum capture")
        self.assertEqual(auvhunt_plot._run_label(self.path("s4ac.csv")), "s4ac")
        status, err = self.run_main("training", log, "--out", self.path("run.png"))
        self.assertEqual(status, 0, err)
        self.assert_png(self.path("run.png"))

    def test_outcome_is_optional(self):
        rows = [{k: v for k, v in r.items() if k != "outcome"} for r in synthetic_training(50)]
        status, err = self.run_main("training", self.write_jsonl("n.jsonl", rows),
                                    "--out", self.path("n.png"))
        self.assertEqual(status, 0, err)
        self.assert_png(self.path("n.png"))

    def test_sweep(self):
        path = self.path("sweep.csv")
        with open(path, "w", encoding="utf-8") as f:
            f.write("slot,delay,seed,success\n")
            for slot, base in (("hold", 80.0), ("mlp", 85.0)):
                for delay in (1, 2, 4, 8):
                    for seed in (1, 2):
                        f.write(f"{slot},{delay},{seed},{max(0.0, base - 9 * delay + seed)}\n")
        status, err = self.run_main("sweep", path, "--out", self.path("sweep.png"))
        self.assertEqual(status, 0, err)
        self.assert_png(self.path("sweep.png"))
        slots = auvhunt_plot.load_sweep(path)
        self.assertEqual(sorted(slots), ["hold", "mlp"])
        self.assertEqual(len(slots["hold"]), 8)

    def test_sweep_bad_rows(self):
        path = self.path("bad_sweep.csv")
        with open(path, "w", encoding="utf-8") as f:
            f.write("slot,delay,seed,success\nhold,2,1,140\n")
        self.assert_fails(self.run_cli("sweep", path, "--out", self.path("x.png")),
                          "bad_sweep.csv:2", "percentage")
        with open(path, "w", encoding="utf-8") as f:
            f.write("slot,delay,success\nhold,2,40\n")
        self.assert_fails(self.run_cli("sweep", path, "--out", self.path("x.png")),
                          "missing column 'seed'")

    def test_moving_average(self):
        ma = auvhunt_plot.moving_average([1, 2, 3, 4, 5], 2)
        self.assertEqual(list(ma), [1.0, 1.5, 2.5, 3.5, 4.5])

    def test_missing_file(self):
        self.assert_fails(self.run_cli("training", self.path("none.csv"),
                                       "--out", self.path("x.png")), "none.csv", "cannot read")

    def test_bad_json_line(self):
        path = self.path("bad.jsonl")
        with open(path, "w", encoding="utf-8") as f:
            f.write('{"episode": 0, "reward_per_step": 0.1, "steps": 500}\n{"episode": 1,\n')
        self.assert_fails(self.run_cli("training", path, "--out", self.path("x.png")),
                          "bad.jsonl:2", "bad JSON")

    def test_missing_keys(self):
        rows = synthetic_training(10)
        del rows[4]["steps"]
        self.assert_fails(self.run_cli("training", self.write_jsonl("m.jsonl", rows),
                                       "--out", self.path("x.png")),
                          "m.jsonl:5", "missing key 'steps'")
        rows = [{k: v for k, v in r.items() if k != "reward_per_step"}
                for r in synthetic_training(10)]
        self.assert_fails(self.run_cli("training", self.write_csv("m.csv", rows),
                                       "--out", self.path("x.png")),
                          "missing column 'reward_per_step'")

    def test_bad_labels(self):
        log = self.write_csv("a.csv", synthetic_training(10))
        status, err = self.run_main("training", log, log, "--labels", "only-one",
                                    "--out", self.path("x.png"))
        self.assertEqual(status, 1)
        self.assertIn("--labels", err)


class MilestonesTest(PlotTestCase):
    def rows(self, shares):
        return [{"episode": 100 * (k + 1), "success": s, "low": 0, "high": 1, "mean_steps": 200,
                 "mean_reward_per_step": 0} for k, s in enumerate(shares)]

    def test_draws_runs_and_references(self):
        a = self.write_csv("a.csv", self.rows([0.0, 0.1, 0.25]))
        b = self.write_csv("b.csv", self.rows([0.0, 0.05]))
        out = self.path("m.png")
        status, err = self.run_main("milestones", a, b, "--labels", "s1", "s2", "--reference",
                                    "scripted=94.7", "--out", out)
        self.assertEqual(status, 0, err)
        self.assert_png(out)
        self.assertEqual(auvhunt_plot.load_milestones(a), [(100, 0.0), (200, 10.0), (300, 25.0)])

    def test_bad_input_is_one_clear_line(self):
        bad = self.write_csv("bad.csv", self.rows([1.5]))
        result = self.run_cli("milestones", bad, "--out", self.path("x.png"))
        self.assert_fails(result, "success must be a share in [0, 1]")
        good = self.write_csv("good.csv", self.rows([0.5]))
        result = self.run_cli("milestones", good, "--reference", "scripted", "--out",
                              self.path("x.png"))
        self.assert_fails(result, "--reference", "NAME=PERCENT")
        self.assertFalse(os.path.exists(self.path("x.png")))


class ReachTest(PlotTestCase):
    def episodes(self, name, rows):
        path = self.path(name)
        with open(path, "w") as f:
            for layout, ratio, outcome in rows:
                f.write(json.dumps({"episode": 0, "layout": layout, "reach_ratio": ratio,
                                    "outcome": outcome, "steps": 100}) + "\n")
        return path

    def test_one_dot_per_layout(self):
        a = self.episodes("a.jsonl", [("g1", 0.31, "capture"), ("g1", 0.31, "evader_escape"),
                                      ("g2", 0.42, "capture"), ("g2", 0.42, "capture")])
        b = self.episodes("b.jsonl", [("g1", 0.31, "timeout"), ("g2", 0.42, "capture")])
        out = self.path("r.png")
        status, err = self.run_main("reach", a, b, "--labels", "scripted", "learned",
                                    "--out", out)
        self.assertEqual(status, 0, err)
        self.assert_png(out)
        self.assertEqual(auvhunt_plot.load_reach(a), [(0.31, 50.0, 2), (0.42, 100.0, 2)])

    def test_bad_input_is_one_clear_line(self):
        bad = self.path("bad.jsonl")
        with open(bad, "w") as f:
            f.write(json.dumps({"layout": "g1", "outcome": "capture"}) + "\n")
        result = self.run_cli("reach", bad, "--out", self.path("x.png"))
        self.assert_fails(result, "reach_ratio")
        self.assertFalse(os.path.exists(self.path("x.png")))


class CompareTest(PlotTestCase):
    def write_compare(self, protocol="frozen"):
        """A two-method, two-scenario `auvhunt compare` folder."""
        folder = self.path("cmp")
        os.makedirs(os.path.join(folder, "cells"))
        rows = []
        for method, description in (("scripted", "scripted"),
                                     ("run-s1", "run-s1/ckpt (s4ac trained on training)")):
            for k, scenario in enumerate(("test-a", "test-a-current")):
                steps = [120 + 10 * i + k for i in range(5)]
                outcomes = ["capture"] * 4 + ["timeout"]
                self.write_json(f"cmp/cells/{method}__{scenario}.json", {
                    "method": method, "label": method, "scenario": scenario,
                    "scenario_name": scenario, "protocol": protocol,
                    "description": description, "wall_s": 0.1,
                    "episodes": [{"episode": i, "outcome": o, "steps": n}
                                 for i, (o, n) in enumerate(zip(outcomes, steps))]})
                rows.append({"method": method, "scenario": scenario, "protocol": protocol,
                             "success": 0.8, "low": 0.38, "high": 0.96})
        with open(os.path.join(folder, "table.csv"), "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
        return folder

    def test_success_and_steps_figures(self):
        for protocol in ("frozen", "finetune"):
            folder = self.write_compare(protocol)
            status, err = self.run_main("compare", folder)
            self.assertEqual(status, 0, err)
            self.assert_png(os.path.join(folder, "success.png"))
            self.assert_png(os.path.join(folder, "steps.png"))
            rows, steps, algorithms = auvhunt_plot.load_compare(folder)
            self.assertEqual(len(rows), 4)
            self.assertEqual(steps[("scripted", "test-a")], [120, 130, 140, 150])
            self.assertEqual(algorithms, {"scripted": None, "run-s1": "s4ac"})
            self._tmp.cleanup()
            os.makedirs(self.tmp)

    def test_recorded_trajectories_get_figures(self):
        folder = self.write_compare("finetune")
        os.makedirs(os.path.join(folder, "trajectories"))
        shutil.copy(os.path.join(HERE, "sample_trajectory.json"),
                    os.path.join(folder, "trajectories", "run-s1__test-a.json"))
        status, err = self.run_main("compare", folder)
        self.assertEqual(status, 0, err)
        self.assert_png(os.path.join(folder, "trajectories", "run-s1__test-a.png"))
        self.assertEqual(sorted(os.listdir(os.path.join(folder, "trajectories"))),
                         ["run-s1__test-a.json", "run-s1__test-a.png"])
        # A figure newer than its trajectory is kept, not drawn again.
        self.assertEqual(auvhunt_plot.plot_compare_trajectories(folder), 0)

    def test_a_folder_without_table_is_one_clear_line(self):
        result = self.run_cli("compare", self.tmp)
        self.assert_fails(result, "table.csv")


class CliTest(PlotTestCase):
    def test_help(self):
        for argv in (["--help"], ["trajectory", "--help"], ["training", "--help"]):
            result = self.run_cli(*argv)
            self.assertEqual(result.returncode, 0, result.stderr)
            self.assertIn("usage:", result.stdout)

    def test_no_command_is_usage_error(self):
        result = self.run_cli()
        self.assertEqual(result.returncode, 2)
        self.assertNotIn("Traceback", result.stderr)


if __name__ == "__main__":
    unittest.main()
