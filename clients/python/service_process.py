"""Starting and stopping a real service binary for the Python tests.

Both services print ``NAME listening on HOST:PORT`` as their first line.
Their stdout and stderr go to files, so neither the service nor the jobs it
starts ever block on a full pipe.
"""

import os
import re
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
START_TIMEOUT_S = 15.0


class Service:
    """A started service: its process, address and output files."""

    def __init__(self, process, address, stdout_path, stderr_path):
        self.process = process
        self.address = address
        self.stdout_path = stdout_path
        self.stderr_path = stderr_path

    def stderr(self):
        """What the service has written to stderr so far."""
        with open(self.stderr_path, encoding="utf-8", errors="replace") as f:
            return f.read()


def start_service(binary, flags, log_dir=None):
    """Starts ``binary --listen 127.0.0.1:0 *flags`` and waits for its
    first line. Its output goes to files in ``log_dir`` (a new temporary
    folder when None). Returns a :class:`Service`; raises RuntimeError with
    the service's stderr if it does not report its port in time."""
    name = os.path.basename(binary)
    log_dir = log_dir or tempfile.mkdtemp(prefix=name + "-")
    stdout_path = os.path.join(log_dir, name + ".stdout")
    stderr_path = os.path.join(log_dir, name + ".stderr")
    with open(stdout_path, "wb") as out, open(stderr_path, "wb") as err:
        process = subprocess.Popen([binary, "--listen", "127.0.0.1:0", *flags],
                                   stdin=subprocess.DEVNULL, stdout=out,
                                   stderr=err)
    listening = re.compile(r"^" + re.escape(name) +
                           r" listening on (\S+):(\d+)$")
    deadline = time.monotonic() + START_TIMEOUT_S
    line = ""
    while time.monotonic() < deadline:
        with open(stdout_path, encoding="utf-8", errors="replace") as f:
            text = f.read()
        if "\n" in text:
            line = text.split("\n", 1)[0].strip()
            break
        if process.poll() is not None:
            break
        time.sleep(0.02)
    match = listening.match(line)
    if not match:
        if process.poll() is None:
            process.kill()
        process.wait()
        with open(stderr_path, encoding="utf-8", errors="replace") as f:
            raise RuntimeError("%s did not report its port: %r %s"
                               % (name, line, f.read()))
    return Service(process, "%s:%s" % match.groups(), stdout_path,
                   stderr_path)


def stop_service(process, timeout_s):
    """SIGTERM, then SIGKILL if the process has not exited in
    ``timeout_s``."""
    if process.poll() is None:
        process.send_signal(signal.SIGTERM)
        try:
            process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def run_python(code, **env_changes):
    """Runs ``code`` in a fresh Python started in this folder, with the
    environment changed as given (None removes a variable)."""
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")
    for name, value in env_changes.items():
        if value is None:
            env.pop(name, None)
        else:
            env[name] = value
    return subprocess.run([sys.executable, "-c", code], cwd=HERE, env=env,
                          capture_output=True, text=True, timeout=60,
                          check=False)
