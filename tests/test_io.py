"""Tables: validation, sorting, atomic writes, byte-identical reruns, clear read errors."""

from __future__ import annotations

import polars as pl
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from pipeline import io, schemas
from pipeline.errors import TableError


def _parts(n: int = 3, reverse: bool = True) -> pl.DataFrame:
    ids = list(range(n))[::-1] if reverse else list(range(n))
    return pl.DataFrame(
        {
            "part_id": ids,
            "vertices": [[[0.0, 0.0, float(i)], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] for i in ids],
            "faces": [[[0, 1, 2]] for _ in ids],
            "volume_m3": [float(i) for i in ids],
        },
        schema=schemas.CONVEX_PARTS.columns,
    )


def test_roundtrip_sorted_and_metadata(tmp_path):
    path = tmp_path / "parts.parquet"
    io.write_table(_parts(), "convex_parts", path, metadata={"mu": 0.5})
    df = io.read_table(path, "convex_parts")
    assert df["part_id"].to_list() == [0, 1, 2]
    assert df["volume_m3"].to_list() == [0.0, 1.0, 2.0]
    assert io.read_metadata(path, "convex_parts") == {"mu": 0.5}


def test_rewrite_is_byte_identical(tmp_path):
    a, b = tmp_path / "a.parquet", tmp_path / "b.parquet"
    io.write_table(_parts(reverse=True), "convex_parts", a)
    io.write_table(_parts(reverse=False), "convex_parts", b)
    assert a.read_bytes() == b.read_bytes()


def test_pose_column_is_fixed_size_4x4():
    assert schemas.POSE == pl.Array(pl.Float64, (4, 4))


def test_missing_column_named(tmp_path):
    with pytest.raises(TableError, match="lacks column.*volume_m3"):
        io.write_table(_parts().drop("volume_m3"), "convex_parts", tmp_path / "x.parquet")
    assert not (tmp_path / "x.parquet").exists()


def test_wrong_dtype_named(tmp_path):
    bad = _parts().with_columns(pl.col("volume_m3").cast(pl.Float32))
    with pytest.raises(TableError, match="column 'volume_m3'.*Float32"):
        io.write_table(bad, "convex_parts", tmp_path / "x.parquet")


def test_duplicate_key_rejected(tmp_path):
    dup = pl.concat([_parts(), _parts()])
    with pytest.raises(TableError, match="duplicate primary key"):
        io.write_table(dup, "convex_parts", tmp_path / "x.parquet")


def test_missing_file(tmp_path):
    with pytest.raises(TableError, match="not found"):
        io.read_table(tmp_path / "nope.parquet", "convex_parts")


def test_truncated_file_names_path(tmp_path):
    path = tmp_path / "parts.parquet"
    io.write_table(_parts(), "convex_parts", path)
    path.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])
    with pytest.raises(TableError, match=str(path)):
        io.read_table(path, "convex_parts")


def test_wrong_table_and_old_version(tmp_path):
    path = tmp_path / "parts.parquet"
    io.write_table(_parts(), "convex_parts", path)
    with pytest.raises(TableError, match="holds table 'convex_parts', expected 'objects'"):
        io.read_table(path, "objects")
    table = pq.read_table(path)
    meta = dict(table.schema.metadata)
    meta[b"pipeline.version"] = b"0"
    pq.write_table(table.replace_schema_metadata(meta), path)
    with pytest.raises(TableError, match="schema version 0"):
        io.read_table(path, "convex_parts")


def test_foreign_parquet_rejected(tmp_path):
    path = tmp_path / "foreign.parquet"
    pq.write_table(pa.table({"a": [1]}), path)
    with pytest.raises(TableError, match="expected 'convex_parts'"):
        io.read_table(path, "convex_parts")


def test_output_set_is_all_or_nothing(tmp_path):
    old = tmp_path / "parts.parquet"
    io.write_table(_parts(1), "convex_parts", old)
    before = old.read_bytes()
    with pytest.raises(RuntimeError), io.OutputSet() as out:
        out.table(_parts(3), "convex_parts", old)
        out.json(tmp_path / "side.json", {"a": 1})
        raise RuntimeError("killed half-way")
    assert old.read_bytes() == before
    assert not (tmp_path / "side.json").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["parts.parquet"]  # no temp files left


def test_atomic_path_leaves_old_file_on_error(tmp_path):
    target = tmp_path / "t.json"
    io.write_json(target, {"v": 1})
    with pytest.raises(ValueError), io.atomic_path(target) as tmp:
        tmp.write_text("half")
        raise ValueError
    assert target.read_text().strip().startswith("{")
    assert len(list(tmp_path.iterdir())) == 1


