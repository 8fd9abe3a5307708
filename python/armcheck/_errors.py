"""The exceptions armcheck raises.

Every one is an :class:`ArmcheckError`; ``str(e)`` is the library's message
verbatim (the file, line and column of a URDF element, the joint or link at
fault, the value). Errors about an argument's shape or value are also
:class:`ValueError`, a file that cannot be read is also :class:`OSError`, a
quantity a model does not give is also :class:`NotImplementedError`.
"""


class ArmcheckError(Exception):
    """Every error armcheck raises."""


class UrdfError(ArmcheckError):
    """The URDF could not be loaded (malformed, invalid, unsupported)."""


class UrdfReadError(UrdfError, OSError):
    """The URDF file could not be read (missing, not a file, too large)."""


class SizeError(ArmcheckError, ValueError):
    """An argument of the wrong shape or length."""


class NotFiniteError(ArmcheckError, ValueError):
    """An input value that is NaN or infinite."""


class UnknownModelError(ArmcheckError, ValueError):
    """No dynamics model has this name (see ``model_names()``)."""


class DynamicsError(ArmcheckError):
    """A dynamics model refused the query (e.g. M(q) not positive definite)."""


class ModelDoesNotFitError(DynamicsError):
    """The dynamics model does not apply to this arm."""


class UnavailableError(DynamicsError, NotImplementedError):
    """The dynamics model does not give this quantity."""


class CheckError(ArmcheckError):
    """A check refused its input (an equations file, an option)."""


class ControlError(CheckError):
    """A controller could not be designed (e.g. an uncontrollable
    linearisation), or its closed loop failed (diverged, too stiff)."""


class InternalError(ArmcheckError):
    """A bug in armcheck (a Rust panic, caught at the boundary)."""


__all__ = [
    "ArmcheckError",
    "CheckError",
    "ControlError",
    "DynamicsError",
    "InternalError",
    "ModelDoesNotFitError",
    "NotFiniteError",
    "SizeError",
    "UnavailableError",
    "UnknownModelError",
    "UrdfError",
    "UrdfReadError",
]
