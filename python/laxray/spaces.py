"""Observation and action spaces of laxray's environments.

With gymnasium importable, `box`, `discrete` and `dict_space` build gymnasium's own space
classes (so that gymnasium's checker and wrappers accept them); without it they build the plain
classes of this module (`Box`, `Discrete`, `Dict`), which have the same constructor arguments
and the same core methods: `sample()`, `contains(x)` (and `x in space`), `seed(seed)`, `shape`,
`dtype`, `n` where it applies, each seeded with a NumPy Generator. `gymnasium` is the gymnasium
module, or None where it cannot be imported.
"""
import numpy as np

try:
    import gymnasium
except ImportError:
    gymnasium = None


class Space:
    """Base of the plain spaces: a shape, a dtype and a NumPy Generator to sample with."""

    def __init__(self, shape, dtype):
        self._shape = shape
        self._dtype = None if dtype is None else np.dtype(dtype)
        self._rng = None

    @property
    def shape(self):
        """The shape of the space's elements (None for a Dict)."""
        return self._shape

    @property
    def dtype(self):
        """The NumPy dtype of the space's elements (None for a Dict)."""
        return self._dtype

    @property
    def np_random(self):
        """The Generator `sample()` draws from (seeded from entropy on first use)."""
        if self._rng is None:
            self.seed()
        return self._rng

    def seed(self, seed=None):
        """Seed the space's Generator (None: from entropy); returns the seeds used, as a list."""
        sequence = np.random.SeedSequence(seed)
        self._rng = np.random.Generator(np.random.PCG64(sequence))
        return [sequence.entropy]

    def sample(self):
        """A random element of the space."""
        raise NotImplementedError

    def contains(self, x):
        """Whether `x` is an element of the space."""
        raise NotImplementedError

    def __contains__(self, x):
        """`x in space`: the same as `contains(x)`."""
        return self.contains(x)


class Box(Space):
    """Arrays of `shape` and `dtype` with every entry in [low, high] (bounds may be infinite).

    `low` and `high`: scalars or arrays broadcast to `shape`."""

    def __init__(self, low, high, shape, dtype=np.float32):
        super().__init__(tuple(int(s) for s in shape), dtype)
        self.low = np.full(self._shape, low, dtype=self._dtype)
        self.high = np.full(self._shape, high, dtype=self._dtype)
        if np.any(self.low > self.high):
            raise ValueError(f"Box: low must not exceed high (low {low}, high {high})")

    def sample(self):
        """A random array: uniform where both bounds are finite, low plus an exponential where
        only low is, high minus one where only high is, normal where neither is; integer boxes
        draw uniformly from [low, high]."""
        if np.issubdtype(self._dtype, np.integer):
            return self.np_random.integers(self.low, self.high, endpoint=True).astype(self._dtype)
        return np.clip(self._float_sample(), self.low, self.high).astype(self._dtype)

    def _float_sample(self):
        # the four kinds of bounds, each drawn without arithmetic on the infinite ones
        low, high = self.low.astype(np.float64), self.high.astype(np.float64)
        has_low, has_high = np.isfinite(low), np.isfinite(high)
        lo, hi = np.where(has_low, low, 0.0), np.where(has_high, high, 0.0)
        rng = self.np_random
        uniform = lo + rng.uniform(size=self._shape) * (hi - lo)
        exponential = rng.exponential(size=self._shape)
        normal = rng.normal(size=self._shape)
        return np.where(has_low & has_high, uniform,
                        np.where(has_low, lo + exponential,
                                 np.where(has_high, hi - exponential, normal)))

    def contains(self, x):
        """Whether `x` is an array of this shape, of a dtype that casts safely to this one,
        inside the bounds."""
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self._dtype)
            except (ValueError, TypeError):
                return False
        return bool(x.shape == self._shape and np.can_cast(x.dtype, self._dtype)
                    and np.all(x >= self.low) and np.all(x <= self.high))

    def __repr__(self):
        """`Box(low, high, shape, dtype)`, each bound as a scalar where it is uniform."""
        def bound(b):
            return b.flat[0] if b.size and np.all(b == b.flat[0]) else b
        return f"Box({bound(self.low)}, {bound(self.high)}, {self._shape}, {self._dtype})"

    def __eq__(self, other):
        """Equal: a Box of the same shape, dtype and bounds."""
        return (isinstance(other, Box) and self._shape == other._shape
                and self._dtype == other._dtype and np.array_equal(self.low, other.low)
                and np.array_equal(self.high, other.high))

    __hash__ = None


