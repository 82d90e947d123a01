"""``save_figure``: one layout for every file it writes (the box ``bbox_inches="tight"`` gives),
and, in a notebook kernel set up by ``use_style``, the saved PNG shown once under its cell, after
the cell's result, at the size the inline backend draws — not drawn again by that backend."""

from __future__ import annotations

import base64
import io
import struct

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from gam.plotting import save_figure, tight_bbox  # noqa: E402


def _png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def _figure():
    fig, axes = plt.subplots(1, 2, figsize=(6, 3))
    axes[0].plot([0, 1], [0, 1], label="a line")
    axes[1].set_ylabel("a long label, N", fontsize=14)
    fig.suptitle("a title far above the panels", y=1.15)
    fig.legend(loc="lower center", bbox_to_anchor=(0.5, -0.25))
    return fig


def test_one_box_for_every_format_is_savefigs_tight_box(tmp_path):
    fig = _figure()
    try:
        png, pdf = save_figure(fig, tmp_path, "x")
        ref = io.BytesIO()
        fig.savefig(ref, format="png", dpi=150, bbox_inches="tight")
        # the title, legend and label lie outside the figure: a box that missed one of them
        # would be tens of pixels smaller; hinting at another resolution moves it by a few
        got, want = _png_size(png.read_bytes()), _png_size(ref.getvalue())
        assert all(abs(g - w) <= 4 for g, w in zip(got, want, strict=True)), (got, want)
        assert got[1] > 3 * 150 * 1.2                      # taller than the 3 in figure
        box = tight_bbox(fig)
        media = [float(v) for v in pdf.read_bytes().split(b"/MediaBox [")[1].split(b"]")[0]
                 .split()]
        assert media[2] == pytest.approx(box.width * 72, abs=0.01)
        assert media[3] == pytest.approx(box.height * 72, abs=0.01)
    finally:
        plt.close(fig)


CELL = """\
import matplotlib.pyplot as plt
from IPython.display import Markdown
from gam.plotting import save_figure, use_style
use_style()
fig, ax = plt.subplots(figsize=(4, 3))
ax.plot([0, 1], [1, 0])
other, ax2 = plt.subplots(figsize=(2, 2))
ax2.plot([0, 1])
save_figure(fig, {out!r}, "saved")
Markdown("the cell's result")
"""


@pytest.mark.notebooks
def test_a_saved_figure_is_shown_once_as_its_png_after_the_result(tmp_path):
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(CELL.format(out=str(tmp_path))),
                nbformat.v4.new_code_cell("1")]
    NotebookClient(nb, kernel_name="python3", timeout=120).execute()
    outs = nb.cells[0].outputs
    kinds = [o.output_type for o in outs]
    images = [o for o in outs if "image/png" in o.get("data", {})]
    assert kinds[0] == "execute_result" and len(images) == 2, kinds
    unsaved, saved = images                     # the inline backend's flush comes first
    png = (tmp_path / "figures" / "saved.png").read_bytes()
    assert base64.b64decode(saved.data["image/png"]) == png
    w, h = _png_size(png)
    shown = saved.metadata["image/png"]
    assert (shown["width"], shown["height"]) == (round(w * 100 / 150), round(h * 100 / 150))
    assert saved.data["text/plain"].startswith("<Figure size 400x300")
    assert _png_size(base64.b64decode(unsaved.data["image/png"]))[0] < 250   # 2 in at 100 dpi
    assert not nb.cells[1].outputs[0].get("data", {}).get("image/png")      # shown once
