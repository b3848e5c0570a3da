"""One root exception, one subclass per failure a user can meet.

Each message says what is wrong, in which file, and what to do. The CLI maps
every class to the exit code below and prints one line.
"""

from __future__ import annotations


class FoaError(Exception):
    """Root of every error foa reports to a user."""

    exit_code = 1


class ConfigError(FoaError):
    """A config file or ``--set`` override is invalid."""

    exit_code = 2


class UsageError(FoaError):
    """The command line asks for something that cannot be done."""

    exit_code = 2


class RecordingError(FoaError):
    """A recording cannot be read: not MCAP, corrupt, or unsupported."""

    exit_code = 3


class TruncatedRecordingError(RecordingError):
    """A recording ends before its footer (use ``--salvage``)."""


class MissingTopicError(RecordingError):
    """A role that a stage needs has no topic in the recording."""


class AmbiguousTopicError(RecordingError):
    """Several topics could fill one role; the config must name one."""


class ParserError(FoaError):
    """The language parser cannot run (model missing, backend unknown)."""

    exit_code = 4


class NoTargetError(FoaError):
    """The instruction names no task verb or target, or no frame shows it."""

    exit_code = 5


class DetectionError(FoaError):
    """Grasp or release cannot be found (no hand near the target...)."""

    exit_code = 6


class IncompleteModelError(DetectionError):
    """A task model of several steps was written, but some steps have no grasp or release."""

    exit_code = 8


class ArtifactError(FoaError):
    """An artifact is missing, of another schema version, or unwritable."""

    exit_code = 7