class Discrete(Space):
    """The integers 0, 1, ..., n - 1 (NumPy int64 scalars)."""

    def __init__(self, n):
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"Discrete: n must be an integer >= 1 (got {n!r})")
        super().__init__((), np.int64)
        self.n = int(n)

    def sample(self):
        """A uniformly drawn integer in [0, n)."""
        return np.int64(self.np_random.integers(self.n))

    def contains(self, x):
        """Whether `x` is an integer (Python, NumPy, or a 0-d integer array) in [0, n)."""
        if isinstance(x, np.ndarray) and x.shape == ():
            x = x[()]
        if isinstance(x, bool) or not isinstance(x, (int, np.integer)):
            return False
        return 0 <= int(x) < self.n

    def __repr__(self):
        """`Discrete(n)`."""
        return f"Discrete({self.n})"

    def __eq__(self, other):
        """Equal: a Discrete with the same n."""
        return isinstance(other, Discrete) and self.n == other.n

    __hash__ = None


class Dict(Space):
    """Dicts with the keys of `mapping`, each value an element of that key's space."""

    def __init__(self, mapping):
        super().__init__(None, None)
        self.spaces = dict(mapping)
        for key, space in self.spaces.items():
            if not isinstance(space, Space):
                raise TypeError(f"Dict: the value of {key!r} is not a space ({space!r})")

    def seed(self, seed=None):
        """Seed this space and, from it, each sub-space; returns [this seed, *theirs]."""
        seeds = super().seed(seed)
        # one independent child seed per sub-space, in key order
        children = np.random.SeedSequence(seeds[0]).spawn(len(self.spaces))
        for space, child in zip(self.spaces.values(), children):
            seeds += space.seed(int(child.generate_state(1, np.uint64)[0]))
        return seeds

    def sample(self):
        """A dict with a sample of each sub-space."""
        return {key: space.sample() for key, space in self.spaces.items()}

    def contains(self, x):
        """Whether `x` is a dict with exactly these keys, each value in its space."""
        return (isinstance(x, dict) and x.keys() == self.spaces.keys()
                and all(space.contains(x[key]) for key, space in self.spaces.items()))

    def __getitem__(self, key):
        """The sub-space of `key`."""
        return self.spaces[key]

    def keys(self):
        """The keys, in order."""
        return self.spaces.keys()

    def __repr__(self):
        """`Dict('key': space, ...)`."""
        return "Dict(" + ", ".join(f"{k!r}: {s!r}" for k, s in self.spaces.items()) + ")"

    def __eq__(self, other):
        """Equal: a Dict with the same keys and equal sub-spaces."""
        return isinstance(other, Dict) and self.spaces == other.spaces

    __hash__ = None


def box(low, high, shape, dtype):
    """A Box space: gymnasium's when importable, else the plain `Box`."""
    cls = gymnasium.spaces.Box if gymnasium else Box
    return cls(low, high, shape, dtype)


def discrete(n):
    """A Discrete space of n actions: gymnasium's when importable, else the plain `Discrete`."""
    return gymnasium.spaces.Discrete(n) if gymnasium else Discrete(n)


def dict_space(mapping):
    """A Dict space over `mapping` (key -> space): gymnasium's when importable, else the plain
    `Dict`."""
    return gymnasium.spaces.Dict(mapping) if gymnasium else Dict(mapping)
