# Run by every kernel `make notebooks` and the notebook tests start (IPYTHONDIR points here).
# The executed notebooks are what the book shows a reader: tables in full, long notes unshortened
# (the book wraps or scrolls them), rather than pandas' interactive defaults that cut a table to
# 20 columns with "…" and a cell to 50 characters.
try:
    import pandas as _pd
except ImportError:  # pragma: no cover - pandas is in the pinned environment
    pass
else:
    _pd.set_option("display.max_columns", None)
    _pd.set_option("display.max_colwidth", None)
    _pd.set_option("display.max_rows", None)
    _pd.set_option("display.width", None)
    del _pd
