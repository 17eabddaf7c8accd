"""The names of a world's configuration, as the command line spells them.

``WorldClient.create_world`` and ``VectorEnv`` take the episode settings by
the names of the ``auvhunt`` flags that set them, with ``-`` written ``_``
(``delay`` for ``--delay``, ``loss`` for ``--loss``, ``envs`` for
``--envs``). Settings no command-line flag sets keep the name of their
``WorldConfig`` field (proto/auvhunt/v1/world.proto).

The names of earlier versions of this package (the ``WorldConfig`` field
names, e.g. ``latency`` and ``loss_probability``) are still accepted; each
use emits a ``DeprecationWarning`` naming the name it maps to.
"""

import difflib
import warnings

__all__ = ["CONFIG_ALIASES", "CONFIG_FIELDS", "EARLIER_POLICY_NAMES",
           "canonical_config", "todays_policy_name", "world_config_fields"]

# Name (the CLI flag's, or the WorldConfig field's where no flag sets it) →
# WorldConfig field, in the order the names are listed in errors.
_FIELDS = (
    ("envs", "num_envs"),                     # --envs
    ("seed", "seed"),                         # --seed
    ("jitter", "jitter"),                     # --jitter
    ("delay", "latency"),                     # --delay
    ("update_period", "update_period"),       # --update-period
    ("delay_warmup", "warmup"),               # --delay-warmup
    ("loss", "loss_probability"),             # --loss
    ("extra_latency", "extra_latency_max"),   # --extra-latency
    ("reward", "reward"),                     # --reward
    ("team_potential", "team_potential"),     # --team-potential
    ("relative_bearing", "relative_bearing"),  # --relative-bearing
    ("evader_velocity", "evader_velocity"),   # --evader-velocity
    ("ring_progress", "ring_progress"),       # --ring-progress
    ("ring_gaps", "ring_gaps"),               # --ring-gaps
    ("backend", "backend"),                   # --backend
    # The scripted hunters served with the world, acting on its observations
    # (a scripted variant, e.g. "scripted-v2"): infos["expert_action"].
    ("expert", "expert"),
    # The predictor slot served with the world, as training behind it had
    # (--predictor; docs/model.md#the-predictor-slot): "dead_reckoning",
    # "kalman" or "oracle" rewrite each hunter's view of its collaborators.
    ("predictor", "predictor"),
    # No flag sets these: the WorldConfig field's name.
    ("max_steps", "max_steps"),
    ("current_preset", "current_preset"),
    ("current_speed", "current_speed"),
    ("keep_trajectories", "keep_trajectories"),
    ("layout_offset", "layout_offset"),
    # Episode e is global episode seed_stride·e (data-parallel ranks).
    ("seed_stride", "seed_stride"),
)

#: The configuration names ``create_world`` and ``VectorEnv`` accept.
CONFIG_FIELDS = tuple(name for name, _ in _FIELDS)

#: Earlier names, still accepted with a DeprecationWarning: old → new.
CONFIG_ALIASES = {
    "num_envs": "envs",
    "latency": "delay",
    "warmup": "delay_warmup",
    "loss_probability": "loss",
    "extra_latency_max": "extra_latency",
}

_WORLD_FIELD = dict(_FIELDS)

#: The hunters' earlier names and today's (docs/model.md#the-hunters-names):
#: a world reads both for ``expert``; actors.json files written before the
#: renames name their base by the earlier name.
EARLIER_POLICY_NAMES = {"scripted": "scripted-v1", "ompl": "ompl-v1"}


def todays_policy_name(name):
    """``name`` with an earlier name (``scripted``, ``ompl``) replaced by
    today's (``scripted-v1``, ``ompl-v1``); any other name as it is."""
    return EARLIER_POLICY_NAMES.get(name, name)


def _unknown_message(caller, unknown):
    """The TypeError text for unknown names: each with the closest valid
    name when there is one, then every valid name."""
    parts = []
    for name in unknown:
        close = difflib.get_close_matches(
            name, CONFIG_FIELDS + tuple(CONFIG_ALIASES), n=1)
        hint = ""
        if close:
            suggestion = CONFIG_ALIASES.get(close[0], close[0])
            hint = " (did you mean %r?)" % suggestion
        parts.append("%r%s" % (name, hint))
    return ("%s: unknown config name(s) %s; the names are %s"
            % (caller, ", ".join(parts), ", ".join(CONFIG_FIELDS)))


def canonical_config(config, caller, stacklevel=3):
    """``config`` with every name in its current spelling.

    Args:
        config: a dict of configuration names to values.
        caller: what to name in messages (``"VectorEnv"``, ...).
        stacklevel: of the DeprecationWarning, counted from this function
            (3: the caller of the function that calls this one).

    Returns:
        A new dict keyed by names of :data:`CONFIG_FIELDS`.

    Raises:
        TypeError: for an unknown name (the message lists the valid ones),
            or a setting given under both its old and its new name.
    """
    unknown = sorted(k for k in config
                     if k not in _WORLD_FIELD and k not in CONFIG_ALIASES)
    if unknown:
        raise TypeError(_unknown_message(caller, unknown))
    out = {}
    for name, value in config.items():
        if name in CONFIG_ALIASES:
            new = CONFIG_ALIASES[name]
            if new in config:
                raise TypeError("%s: %r and %r are the same setting; give %r"
                                % (caller, name, new, new))
            warnings.warn(
                "%s: %r is deprecated; it is %r (the CLI's --%s)"
                % (caller, name, new, new.replace("_", "-")),
                DeprecationWarning, stacklevel=stacklevel)
            name = new
        out[name] = value
    return out


def world_config_fields(config):
    """A dict of :data:`CONFIG_FIELDS` names (as :func:`canonical_config`
    returns) as ``WorldConfig`` field names, None values left out."""
    return {_WORLD_FIELD[name]: value for name, value in config.items()
            if value is not None}
