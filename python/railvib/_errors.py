"""railvib's exceptions: every ``railvib::Error`` of the crate maps to one of these.

- :class:`ParameterError` (a ``ValueError``): bad input — a parameter out of range, an
  unknown or unused scenario key, a malformed array. ``key`` names the parameter (as in the
  API, or ``section.name`` for a scenario key), ``value`` is the value given (``None`` where
  the crate reports it only in the message), ``allowed`` the allowed range in words (where
  the crate states it), ``reason`` why it was refused, ``source`` and ``line`` the scenario
  text and line (where known).
- :class:`NumericalError` (a ``RuntimeError``): a numerical refusal — a singular system, a
  non-finite result, a single-precision answer beyond its tolerance, a LAPACK failure, a
  result without usable values. ``omega`` names the angular frequency (rad/s) where known,
  ``what`` the quantity.
- :class:`FileError` (an ``OSError``): a file that cannot be read or written (``path``).
- :class:`RailvibError`: the base of all of them, and the class of anything else.

A failed case of a sweep is raised (or listed) as the class of its cause, with
``case_index`` and ``case_values`` set.
"""


class RailvibError(Exception):
    """The base of railvib's exceptions."""


class ParameterError(RailvibError, ValueError):
    """Invalid input: ``key``, ``value``, ``allowed``, ``reason``, ``source``, ``line``."""

    key = None
    value = None
    allowed = None
    reason = None
    source = None
    line = None


class NumericalError(RailvibError, RuntimeError):
    """A numerical refusal: ``omega`` (rad/s, or ``None``) and ``what``."""

    omega = None
    what = None


class FileError(RailvibError, OSError):
    """A file or folder that cannot be read or written: ``path``."""

    path = None


__all__ = ["RailvibError", "ParameterError", "NumericalError", "FileError"]
