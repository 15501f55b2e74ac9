"""The study's table and its Parquet file: schema, part files written as results arrive, resume.

With ``out="results.parquet"`` the results are written, as they arrive, into part files in the
folder ``results.parquet.parts/`` beside it; each part is written under a temporary name and
renamed (atomic on POSIX), so a study killed at any moment leaves only whole parts. At the end the
parts and any earlier file are consolidated into ``results.parquet`` (again written under a
temporary name and renamed) and the folder is removed. A rerun reads the file and the parts and
evaluates only the designs whose ``design_id`` is in neither.

The pose sample (:class:`~paminsa_pin.study.metrics.PoseSample`) is stored in every file's
Parquet metadata under the key ``paminsa_study`` and must match on resume.
"""

from __future__ import annotations

import json
import os
import shutil
import uuid
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from .design import BALANCE
from .metrics import METRICS

META_KEY = b"paminsa_study"
HEAD = ("design_id", "status", "error")


def to_frame(rows: list[dict], variables: tuple[str, ...]) -> pd.DataFrame:
    """The table of ``rows``: design_id, status, error, the variables, the metrics, fixed dtypes.

    str columns for the ids, statuses, messages and the balancing option; float64 for the design
    variables; nullable Float64 for the metrics (``<NA>`` where not evaluated, never NaN).
    """
    columns = {name: [row[name] for row in rows] for name in (*HEAD, *variables, *METRICS)}
    frame = pd.DataFrame(columns)
    dtypes = {name: "str" for name in HEAD} | {name: "Float64" for name in METRICS}
    return frame.astype(dtypes | {name: ("str" if name == BALANCE else "float64") for name in variables})


def _write(frame: pd.DataFrame, path: Path, meta: dict) -> None:
    table = pa.Table.from_pandas(frame, preserve_index=False)
    table = table.replace_schema_metadata({**(table.schema.metadata or {}), META_KEY: json.dumps(meta).encode()})
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    with tmp.open("wb") as fh:
        pq.write_table(table, fh)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def read_metadata(path: str | Path) -> dict:
    """The pose sample stored with a study's Parquet file (``PoseSample.metadata()``)."""
    meta = pq.read_schema(path).metadata or {}
    if META_KEY not in meta:
        raise ValueError(f"{path} is not a paminsa study table (no '{META_KEY.decode()}' metadata)")
    return json.loads(meta[META_KEY])


class ResultStore:
    """The Parquet file ``out`` of a study, its part folder, and the rows already in them.

    Parameters
    ----------
    out : str or Path
        The consolidated table (``.parquet``); parts go to ``<out>.parts/``.
    meta : dict
        The study's pose-sample metadata, written into every file and checked on resume.
    """

    def __init__(self, out: str | Path, meta: dict):
        self.out = Path(out)
        self.parts = self.out.with_name(self.out.name + ".parts")
        self.meta = meta

    def _files(self) -> list[Path]:
        parts = sorted(self.parts.glob("part-*.parquet")) if self.parts.is_dir() else []
        return ([self.out] if self.out.exists() else []) + parts

    def done(self) -> dict[str, dict]:
        """Rows already persisted (the file, then the parts), by design_id: id, status, error, metrics.

        Raises ``ValueError`` (before anything is evaluated) if a file was computed with another
        pose sample.
        """
        rows: dict[str, dict] = {}
        for path in self._files():
            stored = read_metadata(path)
            if stored != self.meta:
                raise ValueError(f"{path} was computed with the pose sample {stored}, this study uses "
                                 f"{self.meta}: use another out= or remove it")
            frame = pd.read_parquet(path, columns=[*HEAD, *METRICS])
            for row in frame.to_dict("records"):
                rows.setdefault(row["design_id"], row)
        return rows

    def append(self, frame: pd.DataFrame) -> None:
        """Persist newly evaluated rows as one more part file (atomic)."""
        self.parts.mkdir(parents=True, exist_ok=True)
        _write(frame, self.parts / f"part-{uuid.uuid4().hex}.parquet", self.meta)

    def consolidate(self, table: pd.DataFrame) -> None:
        """Write the study's table as ``out`` (atomic), then remove the part folder."""
        self.out.parent.mkdir(parents=True, exist_ok=True)
        _write(table, self.out, self.meta)
        if self.parts.is_dir():
            shutil.rmtree(self.parts)
        for stale in self.out.parent.glob(f".{self.out.name}.*.tmp"):  # a consolidation killed mid-write
            stale.unlink()
