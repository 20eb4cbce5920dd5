"""The env's order errors: stepping before the first reset, and any call after close().

Each derives from gridppo.Error and, where gymnasium is importable, from gymnasium's own class of the same meaning
(gymnasium.error.ResetNeeded, gymnasium.error.ClosedEnvironmentError), so code written against gymnasium's
OrderEnforcing and AsyncVectorEnv catches them unchanged.
"""
from ._gridppo import Error
from . import spaces

_gym = spaces.gymnasium()
_error = getattr(_gym, "error", None)


class ResetNeeded(Error, *((_error.ResetNeeded,) if _error else ())):
    """step() before the first reset()."""


class ClosedEnvironmentError(Error, *((_error.ClosedEnvironmentError,) if _error else ())):
    """A call on an env after its close()."""
