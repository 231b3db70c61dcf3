"""One exception tree for everything a user can cause.

The CLI maps each class to one line on stderr and its own exit code, so every
message names the file (and the frame, where one applies) and says what to do.
"""

from __future__ import annotations

import os


class ToonvecError(Exception):
    """Root of all errors a user can cause; ``exit_code`` is what the CLI returns."""

    exit_code = 1

    def __init__(self, message: str, *, path: str | os.PathLike[str] | None = None, frame: int | None = None) -> None:
        self.message = message
        self.path = None if path is None else os.fspath(path)
        self.frame = frame
        super().__init__(str(self))

    def __str__(self) -> str:
        where = ""
        if self.path is not None:
            where = self.path
            if self.frame is not None:
                where += f" (frame {self.frame})"
            where += ": "
        elif self.frame is not None:
            where = f"frame {self.frame}: "
        return where + self.message

    def __reduce__(self) -> tuple[object, ...]:
        # Pickled by state, not by constructor arguments, so every subclass comes back whole
        # from a batch's worker processes (OptionError's arguments are not its message).
        return (_rebuilt, (type(self), self.__dict__.copy()))


def _rebuilt(cls: type[ToonvecError], state: dict[str, object]) -> ToonvecError:
    error = cls.__new__(cls)
    error.__dict__.update(state)
    Exception.__init__(error, str(error))
    return error


class UsageError(ToonvecError):
    """Bad command-line arguments or option values."""

    exit_code = 2


class OptionError(UsageError):
    """An option with a value it cannot take, or one that does not apply; names the option as the
    library spells it.

    The command line shows ``option`` as its flag (``neutral_frame`` as
    ``--neutral-frame``), so library and CLI share one message.
    """

    def __init__(self, option: str, requirement: str, value: object = None, *,
                 path: str | os.PathLike[str] | None = None, applies: bool = True) -> None:
        self.option = option
        self.requirement = requirement
        self.value = value
        self.applies = applies
        super().__init__("", path=path)

    def __str__(self) -> str:
        if self.applies:
            self.message = f"{self.option} must be {self.requirement}, not {self.value!r}"
        else:
            self.message = f"{self.option} {self.requirement}"
        return ToonvecError.__str__(self)


class ClipError(ToonvecError):
    """A clip cannot be opened or decoded."""

    exit_code = 3


class NoFaceError(ToonvecError):
    """A clip (or the chosen window of it) shows no face to track."""

    exit_code = 4


class ModelError(ToonvecError):
    """A face model file is missing, malformed or unsafe."""

    exit_code = 5


class TrackError(ToonvecError):
    """A track file is missing, malformed or unsafe."""

    exit_code = 6


class TopologyError(ToonvecError):
    """Two drawings that must animate into each other differ in path operations."""

    exit_code = 7


class ExportError(ToonvecError):
    """An output cannot be produced or written (limits, disk, permissions)."""

    exit_code = 8


class Interrupted(ToonvecError):
    """The user interrupted a run (Ctrl-C); nothing partial was left behind."""

    exit_code = 130
