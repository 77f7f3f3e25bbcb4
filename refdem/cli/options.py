"""Refusing a command-line option that the chosen command would not use.

An option that is accepted and then ignored misleads: ``refdem run biaxial --steps 100`` must
not run 60 000 steps. Options that apply only in some cases have the default ``None`` (not
given), and the command refuses them where they do not apply, with exit status 2.
"""

from __future__ import annotations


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
