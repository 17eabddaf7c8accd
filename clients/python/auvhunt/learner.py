"""``LearnerClient``, a thin client of one ``auvhunt-learner`` server.

It wraps the gRPC stub of ``auvhunt.v1.LearnerService``
(``proto/auvhunt/v1/learner.proto``, docs/learner_service.md): training runs
and evaluations as jobs on the server. Replies are plain dataclasses
(:class:`~auvhunt.runs.RunInfo`, :class:`~auvhunt.runs.RunProgress`,
:class:`~auvhunt.runs.EvaluationSummary`, ``auvhunt.runs``), streams come
back as iterators, and every gRPC error is re-raised as a
:class:`LearnerError` carrying the status code and the server's message.
"""

import json
import os

import grpc

from .errors import ServiceError
from .runs import EvaluateProgress, RunInfo, RunProgress
from .stubs import load_learner_stubs

__all__ = [
    "DEFAULT_LEARNER_ADDRESS",
    "UPLOAD_CHUNK_BYTES",
    "LearnerClient",
    "LearnerError",
]

DEFAULT_LEARNER_ADDRESS = "127.0.0.1:50052"

# Bytes per UploadDemos chunk.
UPLOAD_CHUNK_BYTES = 2 * 1024 * 1024


class LearnerError(ServiceError):
    """A request the learner service (or the client, before sending)
    refused.

    Attributes:
        code: the ``grpc.StatusCode`` (e.g. ``INVALID_ARGUMENT``,
            ``NOT_FOUND``, ``FAILED_PRECONDITION``, ``RESOURCE_EXHAUSTED``,
            ``UNAVAILABLE``).
        message: the server's message; it names the offending field, e.g.
            ``"algorithm: ..."`` or ``"options[critic]: ..."``.
        rpc: the name of the call that failed, or None.
    """


def _layout_text(layout_json):
    """Layout JSON text from text or a dict/list."""
    if layout_json is None or isinstance(layout_json, str):
        return layout_json
    return json.dumps(layout_json)


def _option_value(value):
    """An ``options`` value as the flag's text: None or True for a flag
    without a value (``""``), anything else as ``str(value)``."""
    if value is None or value is True:
        return ""
    return str(value)


class _Mapped:
    """An iterator of ``convert(message)`` over a stream of messages, with
    the stream's ``close`` (which ends the call)."""

    def __init__(self, stream, convert):
        self._stream = stream
        self._convert = convert

    def __iter__(self):
        return self

    def __next__(self):
        return self._convert(next(self._stream))

    def close(self):
        """Ends the stream (the call is cancelled)."""
        self._stream.close()


