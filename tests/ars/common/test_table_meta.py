"""The shared parquet-table reader: rows plus decoded metadata, and integer metadata checked on read."""

from __future__ import annotations

import pandas as pd
import pytest

from ars.common import atomic
from ars.common.errors import ArsError
from ars.common.table_meta import TableFileError, TableFileMissing, int_meta, read_table


def test_reads_rows_and_decoded_metadata(tmp_path):
    path = atomic.write_parquet(tmp_path / "t.parquet", pd.DataFrame({"a": [1, 2]}), {"k": "v"})
    df, meta = read_table(path, "table")
    assert df["a"].tolist() == [1, 2] and meta["k"] == "v"


def test_missing_and_unreadable_files_are_named_errors(tmp_path):
    with pytest.raises(TableFileMissing, match=r"progress table .*nope.parquet does not exist; fix it"):
        read_table(tmp_path / "nope.parquet", "progress table", fix="; fix it")
    bad = tmp_path / "bad.parquet"
    bad.write_text("not parquet")
    with pytest.raises(TableFileError, match="is not a readable parquet file"):
        read_table(bad, "table")
    assert issubclass(TableFileMissing, FileNotFoundError)
    assert issubclass(TableFileError, ArsError) and issubclass(TableFileError, ValueError)


def test_int_meta_names_the_key_the_value_and_what_is_accepted():
    assert int_meta("f", {}, "k") is None
    assert int_meta("f", {"k": " 7"}, "k", lo=1) == 7
    assert int_meta("f", {"k": "-3"}, "k") == -3
    with pytest.raises(TableFileError, match=r"^f: metadata k='x' is not an integer$"):
        int_meta("f", {"k": "x"}, "k")
    with pytest.raises(TableFileError, match=r"^f: metadata k='0' is not a positive integer \(why\)$"):
        int_meta("f", {"k": "0"}, "k", lo=1, fix=" (why)")
    with pytest.raises(TableFileError, match=r"is not an integer >= 5"):
        int_meta("f", {"k": "4"}, "k", lo=5)
