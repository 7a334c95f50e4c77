"""The one exception tree of incsym.

    IncsymError
     +-- SpecError            bad input: YAML file, line, key, value (exit 2)
     |    +-- TraceError       a play trace that does not fit the spec (exit 2)
     |    +-- ScenarioError    a bad scenario, or one the spec's assumptions forbid
     +-- ControllerFileError  a saved controller that does not fit the spec (exit 2)
     +-- OutputError          an output file or folder that cannot be written (exit 2)
     +-- SumoError            Eclipse SUMO missing, or a SUMO run that cannot start (exit 2)
     +-- AssumptionViolation  an environment move the assumptions forbid (exit 1)
     +-- UnrealizableError    the GR(1) game has no winning controller (exit 1)
     +-- VacuityError         realizable only because the environment is stuck (exit 1)
     +-- SimulationError      a simulated run that cannot finish, or an internal fault (exit 1)
     +-- ControllerFault      a controller whose answer breaks the spec (exit 1)
     +-- TimeLimitReached     --timeout ran out (exit 124)

The CLI turns each into one ``Error: ...`` line with its exit code. Exit codes
of the command line: 0 ok; 1 unrealizable, vacuous or a failed check; 2 bad
input; 3 an internal error (a bug: any other exception); 124 time limit
reached; 130 interrupted (Ctrl-C); 143 terminated (SIGTERM).
"""

from __future__ import annotations

from dataclasses import dataclass


class IncsymError(Exception):
    """Base of every error incsym raises on purpose.

    `hint` says what to change, when the message alone does not (the CLI
    prints it on a ``hint:`` line just before the ``Error:`` line).
    """

    exit_code = 2
    hint = ""

    def __init__(self, *args: object, hint: str = "") -> None:
        super().__init__(*args)
        if hint:
            self.hint = hint


@dataclass(frozen=True)
class Location:
    """Where a value came from: file, 1-based line, dotted key path."""

    file: str
    line: int
    path: str

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}" if self.line else self.file
        return f"{where}: {self.path}" if self.path else where


class SpecError(IncsymError):
    """A spec, scenario or trace file that cannot be accepted."""

    exit_code = 2
    missing = ""
    """The input's path when the file does not exist (``no such file``), else ""."""

    def __init__(self, loc: Location, message: str) -> None:
        super().__init__(f"{loc}: {message}")
        self.loc = loc
        self.message = message


class TraceError(SpecError):
    """A play trace that does not fit the spec's variables."""


class ScenarioError(SpecError):
    """A scenario file that cannot be accepted, or whose perception the spec forbids."""


class ControllerFileError(IncsymError):
    """A controller file that cannot be used with this spec."""

    exit_code = 2


class OutputError(IncsymError):
    """An output file or folder that cannot be written (named, never its temporary file)."""

    exit_code = 2


class SumoError(IncsymError):
    """Eclipse SUMO is not installed, or a SUMO tool or simulation cannot be started."""

    exit_code = 2


class AssumptionViolation(IncsymError):
    """An environment move that violates the named assumption.

    `broken` holds the violated conjuncts (`translate.gr1.Tagged`), when known.
    """

    exit_code = 1

    def __init__(self, message: str, broken: tuple[object, ...] = ()) -> None:
        super().__init__(message)
        self.broken = broken


class UnrealizableError(IncsymError):
    """The specification admits no controller."""

    exit_code = 1


class VacuityError(IncsymError):
    """The specification is realizable only vacuously."""

    exit_code = 1


class SimulationError(IncsymError):
    """A simulated trial that cannot finish (the car stands still) or breaks a guarantee."""

    exit_code = 1


class ControllerFault(IncsymError):
    """A controller that gives no answer, or a wrong one, to an admissible perception."""

    exit_code = 1


class TimeLimitReached(IncsymError):
    """The command ran out of the time given by --timeout."""

    exit_code = 124