class LearnerClient:
    """Blocking client of one ``auvhunt-learner`` server.

    Args:
        address: ``host:port`` of the server.
        token: the bearer token sent with every call (a server started with
            ``--auth-token-file``), or None.
        timeout: deadline of each unary call in seconds (None: no deadline;
            StartRun checks the run's setup and StopRun waits for the run's
            checkpoint, which may take a while). The streams (watch_run,
            evaluate, upload_demos) have no deadline.
        max_message_mb: largest reply accepted and request sent (the
            server's default limit is 256 MiB; export_policy's files come in
            one reply).

    Every method raises :class:`LearnerError` if the server refuses the call
    (a refused request changes no state on the server). Usable as a context
    manager; :meth:`close` closes the channel.
    """

    def __init__(self, address=DEFAULT_LEARNER_ADDRESS, token=None,
                 timeout=None, max_message_mb=256):
        self._pb, pb_grpc = load_learner_stubs()
        self.address = address
        self.timeout = timeout
        self._metadata = None
        if token is not None:
            token = str(token).strip()
            if not token:
                raise ValueError("token: empty")
            self._metadata = (("authorization", "Bearer " + token),)
        size = int(max_message_mb) * 1024 * 1024
        options = [
            ("grpc.max_receive_message_length", size),
            ("grpc.max_send_message_length", size),
        ]
        self._channel = grpc.insecure_channel(address, options=options)
        self._stub = pb_grpc.LearnerServiceStub(self._channel)

    # -- plumbing -----------------------------------------------------------

    def _error(self, error, rpc):
        """A ``grpc.RpcError`` as a :class:`LearnerError`."""
        return LearnerError.from_rpc_error(error, rpc, self.address)

    def _call(self, rpc, request):
        """A unary call."""
        try:
            return getattr(self._stub, rpc)(request, timeout=self.timeout,
                                            metadata=self._metadata)
        except grpc.RpcError as error:
            raise self._error(error, rpc) from None

    def _stream(self, rpc, request):
        """A server-streaming call: yields its messages; cancelled if the
        caller stops iterating early."""
        call = getattr(self._stub, rpc)(request, metadata=self._metadata)
        try:
            for message in call:
                yield message
        except grpc.RpcError as error:
            raise self._error(error, rpc) from None
        finally:
            call.cancel()

    def close(self):
        """Closes the channel."""
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def wait_ready(self, timeout=10.0):
        """Blocks until the channel is connected; raises LearnerError
        (UNAVAILABLE) after ``timeout`` seconds."""
        try:
            grpc.channel_ready_future(self._channel).result(timeout=timeout)
        except grpc.FutureTimeoutError:
            raise LearnerError(grpc.StatusCode.UNAVAILABLE,
                               "no server at %s within %.1f s"
                               % (self.address, timeout)) from None

    # -- RPCs -----------------------------------------------------------------

    def start_run(self, algorithm="sac", scenario=None, layout_json=None,
                  preset=None, seed=0, episodes=0, demos=None, options=None):
        """Sets a run up as ``auvhunt train --check`` would and starts it.

        Args:
            algorithm: ``"sac"``, ``"sac-oracle"``, ``"s4ac"``,
                ``"maddpg"`` or ``"mappo"``.
            scenario: a shipped scenario name or ``"gen:SEED:COUNT"``, or
            layout_json: a layout as JSON text or a dict (exactly one of the
                two).
            preset: the training preset (None: the server's, cpu-budget).
            seed: the run's seed (0: the server's default, 1).
            episodes: training episodes (0: the preset's).
            demos: the name of a file sent with :meth:`upload_demos`.
            options: any other flag of ``auvhunt train`` by its name
                without dashes, e.g. ``{"critic": "central", "hidden": 64}``;
                a value of None or True is a flag without a value.

        Returns:
            The run's :class:`~auvhunt.runs.RunInfo` (``run_id``,
            ``state``, ...).
        """
        request = self._pb.StartRunRequest(
            algorithm=algorithm or "", scenario=scenario or "",
            layout_json=_layout_text(layout_json) or "", preset=preset or "",
            seed=int(seed), episodes=int(episodes), demos=demos or "")
        for key, value in (options or {}).items():
            request.options[str(key)] = _option_value(value)
        return RunInfo.from_message(self._call("StartRun", request))

    def watch_run(self, run_id, interval_s=1.0):
        """The run's progress every ``interval_s`` seconds (in [0.05, 60])
        until it ends: an iterator of :class:`~auvhunt.runs.RunProgress`,
        the last one with the final state. Stopping the iteration early
        ends the watch (not the run)."""
        stream = self._stream("WatchRun", self._pb.WatchRunRequest(
            run_id=run_id, interval_s=float(interval_s)))
        return _Mapped(stream, RunProgress.from_message)

    def get_run(self, run_id):
        """A run's :class:`~auvhunt.runs.RunInfo` (NOT_FOUND if there is
        none by that id)."""
        return RunInfo.from_message(
            self._call("GetRun", self._pb.GetRunRequest(run_id=run_id)))

    def list_runs(self):
        """Every run in the server's ``--runs`` folder (also those of earlier
        processes of the service): a list of
        :class:`~auvhunt.runs.RunInfo`."""
        reply = self._call("ListRuns", self._pb.ListRunsRequest())
        return [RunInfo.from_message(run) for run in reply.runs]

    def stop_run(self, run_id):
        """Checkpoints, then stops a running run; returns its
        :class:`~auvhunt.runs.RunInfo` (state ``"stopped"``, resumable)."""
        return RunInfo.from_message(
            self._call("StopRun", self._pb.StopRunRequest(run_id=run_id)))

    def resume_run(self, run_id):
        """Continues a stopped, interrupted or failed run from its newest
        checkpoint; returns its :class:`~auvhunt.runs.RunInfo`."""
        return RunInfo.from_message(self._call(
            "ResumeRun", self._pb.ResumeRunRequest(run_id=run_id)))

    def delete_run(self, run_id):
        """Removes a run that is not running, its record and its files on
        the service (``FAILED_PRECONDITION`` while it runs)."""
        self._call("DeleteRun", self._pb.DeleteRunRequest(run_id=run_id))

    def evaluate(self, run_id=None, actors_dir=None, scenario="test-a",
                 protocol="frozen", episodes=1000, on_progress=None):
        """Evaluates a run's actors, or exported actors, under a protocol.

        Args:
            run_id: the run whose newest checkpoint is evaluated, or
            actors_dir: a local folder holding ``actors.json``,
                ``actors.bin`` and ``state.json`` (as :meth:`export_policy`
                writes them; frozen protocol only). Exactly one of the two.
            scenario: a shipped scenario name or ``"gen:SEED:COUNT"``.
            protocol: ``"frozen"`` or ``"finetune"``.
            episodes: evaluation episodes.
            on_progress: called with every
                :class:`~auvhunt.runs.EvaluateProgress` (``episodes_done``
                of ``episodes``; the last one with the summary) as it
                arrives.

        Returns:
            The :class:`~auvhunt.runs.EvaluationSummary`: what ``auvhunt
            eval`` prints (``success`` with its Wilson interval,
            ``outcomes``, ``table``, ...).
        """
        if (run_id is None) == (actors_dir is None):
            raise LearnerError(grpc.StatusCode.INVALID_ARGUMENT,
                               "run_id or actors_dir: give exactly one",
                               "Evaluate")
        request = self._pb.EvaluateRequest(
            scenario=scenario or "", protocol=protocol or "",
            episodes=int(episodes))
        if run_id is not None:
            request.run_id = run_id
        else:
            contents = {}
            for name in ("actors.json", "actors.bin", "state.json"):
                path = os.path.join(actors_dir, name)
                try:
                    with open(path, "rb") as f:
                        contents[name] = f.read()
                except OSError as error:
                    raise LearnerError(grpc.StatusCode.INVALID_ARGUMENT,
                                       "actors_dir: %s: %s"
                                       % (path, error.strerror or error),
                                       "Evaluate") from None
            request.actors.actors_json = contents["actors.json"]
            request.actors.actors_bin = contents["actors.bin"]
            request.actors.state_json = contents["state.json"]
        summary = None
        for message in self._stream("Evaluate", request):
            progress = EvaluateProgress.from_message(message)
            if progress.summary is not None:
                summary = progress.summary
            if on_progress is not None:
                on_progress(progress)
        if summary is None:
            raise LearnerError(grpc.StatusCode.INTERNAL,
                               "the server's stream ended without a summary",
                               "Evaluate")
        return summary

    def export_policy(self, run_id, out_dir):
        """Writes the run's exported policy (its newest checkpoint's
        ``actors.json``, ``actors.bin``, ``state.json`` and, with a learned
        predictor, that predictor's files) into ``out_dir``, created if
        needed. Each file is written under its base name only, inside
        ``out_dir``.

        Returns:
            The paths of the files written, in the server's order.
        """
        reply = self._call("ExportPolicy",
                           self._pb.ExportPolicyRequest(run_id=run_id))
        names = []
        for policy_file in reply.files:
            name = os.path.basename(policy_file.name.replace("\\", "/"))
            if name in ("", ".", ".."):
                raise LearnerError(grpc.StatusCode.INTERNAL,
                                   "files: not a file name: %r"
                                   % policy_file.name, "ExportPolicy")
            names.append(name)
        os.makedirs(out_dir, exist_ok=True)
        written = []
        for name, policy_file in zip(names, reply.files):
            path = os.path.join(out_dir, name)
            with open(path, "wb") as f:
                f.write(policy_file.content)
            written.append(path)
        return written

    def upload_demos(self, path, name=None):
        """Sends a demonstration file (``auvhunt demos --out``) to the
        server's ``demos/`` folder, in chunks of 2 MiB; a run names it in
        :meth:`start_run`'s ``demos``.

        Args:
            path: the local file.
            name: its name on the server (``[A-Za-z0-9._-]+``; default: the
                file's base name).

        Returns:
            ``(name, bytes)`` as the server stored it.
        """
        if name is None:
            name = os.path.basename(path)
        try:
            source = open(path, "rb")
        except OSError as error:
            raise LearnerError(grpc.StatusCode.INVALID_ARGUMENT,
                               "path: %s: %s" % (path, error.strerror or error),
                               "UploadDemos") from None

        def chunks():
            data = source.read(UPLOAD_CHUNK_BYTES)
            yield self._pb.UploadDemosChunk(name=name, data=data)
            while True:
                data = source.read(UPLOAD_CHUNK_BYTES)
                if not data:
                    return
                yield self._pb.UploadDemosChunk(data=data)

        with source:
            try:
                reply = self._stub.UploadDemos(chunks(),
                                               metadata=self._metadata)
            except grpc.RpcError as error:
                raise self._error(error, "UploadDemos") from None
        return reply.name, reply.bytes

    def upload_curriculum(self, ladder, name=None):
        """Sends a capture-curriculum ladder (the JSON ``auvhunt train
        --curriculum FILE`` reads, docs/learner.md#curriculum) to the server,
        which checks it and stores it in its ``curricula/`` folder; a run
        names it with ``options={"curriculum": name}`` in :meth:`start_run`
        (``"capture"`` is the default ladder and needs no upload).

        Args:
            ladder: a path to the ladder file, or the ladder as a dict.
            name: its name on the server (``[A-Za-z0-9._-]+``; default: the
                file's base name; required for a dict).

        Returns:
            ``(name, levels)``: the stored name and the ladder's number of
            levels. A bad ladder raises LearnerError INVALID_ARGUMENT naming
            its field (``ladder_json: levels[1].start_scale: ...``).
        """
        if isinstance(ladder, dict):
            if name is None:
                raise LearnerError(grpc.StatusCode.INVALID_ARGUMENT,
                                   "name: needed for a ladder given as a dict",
                                   "UploadCurriculum")
            text = json.dumps(ladder)
        else:
            if name is None:
                name = os.path.basename(ladder)
            try:
                with open(ladder, "r", encoding="utf-8") as f:
                    text = f.read()
            except OSError as error:
                raise LearnerError(grpc.StatusCode.INVALID_ARGUMENT,
                                   "ladder: %s: %s" % (ladder, error.strerror or error),
                                   "UploadCurriculum") from None
        reply = self._call("UploadCurriculum",
                           self._pb.UploadCurriculumRequest(name=name, ladder_json=text))
        return reply.name, reply.levels
