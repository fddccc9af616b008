"""Reading and writing the pipeline's files: validated Parquet tables, JSON, meshes.

Every write goes to a temporary file beside the target and is renamed into place, so a killed
stage leaves the old output or none. :class:`OutputSet` does the same for a stage's several
files at once: nothing is renamed until every file has been written.
Parquet files are zstd-compressed, sorted by the table's primary key, and carry the table name
and schema version in their metadata, so a rerun gives byte-identical files.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

import polars as pl
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq
import trimesh

from pipeline import schemas
from pipeline.errors import InputError, TableError

_META_TABLE = b"pipeline.table"
_META_VERSION = b"pipeline.version"
_META_USER = b"pipeline.metadata"


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_umask()


def _temp_beside(target: Path) -> Path:
    """An empty temporary file in ``target``'s folder, with ordinary file permissions."""
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    os.close(fd)
    os.chmod(tmp, _FILE_MODE)
    return Path(tmp)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` if the block succeeds."""
    target = Path(path)
    tmp_path = _temp_beside(target)
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    finally:
        tmp_path.unlink(missing_ok=True)


class OutputSet:
    """Write several files of one stage, then rename them all into place together.

    >>> with OutputSet() as out:
    ...     out.table(df, "grasps", path)
    ...     out.file(stl_path, lambda p: mesh.export(p))

    If anything raises inside the block, no target is touched.
    """

    def __init__(self) -> None:
        self._pending: list[tuple[Path, Path]] = []

    def __enter__(self) -> OutputSet:
        return self

    def file(self, path: str | os.PathLike[str], writer: Callable[[Path], Any]) -> None:
        target = Path(path)
        tmp = _temp_beside(target)
        self._pending.append((tmp, target))
        writer(tmp)

    def table(
        self,
        df: pl.DataFrame,
        table: str,
        path: str | os.PathLike[str],
        metadata: dict[str, Any] | None = None,
    ) -> None:
        arrow = _prepare(df, table, Path(path), metadata)
        self.file(path, lambda tmp: _write_arrow(arrow, tmp))

    def json(self, path: str | os.PathLike[str], obj: Any) -> None:
        self.file(path, lambda tmp: tmp.write_text(_dumps(obj)))

    def __exit__(self, exc_type: object, exc: object, tb: object) -> None:
        try:
            if exc_type is None:
                for tmp, target in self._pending:
                    os.replace(tmp, target)
        finally:
            for tmp, _ in self._pending:
                tmp.unlink(missing_ok=True)


def _dumps(obj: Any) -> str:
    return json.dumps(obj, indent=2, sort_keys=True) + "\n"


def _prepare(df: pl.DataFrame, table: str, path: Path, metadata: dict[str, Any] | None) -> pa.Table:
    schema = schemas.get(table)
    df = schema.validate(df, str(path))
    if schema.key and not schema.sorted_by_key(df):  # stages mostly build them sorted
        df = df.sort(list(schema.key), maintain_order=True)
    arrow = df.to_arrow()
    meta = {
        _META_TABLE: table.encode(),
        _META_VERSION: str(schema.version).encode(),
        _META_USER: json.dumps(metadata or {}, sort_keys=True).encode(),
    }
    return arrow.replace_schema_metadata(meta)


def _write_arrow(arrow: pa.Table, path: Path) -> None:
    pq.write_table(arrow, path, compression="zstd", write_statistics=False)


def write_table(
    df: pl.DataFrame,
    table: str,
    path: str | os.PathLike[str],
    metadata: dict[str, Any] | None = None,
) -> Path:
    """Validate ``df`` against table ``table``, sort by its key and write it atomically.

    ``metadata`` (JSON-serialisable) is stored in the file and read by :func:`read_metadata`.
    """
    arrow = _prepare(df, table, Path(path), metadata)
    with atomic_path(path) as tmp:
        _write_arrow(arrow, tmp)
    return Path(path)


def _open(path: Path, table: str) -> pq.ParquetFile:
    if not path.exists():
        raise TableError(f"{path}: table '{table}' not found (run its stage first)")
    try:
        return pq.ParquetFile(path)
    except Exception as exc:  # pyarrow raises several types for corrupted files
        raise TableError(f"{path}: not a readable Parquet file ({exc})") from None


def _check_header(pf: pq.ParquetFile, path: Path, table: str) -> dict[bytes, bytes]:
    meta = pf.schema_arrow.metadata or {}
    found = meta.get(_META_TABLE, b"").decode()
    if found != table:
        raise TableError(f"{path}: holds table '{found or '?'}', expected '{table}'")
    version = int(meta.get(_META_VERSION, b"0"))
    expected = schemas.get(table).version
    if version != expected:
        raise TableError(
            f"{path}: table '{table}' has schema version {version}, this code reads version "
            f"{expected}; rerun the stage that writes it"
        )
    return meta


def read_table(
    path: str | os.PathLike[str],
    table: str,
    where: tuple[str, Any] | None = None,
    columns: Sequence[str] | None = None,
) -> pl.DataFrame:
    """Read and validate a table; errors name the file and the column.

    ``where = (column, value)``: only the rows whose ``column`` equals ``value``, filtered
    while the row groups are read (a stage that needs the feasible rows of a 10^8-row table
    never holds the others), in the file's order. ``columns``: only these columns (validated
    alone: their dtypes, not the whole table's key), so a reader of two columns of a wide
    10^8-row table holds those two.
    """
    path = Path(path)
    pf = _open(path, table)
    _check_header(pf, path, table)
    names = pf.schema_arrow.names
    if where is not None and where[0] not in names:
        raise TableError(f"{path}: table '{table}' has no column '{where[0]}' to select on")
    missing = [c for c in columns or () if c not in names]
    if missing:
        raise TableError(f"{path}: table '{table}' lacks column(s) {', '.join(missing)}")
    schema = schemas.get(table) if columns is None else schemas.get(table).subset(columns)
    on = [] if where is None else [where[0]]
    wanted = None if columns is None else list(dict.fromkeys([*columns, *on]))
    try:
        if where is None:
            df = pl.from_arrow(pf.read(columns=wanted))
        else:
            arrow = pf.schema_arrow
            fields = arrow if wanted is None else pa.schema([arrow.field(c) for c in wanted])
            batches = (
                b.filter(pc.equal(b.column(where[0]), where[1]))
                for b in pf.iter_batches(columns=wanted)
            )
            df = pl.from_arrow(pa.Table.from_batches(batches, schema=fields))
    except TableError:
        raise
    except Exception as exc:
        raise TableError(f"{path}: corrupted table '{table}' ({exc})") from None
    assert isinstance(df, pl.DataFrame)
    if columns is not None:
        df = df.select(columns)
    return schema.validate(df, str(path))


def count_rows(path: str | os.PathLike[str], table: str) -> int:
    """How many rows a table has (from its Parquet footer: nothing is read)."""
    path = Path(path)
    pf = _open(path, table)
    _check_header(pf, path, table)
    return int(pf.metadata.num_rows)


def read_metadata(path: str | os.PathLike[str], table: str) -> dict[str, Any]:
    """The metadata dict stored by :func:`write_table`."""
    path = Path(path)
    pf = _open(path, table)
    meta = _check_header(pf, path, table)
    return dict(json.loads(meta.get(_META_USER, b"{}")))


def write_json(path: str | os.PathLike[str], obj: Any) -> Path:
    with atomic_path(path) as tmp:
        tmp.write_text(_dumps(obj))
    return Path(path)


def _check_binary_stl_size(path: Path) -> None:
    """A binary STL is 84 + 50 n bytes for the n triangles its header declares: a shorter one
    was cut off (a copy or download stopped), which trimesh reports as holding no triangles."""
    size = path.stat().st_size
    with open(path, "rb") as fh:
        head = fh.read(1084)
    body = head[84:]
    text = all(32 <= b < 127 or b in b"\r\n\t" for b in body)  # ASCII STL or not an STL
    if size < 84 or not body or text:
        return
    n = int.from_bytes(head[80:84], "little")
    if size < 84 + 50 * n:
        raise InputError(
            f"{path}: truncated file: {size:,} of {84 + 50 * n:,} bytes? (its header declares "
            f"{n:,} triangles)"
        )


MESH_SUFFIXES = (".stl", ".obj", ".ply", ".glb", ".gltf", ".off")


def load_mesh_file(path: str | os.PathLike[str]) -> trimesh.Trimesh:
    """Load one mesh file with trimesh (scenes are concatenated), no processing.

    Raises :class:`InputError` naming the file for a missing, empty or unreadable mesh.
    """
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: mesh file not found")
    if path.suffix.lower() not in MESH_SUFFIXES:
        formats = ", ".join(MESH_SUFFIXES)
        raise InputError(f"{path}: unsupported mesh format '{path.suffix}'; use one of {formats}")
    if path.stat().st_size == 0:
        raise InputError(f"{path}: mesh file is empty")
    if path.suffix.lower() == ".stl":
        _check_binary_stl_size(path)
    try:
        loaded = trimesh.load(path, force="mesh", process=False)
    except Exception as exc:  # trimesh raises many types for malformed files
        raise InputError(f"{path}: not a readable mesh ({type(exc).__name__}: {exc})") from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise InputError(f"{path}: mesh file holds no triangles")
    return loaded
