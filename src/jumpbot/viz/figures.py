"""Figures made outside pyplot (each drawn by its own Agg canvas), and :class:`Figures`.

The figure functions of :mod:`jumpbot.viz` build their figures here rather than with
:func:`matplotlib.pyplot.subplots`, so that calling them never selects or switches the
backend of the process (a notebook keeps its own) and no figure is left registered in
pyplot. A figure returned this way renders with ``fig.savefig`` and displays in a
notebook as any other; ``fig.canvas.get_renderer()`` is the Agg renderer.
"""

from __future__ import annotations

__all__ = ["Figures", "new_figure", "subplots", "colormap", "png_bytes"]


def new_figure(figsize=None, dpi=None, layout=None):
    """An empty :class:`~matplotlib.figure.Figure` with an Agg canvas attached."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=dpi, layout=layout)
    FigureCanvasAgg(fig)
    return fig


def subplots(nrows: int = 1, ncols: int = 1, *, figsize=None, dpi=None,
             constrained_layout: bool = False, layout=None, **kwargs):
    """``(fig, axes)`` as :func:`matplotlib.pyplot.subplots` returns them, outside pyplot.

    ``kwargs`` go to :meth:`matplotlib.figure.Figure.subplots` (``sharex``, ``squeeze``,
    ``gridspec_kw``, ...).
    """
    fig = new_figure(figsize, dpi, "constrained" if constrained_layout else layout)
    return fig, fig.subplots(nrows, ncols, **kwargs)


def png_bytes(fig, dpi: int = 110) -> bytes:
    """``fig`` as PNG bytes at ``dpi``, drawn once.

    ``savefig`` draws a figure that has a layout engine (constrained layout) twice: once
    to settle the layout, once for the pixels, each draw running the layout again. Here
    the engine runs once at the final dpi and is detached for the one draw that makes the
    pixels, then put back (with the figure's dpi), so the figure is unchanged for its
    caller. The pixels are the same as ``savefig``'s (``tests/test_figures_png.py``); the
    six figures of ``jumpbot jump`` render in about two thirds of the time.
    """
    import io

    engine = fig.get_layout_engine()
    old_dpi = fig.get_dpi()
    buf = io.BytesIO()
    try:
        fig.set_dpi(dpi)
        if engine is not None:
            engine.execute(fig)
            fig.set_layout_engine(None)
        fig.savefig(buf, format="png", dpi=dpi)
    finally:
        if engine is not None:
            fig.set_layout_engine(engine)
        fig.set_dpi(old_dpi)
    return buf.getvalue()


def colormap(name: str):
    """The registered colormap ``name`` (as ``pyplot.get_cmap``)."""
    import matplotlib

    return matplotlib.colormaps[name]


class _Shim:
    """The few pyplot calls the figure modules make, answered without pyplot."""

    subplots = staticmethod(subplots)
    get_cmap = staticmethod(colormap)

    @staticmethod
    def close(fig) -> None:
        """Nothing to do: the figure is not registered anywhere (kept for the callers)."""


shim = _Shim()


class Figures(dict):
    """Named figures, ``{file name: matplotlib Figure}``, in the order the CLI writes them.

    What :meth:`jumpbot.sim.Trajectory.plot` and :meth:`jumpbot.planning.Plan.plot`
    return: the same figures (built by the same functions) as the PNG files of
    ``jumpbot jump`` and ``jumpbot plan``, keyed by those files' names
    (``figs["com_path.png"]``). In a notebook, the object shown as a cell's value displays
    every figure in turn; :meth:`save` writes them as PNG files.
    """

    def _ipython_display_(self) -> None:
        from IPython.display import display

        for fig in self.values():
            display(fig)

    def __repr__(self) -> str:
        return f"Figures({', '.join(self)})"

    def save(self, folder, dpi: int = 110) -> list:
        """Write each figure as ``folder/<name>`` (PNG, atomically; the folder is created).

        Returns the paths, in order.
        """
        from pathlib import Path

        from ..errors import InputError
        from ..outputs import atomic_write_bytes

        folder = Path(folder)
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"cannot write {folder}: {exc.strerror or exc}") from exc
        return [atomic_write_bytes(folder / name, png_bytes(fig, dpi))
                for name, fig in self.items()]


def select(available: dict, which, what: str) -> list[str]:
    """The names of ``available`` that ``which`` asks for (None: all; a name, with or
    without ``.png``, or a list of them); an unknown name is one line naming the allowed."""
    from ..errors import InputError

    if which is None:
        return list(available)
    names = [which] if isinstance(which, str) else list(which)
    out = []
    for n in names:
        key = n if not isinstance(n, str) or n.endswith(".png") else n + ".png"
        if key not in available:
            raise InputError(f"{what}: which = {n!r}: no such figure; allowed: "
                             + ", ".join(k.removesuffix(".png") for k in available))
        out.append(key)
    return out
