"""Typed errors of baxter_model, baxter_sim and baxter_dac.

Every error raised for bad input derives from :class:`BaxterDacError`, so a
caller can catch one class. Messages name the offending field and what was
expected, e.g. ``"q: expected shape (7,), got (6,)"``.
"""

from __future__ import annotations


class BaxterDacError(Exception):
    """Base class of every error raised by baxter_dac and baxter_sim."""


class ShapeError(BaxterDacError, ValueError):
    """An array or list has the wrong shape or length."""


class NonFiniteError(BaxterDacError, ValueError):
    """An input holds NaN or Inf."""


class ConfigError(BaxterDacError, ValueError):
    """A configuration, scenario or parameter value is invalid."""


class TrajectoryError(BaxterDacError, ValueError):
    """A trajectory description is invalid (names, times, values, limits)."""


class ModelError(BaxterDacError, RuntimeError):
    """The robot model could not be loaded or built."""


class RecordingError(BaxterDacError, RuntimeError):
    """A recording could not be written or read."""
