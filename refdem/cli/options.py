"""Command-line options: refusing those the chosen command would not use; positive values.

An option that is accepted and then ignored misleads: ``refdem run biaxial --steps 100`` must
not run 60 000 steps. Options that apply only in some cases have the default ``None`` (not
given), and the command refuses them where they do not apply, with exit status 2.
:func:`positive_integer` and :func:`positive_number` are the argparse types of options whose
value must be positive; their messages say what was expected and what was given.
"""

from __future__ import annotations

import argparse


def refuse_given(arguments, names, reason: str) -> None:
    """Raise ValueError naming every option of ``names`` that was given (is not None).

    Parameters
    ----------
    arguments : argparse.Namespace
    names : iterable of str
        Attribute names (``max_strain`` for ``--max-strain``).
    reason : str
        Why they do not apply, e.g. ``"used only by a biaxial run"``.
    """
    given = [f"--{name.replace('_', '-')}" for name in names if getattr(arguments, name, None) is not None]
    if given:
        raise ValueError(f"{', '.join(given)}: {reason}")


def _positive(text: str, convert, kind: str):
    """``convert(text)`` if it is a number above 0 (NaN is not), else ArgumentTypeError."""
    try:
        value = convert(text)
    except ValueError:
        value = None
    if value is None or not value > 0:
        raise argparse.ArgumentTypeError(f"must be a positive {kind}, got {text!r}")
    return value


def positive_integer(text: str) -> int:
    """The argparse type of an option that takes a positive integer.

    Raises
    ------
    argparse.ArgumentTypeError
        If ``text`` is not an integer or not positive; argparse prefixes the option's name.
    """
    return _positive(text, int, "integer")


def positive_number(text: str) -> float:
    """The argparse type of an option that takes a positive number.

    Raises
    ------
    argparse.ArgumentTypeError
        If ``text`` is not a number or not positive (NaN included); argparse prefixes the
        option's name.
    """
    return _positive(text, float, "number")
