"""Tests of ``auvhunt.spaces``: the package's own Box (used when Gymnasium
is not importable) and the choice between it and Gymnasium's."""

import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

from auvhunt import spaces

HERE = os.path.dirname(os.path.abspath(__file__))


class BoxTest(unittest.TestCase):
    """The attributes and methods Gymnasium's Box has, for float boxes."""

    def test_bounds_broadcast_to_the_shape(self):
        box = spaces.Box(-1.0, np.array([1.0, 2.0, 3.0]), shape=(2, 3))
        self.assertEqual(box.shape, (2, 3))
        self.assertEqual(box.dtype, np.float32)
        self.assertEqual(box.low.shape, (2, 3))
        np.testing.assert_array_equal(box.high[1], [1.0, 2.0, 3.0])
        self.assertEqual(box.low.dtype, np.float32)
        self.assertTrue(box.is_bounded())
        with self.assertRaises(ValueError):
            spaces.Box(1.0, 0.0, shape=(2,))
        with self.assertRaises(ValueError):
            spaces.Box(0, 1, shape=(2,), dtype=np.int64)

    def test_contains(self):
        box = spaces.Box(np.zeros(3), np.ones(3))
        self.assertTrue(box.contains(np.array([0.0, 0.5, 1.0], np.float32)))
        self.assertIn(np.array([0.2, 0.2, 0.2], np.float32), box)
        self.assertTrue(box.contains([0.1, 0.2, 0.3]))
        self.assertFalse(box.contains(np.array([0.0, 0.5, 1.01], np.float32)))
        self.assertFalse(box.contains(np.array([-0.01, 0.5, 1.0])))
        self.assertFalse(box.contains(np.zeros((1, 3), np.float32)))
        self.assertFalse(box.contains(np.zeros(3, np.complex64)))
        self.assertFalse(box.contains("abc"))

    def test_sample_and_seed(self):
        box = spaces.Box(-np.ones((4, 3)), np.ones((4, 3)))
        self.assertEqual(box.seed(5), [5])
        first = box.sample()
        self.assertEqual((first.shape, first.dtype), ((4, 3), np.float32))
        self.assertTrue(box.contains(first))
        box.seed(5)
        np.testing.assert_array_equal(box.sample(), first)
        self.assertFalse(np.array_equal(box.sample(), first))
        draws = np.stack([box.sample() for _ in range(2000)])
        self.assertLess(abs(draws.mean()), 0.05)
        self.assertGreater(draws.std(), 0.5)  # uniform on [-1, 1]: 0.577
        seeded = box.seed()
        self.assertEqual(len(seeded), 1)
        self.assertIsInstance(seeded[0], int)

    def test_unbounded_numbers_are_sampled_too(self):
        box = spaces.Box(np.array([-np.inf, 0.0, -np.inf, 2.0]),
                         np.array([np.inf, np.inf, 0.0, 3.0]), seed=1)
        self.assertFalse(box.is_bounded())
        self.assertFalse(box.is_bounded("above"))
        self.assertFalse(box.is_bounded("below"))
        for _ in range(100):
            x = box.sample()
            self.assertTrue(np.all(np.isfinite(x)))
            self.assertTrue(box.contains(x))
        with self.assertRaises(ValueError):
            box.is_bounded("sideways")

    def test_batch_box_stacks_the_bounds(self):
        single = spaces.Box(np.array([0.0, -2.0]), np.array([1.0, 2.0]))
        batched = spaces.batch_box(single, 3)
        self.assertEqual(batched.shape, (3, 2))
        for k in range(3):
            np.testing.assert_array_equal(batched.low[k], single.low)
            np.testing.assert_array_equal(batched.high[k], single.high)
        self.assertEqual(spaces.box([0.0, -2.0], [1.0, 2.0]), single)


class GymnasiumChoiceTest(unittest.TestCase):
    """``box`` makes Gymnasium's Box when ``gymnasium`` is importable."""

    def test_gymnasiums_box_when_importable(self):
        if spaces.gymnasium_box_class() is not None:
            self.assertEqual(type(spaces.box([0.0], [1.0])).__module__,
                             "gymnasium.spaces.box")
            return
        # Gymnasium is not installed here: a stand-in package of that name
        # records how the Box is made.
        root = tempfile.mkdtemp(prefix="auvhunt-gymnasium-")
        self.addCleanup(shutil.rmtree, root)
        os.makedirs(os.path.join(root, "gymnasium"))
        with open(os.path.join(root, "gymnasium", "__init__.py"), "w",
                  encoding="utf-8"):
            pass
        with open(os.path.join(root, "gymnasium", "spaces.py"), "w",
                  encoding="utf-8") as f:
            f.write("class Box:\n"
                    "    def __init__(self, low, high, shape=None, "
                    "dtype=None, seed=None):\n"
                    "        self.low, self.high, self.dtype = low, high, "
                    "dtype\n"
                    "        self.shape = low.shape\n")
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([root, HERE]),
                   PYTHONDONTWRITEBYTECODE="1")
        done = subprocess.run(
            [sys.executable, "-c",
             "import numpy as np\n"
             "from auvhunt import spaces\n"
             "b = spaces.batch_box(spaces.box([0.0, -1.0], [1.0, 1.0]), 4)\n"
             "print(type(b).__module__, b.shape, b.low.dtype, b.dtype.__name__)\n"
             "print(b.high.tolist()[3])\n"],
            cwd=root, env=env, capture_output=True, text=True, timeout=60,
            check=False)
        self.assertEqual(done.returncode, 0, done.stderr)
        self.assertEqual(done.stdout.splitlines(),
                         ["gymnasium.spaces (4, 2) float32 float32",
                          "[1.0, 1.0]"])


if __name__ == "__main__":
    unittest.main()
