"""The one root of every error ehfls_tune raises on purpose, and its five kinds.

Every exception class of the package derives from one kind below and keeps the builtin base
it always had (``GainError`` is still a ``ValueError``, ``Abandoned`` still a
``KeyboardInterrupt``), so existing ``except`` clauses see no difference.  The command line
catches :class:`EhflsError` once: one line on stderr, exit status 2 (interrupts: 130).

:class:`EhflsError` itself derives from ``BaseException`` only so that :class:`Interrupted`
can be one of its kinds without ``except Exception`` catching an interrupt; it is never raised
itself, and every subclass must also be an ``Exception`` or a ``KeyboardInterrupt`` (checked
when the class is defined).
"""

from __future__ import annotations

__all__ = [
    "BadInput",
    "CertificateFailure",
    "ComputeFailure",
    "EhflsError",
    "Interrupted",
    "StorageFailure",
]


class EhflsError(BaseException):
    """Root of the package's errors: ``except EhflsError`` catches every one of them.

    The message is one line naming the file, key or value and what is allowed.  Raise one of
    the kinds below (or a class derived from one), never the root itself.
    """

    def __new__(cls, *args, **kwargs):  # noqa: D102
        if cls is EhflsError:
            raise TypeError("EhflsError is the root only: raise one of its kinds (BadInput, …)")
        return super().__new__(cls, *args, **kwargs)

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        if not issubclass(cls, (Exception, KeyboardInterrupt)):
            raise TypeError(
                f"{cls.__qualname__} derives from EhflsError but neither from Exception nor from "
                "KeyboardInterrupt: derive it from one of the kinds in ehfls_tune.errors"
            )


class BadInput(EhflsError, ValueError):
    """What the user gave cannot be used: a study, plant, gain, log or signal file, an output
    path, a command-line value, a gain set, a scenario."""


class StorageFailure(EhflsError, RuntimeError):
    """The study storage cannot be used: a bad URL, a database lost through every retry, a
    study made for another problem, held by another run or corrupted."""


class CertificateFailure(EhflsError, ValueError):
    """Recorded evidence does not hold: a results folder whose files disagree, generated code
    whose stamp does not match its gain file, an export refused by its certificates."""


class ComputeFailure(EhflsError, RuntimeError):
    """The machinery a command runs on failed: worker processes, a Dask cluster, the C
    compiler."""


class Interrupted(EhflsError, KeyboardInterrupt):
    """SIGINT/SIGTERM ended the command after saving what could be saved (exit status 130)."""
