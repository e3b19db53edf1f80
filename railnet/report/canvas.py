"""The matplotlib canvas every railnet figure is drawn on: pyplot on the Agg backend with mathtext off (ids such as
``$\\foo{$`` print as written), atomic PNG writes, the time axis (minutes or HH:MM) and line colours."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from railnet.io.writers import atomic_write

MPL_RC = {"text.parse_math": False, "font.size": 8, "axes.titlesize": 9, "axes.grid": True, "grid.alpha": 0.3}


@contextmanager
def pyplot() -> Iterator[Any]:
    """matplotlib.pyplot on the Agg backend with mathtext off for every text (user strings are literal)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with plt.rc_context(MPL_RC):
        yield plt


def save_png(fig: Any, path: Path, dpi: int = 100) -> Path:
    """Write ``fig`` as PNG at ``path`` atomically and close it."""
    import matplotlib.pyplot as plt

    with plt.rc_context(MPL_RC):
        atomic_write(path, lambda p: fig.savefig(p, format="png", dpi=dpi, bbox_inches="tight"))
    plt.close(fig)
    return path


def time_axis(ax: Any, clock: bool) -> None:
    """Label the x axis, which is in minutes of the run's clock: ``time [min]``, or with ``clock`` (timetabled
    runs, whose clock is the time of day) ticks as HH:MM at a whole number of 5, 10, 15, 30 or 60 minutes."""
    if not clock:
        ax.set_xlabel("time [min]")
        return
    from matplotlib.ticker import FuncFormatter, MultipleLocator

    lo, hi = ax.get_xlim()
    step = next((m for m in (5, 10, 15, 30, 60, 120, 240) if (hi - lo) / m <= 12), 480)
    ax.xaxis.set_major_locator(MultipleLocator(step))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda m, _pos: f"{int(m // 60) % 24:02d}:{int(round(m % 60)):02d}"))
    ax.set_xlabel("time of day [HH:MM]")


def colours(n: int) -> list[Any]:
    """``n`` distinct line colours: tab10 up to 10, else evenly along viridis."""
    import matplotlib

    if n <= 10:
        return [matplotlib.colormaps["tab10"](i) for i in range(n)]
    cmap = matplotlib.colormaps["viridis"]
    return [cmap(i / max(n - 1, 1)) for i in range(n)]
