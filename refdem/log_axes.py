"""Log axes labelled at powers of ten only.

On a log axis that spans about a decade or less, matplotlib labels the minor ticks too
(2×10⁻², 3×10⁻², …), and on a narrow panel those labels run into one unreadable band.
:func:`label_decades` labels the powers of ten alone (minor ticks stay, unlabelled) and widens
an axis that would show fewer than two of them to the nearest further power of ten, so every
log axis carries at least two labels. :func:`refdem.io.write_figure_png` applies it to every figure.
"""

from __future__ import annotations

import math


def label_decades(axes) -> None:
    """Label only the powers of ten on the log-scaled x and y axes of ``axes`` (in place).

    Parameters
    ----------
    axes : matplotlib.axes.Axes
        Linear axes are left as they are. A log axis whose limits hold one power of ten is
        widened on the side nearer (in log distance) to the next one; one that holds none
        gets the limits of its enclosing decade. The direction of an inverted axis is kept.
    """
    from matplotlib.ticker import LogFormatterSciNotation, LogLocator, NullFormatter

    for axis, get_limits, set_limits in ((axes.xaxis, axes.get_xlim, axes.set_xlim),
                                          (axes.yaxis, axes.get_ylim, axes.set_ylim)):
        if axis.get_scale() != "log":
            continue
        first, last = get_limits()
        low, high = sorted((first, last))
        if low > 0 and math.isfinite(high):
            below, above = math.floor(math.log10(low)), math.ceil(math.log10(high))
            inside = [power for power in range(below, above + 1) if low <= 10.0**power <= high]
            if not inside:
                low, high = 10.0**below, 10.0**(below + 1)
            elif len(inside) == 1:  # widen towards the nearer decade (in log distance)
                if math.log10(low) - (inside[0] - 1) <= (inside[0] + 1) - math.log10(high):
                    low = 10.0 ** (inside[0] - 1)
                else:
                    high = 10.0 ** (inside[0] + 1)
            if len(inside) < 2:
                set_limits((high, low) if first > last else (low, high))
        axis.set_major_locator(LogLocator(base=10.0))
        axis.set_major_formatter(LogFormatterSciNotation(base=10.0, labelOnlyBase=True))
        axis.set_minor_formatter(NullFormatter())
