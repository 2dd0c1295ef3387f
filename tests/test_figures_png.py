"""figures.png_bytes: the same pixels as savefig, the figure drawn once, and left as it was;
Trajectory.to_parquet without pandas (what makes a warm ``jumpbot jump`` cheaper)."""

from __future__ import annotations

import io
import subprocess
import sys

import numpy as np
import pytest

import jumpbot
from jumpbot.viz import figures, jump_plots

PAPER = jumpbot.load_robot("paper")


@pytest.fixture(scope="module")
def jump():
    return jumpbot.jump(PAPER, jumpbot.default_program(PAPER), 1.0)


def _pixels(data: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(data)))


@pytest.mark.parametrize("name", list(jump_plots.FIGURES))
def test_png_bytes_gives_savefigs_pixels_in_one_draw(jump, name, monkeypatch):
    from matplotlib.figure import Figure

    make = jump_plots.FIGURES[name]
    reference = io.BytesIO()
    make(jump, PAPER).savefig(reference, format="png", dpi=110)

    fig = make(jump, PAPER)
    engine, dpi = fig.get_layout_engine(), fig.get_dpi()
    draws = []
    draw = Figure.draw
    monkeypatch.setattr(Figure, "draw", lambda self, r: (draws.append(1), draw(self, r))[1])
    data = figures.png_bytes(fig, 110)
    monkeypatch.undo()

    assert len(draws) == 1, name   # savefig draws a constrained-layout figure twice
    a, b = _pixels(reference.getvalue()), _pixels(data)
    assert a.shape == b.shape, name
    assert np.array_equal(a, b), f"{name}: {np.mean(np.any(a != b, axis=-1)):.2%} pixels differ"
    assert fig.get_layout_engine() is engine and fig.get_dpi() == dpi


def test_png_bytes_without_a_layout_engine():
    fig = figures.new_figure(figsize=(3, 2))
    fig.subplots().plot([0, 1], [1, 0])
    reference = io.BytesIO()
    fig.savefig(reference, format="png", dpi=80)
    assert np.array_equal(_pixels(figures.png_bytes(fig, 80)), _pixels(reference.getvalue()))
    assert fig.get_layout_engine() is None


def test_to_parquet_does_not_import_pandas(tmp_path):
    """pa.array imports pandas on every call; the trajectory's columns are built from
    their buffers instead. The file reads back equal, its string and bool columns too."""
    code = (
        "import sys, jumpbot\n"
        "r = jumpbot.load_robot('paper')\n"
        "tr = jumpbot.jump(r, jumpbot.default_program(r), 0.3)\n"
        f"tr.to_parquet({str(tmp_path / 'j.parquet')!r})\n"
        "print('pandas' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


def test_parquet_columns_from_buffers_read_back_as_pyarrow_writes_them(jump, tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = jump.to_parquet(tmp_path / "j.parquet")
    table = pq.read_table(path)
    cols = jump._columns()
    assert table.column_names == list(cols)
    for name, values in cols.items():
        expected = pa.array(values)
        assert table.schema.field(name).type == expected.type, name
        got = table.column(name).to_numpy(zero_copy_only=False)
        if values.dtype.kind == "f":
            np.testing.assert_array_equal(got, values, err_msg=name)   # NaN where NaN
        else:
            assert list(got) == list(values), name
    assert jump.saturated is not None and jump.saturated.any()   # the bool column has Trues
    back = jumpbot.sim.Trajectory.from_parquet(path)
    assert np.array_equal(back.saturated, jump.saturated)
    assert list(back.phase) == list(jump.phase)
