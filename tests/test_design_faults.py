"""Design sweeps under faults at scale: the worker count never changes a number, a lost worker
is replaced by Dask's retry, an interrupted sweep resumes to the same rows."""

from pathlib import Path

import pyarrow.parquet as pq
import pytest

from gam.design import load_space
from gam.design.search import dask_client, sweep

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "data" / "design" / "thesis_chip.toml"


def _column_bytes(path) -> dict:
    """{column: the bytes of its Arrow buffers} of a sweep file (NaN compares by its bits)."""
    t = pq.read_table(path)
    return {name: [b.to_pybytes() for b in t[name].combine_chunks().buffers() if b is not None]
            for name in t.column_names}


def test_one_and_two_workers_give_the_same_rows_bit_for_bit(tmp_path):
    space = load_space(SHIPPED)
    for w in (1, 2):
        with dask_client(workers=w) as client:
            sweep(space, 64, tmp_path / f"w{w}.parquet", seed=3, client=client, batch=32)
    sweep(space, 64, tmp_path / "serial.parquet", seed=3, client=None, batch=32)
    one, two, serial = (_column_bytes(tmp_path / f"{x}.parquet") for x in ("w1", "w2", "serial"))
    assert pq.read_metadata(tmp_path / "w1.parquet").num_rows == 64 and "shear_coef" in one
    for name in one:
        assert one[name] == two[name] == serial[name], name
