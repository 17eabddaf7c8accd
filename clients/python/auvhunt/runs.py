"""Plain records of the learner service's replies.

:class:`~auvhunt.learner.LearnerClient` returns these dataclasses instead of
the proto's messages (``Run``, ``RunProgress``, ``EvaluationSummary``,
``EvaluateProgress`` of proto/auvhunt/v1/learner.proto): run states as names
(``"running"``, ``"finished"``, ...), maps as dicts, lists as lists.
"""

import dataclasses
from typing import Dict, List, Optional

from .stubs import load_learner_stubs

__all__ = ["EvaluateProgress", "EvaluationSummary", "RunInfo", "RunProgress",
           "run_state_name"]


def run_state_name(value):
    """The name of a ``RunState`` value: ``"running"``, ``"finished"``
    (reached its budget), ``"stopped"`` (resumable), ``"failed"`` (its
    message says why), ``"interrupted"`` (the service ended while it ran)
    or ``"unspecified"``."""
    learner_pb2, _ = load_learner_stubs()
    try:
        name = learner_pb2.RunState.Name(value)
    except ValueError:
        return "state_%d" % value
    return name[len("RUN_STATE_"):].lower()


def _fields(cls, message, **converted):
    """The dataclass ``cls`` from the proto ``message``: every field of
    ``cls`` read from the message field of the same name, unless given in
    ``converted``."""
    values = {}
    for field in dataclasses.fields(cls):
        if field.name in converted:
            values[field.name] = converted[field.name]
        else:
            values[field.name] = getattr(message, field.name)
    return cls(**values)


@dataclasses.dataclass(frozen=True)
class RunInfo:
    """A training run on the learner service.

    Attributes:
        run_id: its id (``"run-000001"``).
        state: the state's name (:func:`run_state_name`).
        message: why it failed or stopped (the last line of its log).
        algorithm, scenario: what it trains, and where.
        episodes: finished training episodes.
        episodes_target: its budget in episodes (0 for MAPPO, which counts
            env-steps).
        env_steps_target: MAPPO's budget in env-steps (0 for the others).
        created_unix_s: when it was started.
        newest_checkpoint: the folder name of its newest checkpoint ("" =
            none yet).
    """

    run_id: str
    state: str
    message: str
    algorithm: str
    scenario: str
    episodes: int
    episodes_target: int
    env_steps_target: int
    created_unix_s: float
    newest_checkpoint: str

    @classmethod
    def from_message(cls, message):
        """From a ``Run`` message."""
        return _fields(cls, message, state=run_state_name(message.state))


@dataclasses.dataclass(frozen=True)
class RunProgress:
    """A run's progress, as ``watch_run`` reports it.

    Attributes:
        state: the state's name (:func:`run_state_name`).
        episode: finished training episodes; episodes_target: the budget
            (0 for MAPPO); env_steps_target: MAPPO's budget in env-steps.
        transitions, updates: counters of the run.
        recent_episodes: the last (up to) 100 episodes; recent_success:
            their capture share; recent_reward_per_step.
        updates_per_s: over the run's last session; eta_s: seconds left.
        newest_checkpoint, message: as in :class:`RunInfo`.
        level: with a curriculum, the level of the recent episodes (-1
            without one); recent_level_success: the share of them captured
            under an easier level's rule.
    """

    state: str
    episode: int
    episodes_target: int
    env_steps_target: int
    transitions: int
    updates: int
    recent_episodes: int
    recent_success: float
    recent_reward_per_step: float
    updates_per_s: float
    eta_s: float
    newest_checkpoint: str
    message: str
    level: int
    recent_level_success: float

    @classmethod
    def from_message(cls, message):
        """From a ``RunProgress`` message."""
        return _fields(cls, message, state=run_state_name(message.state))


@dataclasses.dataclass(frozen=True)
class EvaluationSummary:
    """What ``auvhunt eval`` prints for an evaluation.

    Attributes:
        description: its header line; scenario_name, protocol, episodes.
        successes, success: captures, and their share; success_low,
            success_high: the 95 % Wilson interval.
        outcomes: episodes per outcome name (``{"capture": 812, ...}``).
        min_hunting_steps, mean_hunting_steps, mean_steps_from_detection,
        mean_reward_per_step: as the table prints them.
        table: the table ``auvhunt eval`` prints.
        notes: what the service noted (adopted settings, ...).
    """

    description: str
    scenario_name: str
    protocol: str
    episodes: int
    successes: int
    success: float
    success_low: float
    success_high: float
    outcomes: Dict[str, int]
    min_hunting_steps: int
    mean_hunting_steps: float
    mean_steps_from_detection: float
    mean_reward_per_step: float
    table: str
    notes: List[str]

    @classmethod
    def from_message(cls, message):
        """From an ``EvaluationSummary`` message."""
        return _fields(cls, message, outcomes=dict(message.outcomes),
                       notes=list(message.notes))


@dataclasses.dataclass(frozen=True)
class EvaluateProgress:
    """One message of an evaluation's stream.

    Attributes:
        episodes_done: of ``episodes`` (frozen: as they end; finetune: at
            the end).
        summary: the :class:`EvaluationSummary` on the last message, else
            None.
    """

    episodes_done: int
    episodes: int
    summary: Optional[EvaluationSummary]

    @classmethod
    def from_message(cls, message):
        """From an ``EvaluateProgress`` message."""
        summary = (EvaluationSummary.from_message(message.summary)
                   if message.HasField("summary") else None)
        return _fields(cls, message, summary=summary)