def test_sorted_duplicates_rejected(tmp_path):
    """A table already in key order is checked for duplicates in one pass over adjacent rows."""
    dup = pl.concat([_parts(reverse=False), _parts(reverse=False)]).sort("part_id")
    assert schemas.CONVEX_PARTS.sorted_by_key(dup)
    with pytest.raises(TableError, match="duplicate primary key"):
        io.write_table(dup, "convex_parts", tmp_path / "x.parquet")


def test_key_order_and_duplicates_match_sorting_and_hashing():
    """On random three-column keys with many ties (and some nulls), the one-pass checks agree
    with sorting (is the frame its own sort?) and with hashing (unique keys)."""
    import numpy as np

    schema = schemas.HANDOVER_PAIRS
    rng = np.random.default_rng(3)
    for trial in range(300):
        n = int(rng.integers(0, 12))
        cols = {c: rng.integers(0, 3, n) for c in ("handover_id", "grasp_left", "grasp_right")}
        df = pl.DataFrame(
            {**cols, "status": rng.choice(["ok", "arm_collision"], n)},
            schema=schema.columns,
        )
        if trial % 2:  # sorted frames, with and without duplicates
            df = df.sort(list(schema.key))
        if trial % 7 == 0 and n:
            first = pl.when(pl.int_range(n) == 0).then(None).otherwise(pl.col("grasp_left"))
            df = df.with_columns(first.alias("grasp_left"))
        keys = df.select(schema.key)
        has_null = any(keys[c].null_count() for c in schema.key)
        in_order = n < 2 or (not has_null and df.equals(df.sort(list(schema.key))))
        assert schema.sorted_by_key(df) == in_order
        assert schema._duplicate_key(df) == (keys.unique().height != n)


def test_reading_only_the_rows_of_a_value_equals_filtering_after_reading(tmp_path):
    """``where`` filters while the batches are read (more than one batch here): the same rows in
    the same order as reading all and filtering; an unknown column is one error naming it."""
    import numpy as np

    n = 150_000
    gen = np.random.default_rng(2)
    df = pl.DataFrame(
        {
            "handover_id": np.repeat(np.arange(n // 50), 50).astype(np.int32),
            "grasp_left": np.tile(np.arange(50), n // 50).astype(np.int32),
            "grasp_right": np.zeros(n, dtype=np.int32),
            "status": gen.choice(["ok", "arm_collision", "gripper_collision"], n),
        },
        schema=schemas.HANDOVER_PAIRS.columns,
    )
    path = tmp_path / "pairs.parquet"
    io.write_table(df, "handover_pairs", path)
    assert pq.ParquetFile(path).metadata.num_rows == n
    full = io.read_table(path, "handover_pairs")
    got = io.read_table(path, "handover_pairs", where=("status", "ok"))
    want = full.filter(pl.col("status") == "ok")
    assert 0 < got.height < n and got.equals(want)
    assert io.read_table(path, "handover_pairs", where=("status", "none")).height == 0
    with pytest.raises(TableError, match="has no column 'stat' to select on"):
        io.read_table(path, "handover_pairs", where=("stat", "ok"))


def test_reading_some_columns_of_the_rows_of_a_value(tmp_path):
    """``columns`` (with or without ``where``): those columns, in the order asked, of the same
    rows as reading all; the row count comes from the footer; a column the table lacks is one
    error naming it."""
    import numpy as np

    n = 150_000
    gen = np.random.default_rng(3)
    df = pl.DataFrame(
        {
            "handover_id": np.repeat(np.arange(n // 50), 50).astype(np.int32),
            "grasp_left": np.tile(np.arange(50), n // 50).astype(np.int32),
            "grasp_right": gen.integers(0, 50, n).astype(np.int32),
            "status": gen.choice(["ok", "arm_collision"], n),
        },
        schema=schemas.HANDOVER_PAIRS.columns,
    )
    path = tmp_path / "pairs.parquet"
    io.write_table(df, "handover_pairs", path)
    full = io.read_table(path, "handover_pairs")
    cols = ("grasp_right", "handover_id")
    got = io.read_table(path, "handover_pairs", where=("status", "ok"), columns=cols)
    assert got.columns == list(cols)
    assert got.equals(full.filter(pl.col("status") == "ok").select(cols))
    assert io.read_table(path, "handover_pairs", columns=cols).equals(full.select(cols))
    assert io.count_rows(path, "handover_pairs") == n
    with pytest.raises(TableError, match="lacks column"):
        io.read_table(path, "handover_pairs", columns=("grasp_id",))
