"""What the contract tests share: a real auvhunt-world per test class.

The contract tests check the ``auvhunt`` package that ``import auvhunt``
finds first: the installed one when run with an installed package's Python
(``package_test.py`` does), else the source tree's (this folder's parent is
appended to ``sys.path``, after the installed packages, for it and for
``service_process``).

The server binary is ``$AUVHUNT_WORLD_BIN`` (default
``/work/dev/build/bin/auvhunt-world``); the tests are skipped if it does
not exist.
"""

import os
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
PARENT = os.path.dirname(HERE)
if PARENT not in sys.path:
    sys.path.append(PARENT)

import auvhunt  # noqa: E402  (after the path is set up)
from service_process import start_service, stop_service  # noqa: E402

WORLD_BIN = os.environ.get("AUVHUNT_WORLD_BIN",
                           "/work/dev/build/bin/auvhunt-world")
STOP_TIMEOUT_S = 10.0


@unittest.skipUnless(os.path.isfile(WORLD_BIN),
                     "auvhunt-world not built at %s" % WORLD_BIN)
class WorldServerCase(unittest.TestCase):
    """Starts one auvhunt-world for the test class on a free port; every
    env a test makes with :meth:`make_env` is closed after it."""

    @classmethod
    def setUpClass(cls):
        cls.service = start_service(WORLD_BIN, [])
        cls.address = cls.service.address

    @classmethod
    def tearDownClass(cls):
        stop_service(cls.service.process, STOP_TIMEOUT_S)

    def setUp(self):
        self._envs = []

    def tearDown(self):
        for env in self._envs:
            env.close()

    def make_env(self, **kwargs):
        """An ``auvhunt.VectorEnv`` on the class's server."""
        env = auvhunt.VectorEnv(self.address, **kwargs)
        self._envs.append(env)
        return env
