"""Observation and action spaces from a world's bounds.

:func:`box` returns a real ``gymnasium.spaces.Box`` when Gymnasium is
importable, and otherwise this module's :class:`Box`: the same attributes
(``shape``, ``dtype``, ``low``, ``high``, ``np_random``) and methods
(``contains``, ``sample``, ``seed``, ``is_bounded``) for the float boxes
this package needs, sampled as Gymnasium samples a float box (uniform where
bounded on both sides, exponential where bounded on one, normal where
unbounded).
"""

import numpy as np

__all__ = ["Box", "batch_box", "box", "gymnasium_box_class"]


class Box:
    """A box of float numbers ``low <= x <= high``, element-wise.

    Args:
        low, high: the bounds, scalars or arrays (broadcast to ``shape``).
        shape: the shape of an element (default: the bounds' shape).
        dtype: a numpy float type (default float32).
        seed: seed of :attr:`np_random` (see :meth:`seed`).

    Attributes:
        shape: tuple; dtype: numpy dtype; low, high: arrays of ``shape``
        and ``dtype``; np_random: the numpy Generator :meth:`sample` draws
        from.
    """

    def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
        self.dtype = np.dtype(dtype)
        if not np.issubdtype(self.dtype, np.floating):
            raise ValueError("Box: dtype must be a float type, got %s"
                             % self.dtype)
        if shape is None:
            shape = np.broadcast(np.asarray(low), np.asarray(high)).shape
        self.shape = tuple(int(n) for n in shape)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype),
                                   self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype),
                                    self.shape).copy()
        if np.any(self.low > self.high):
            raise ValueError("Box: low > high at %s"
                             % np.argwhere(self.low > self.high)[0].tolist())
        self.bounded_below = np.isfinite(self.low)
        self.bounded_above = np.isfinite(self.high)
        self.np_random = None
        self.seed(seed)

    def seed(self, seed=None):
        """Seeds :attr:`np_random` (a fresh random seed when None);
        returns ``[seed]`` as Gymnasium does."""
        if seed is None:
            seed = int(np.random.SeedSequence().entropy % (2 ** 63))
        self.np_random = np.random.default_rng(seed)
        return [seed]

    def is_bounded(self, manner="both"):
        """Whether every number is bounded: ``"both"``, ``"below"`` or
        ``"above"``."""
        below = bool(np.all(self.bounded_below))
        above = bool(np.all(self.bounded_above))
        if manner == "both":
            return below and above
        if manner == "below":
            return below
        if manner == "above":
            return above
        raise ValueError("manner: %r is not 'both', 'below' or 'above'"
                         % (manner,))

    def sample(self, mask=None):
        """A random element of the box, of :attr:`dtype`."""
        if mask is not None:
            raise ValueError("Box.sample: a float box takes no mask")
        out = np.empty(self.shape, dtype=np.float64)
        both = self.bounded_below & self.bounded_above
        below = self.bounded_below & ~self.bounded_above
        above = ~self.bounded_below & self.bounded_above
        free = ~self.bounded_below & ~self.bounded_above
        rng = self.np_random
        out[both] = rng.uniform(self.low[both], self.high[both])
        out[below] = self.low[below] + rng.exponential(size=below.sum())
        out[above] = self.high[above] - rng.exponential(size=above.sum())
        out[free] = rng.normal(size=free.sum())
        return np.clip(out, self.low, self.high).astype(self.dtype)

    def contains(self, x):
        """Whether ``x`` is an element: an array (or sequence) of
        :attr:`shape` whose type casts to :attr:`dtype`, within the
        bounds."""
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (TypeError, ValueError):
                return False
        return bool(np.can_cast(x.dtype, self.dtype)
                    and x.shape == self.shape
                    and np.all(x >= self.low) and np.all(x <= self.high))

    def __contains__(self, x):
        return self.contains(x)

    def __eq__(self, other):
        return (isinstance(other, Box) and self.shape == other.shape
                and self.dtype == other.dtype
                and np.array_equal(self.low, other.low)
                and np.array_equal(self.high, other.high))

    def __repr__(self):
        return "Box(%s, %s, %s, %s)" % (self.low.min(initial=np.inf),
                                        self.high.max(initial=-np.inf),
                                        self.shape, self.dtype)


def gymnasium_box_class():
    """``gymnasium.spaces.Box`` when Gymnasium is importable, else None."""
    try:
        from gymnasium.spaces import Box as GymnasiumBox
    except ImportError:
        return None
    return GymnasiumBox


def box(low, high, shape=None):
    """A float32 box of the given bounds (broadcast to ``shape``): a
    ``gymnasium.spaces.Box`` when Gymnasium is importable, else a
    :class:`Box`."""
    if shape is None:
        shape = np.broadcast(np.asarray(low), np.asarray(high)).shape
    low = np.broadcast_to(np.asarray(low, dtype=np.float32), shape).copy()
    high = np.broadcast_to(np.asarray(high, dtype=np.float32), shape).copy()
    cls = gymnasium_box_class() or Box
    return cls(low=low, high=high, dtype=np.float32)


def batch_box(space, n):
    """The box of ``n`` elements of ``space`` stacked on a new first axis
    (as ``gymnasium.vector.utils.batch_space`` batches a Box)."""
    shape = (int(n),) + tuple(space.shape)
    return box(np.broadcast_to(space.low, shape),
               np.broadcast_to(space.high, shape), shape)
