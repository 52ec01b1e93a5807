"""The manifest: one JSON line a finished job, appended as the job ends, so a run that is
stopped at any moment leaves whole files and a record a rerun continues from.

A row is ``{"key", "index", "parameters", "status": "done", "outputs": [{"path",
"sha256", "bytes"}], "adapter", "seconds"}``, or ``{"key", "index", "parameters",
"status": "failed", "reason"}`` for a job whose values were refused. Each row is one
``write`` to a file opened for appending, after the job's files are in place; a line cut
short (a crash during that write) does not parse and is left out, and its job is done
again (the next row starts on a line of its own). A job is done when its row is there
and each file it names is on the disk with that SHA-256; else it runs again.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

NAME = "manifest.jsonl"


def sha256_of(path: Path) -> str:
    """The SHA-256 of a file's bytes (hex)."""
    digest = hashlib.sha256()
    with open(path, "rb") as file:
        for block in iter(lambda: file.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def read_rows(folder: Path) -> list[dict]:
    """The manifest's whole rows, in order (a line cut short is left out)."""
    path = Path(folder) / NAME
    if not path.exists():
        return []
    rows = []
    with open(path, encoding="utf-8", errors="replace") as file:
        for line in file:
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(row, dict) and isinstance(row.get("key"), str):
                rows.append(row)
    return rows


def finished(folder: Path) -> dict:
    """key -> the row of every job that needs no run: failed for its values, or done
    with each of its files on the disk as recorded."""
    folder = Path(folder)
    rows = {}
    for row in read_rows(folder):
        status = row.get("status")
        intact = status == "done" and _files_intact(folder, row.get("outputs", []))
        if status == "failed" or intact:
            rows[row["key"]] = row
    return rows


def _files_intact(folder: Path, outputs) -> bool:
    for output in outputs:
        path = folder / output.get("path", "")
        if not path.is_file() or path.stat().st_size != output.get("bytes"):
            return False
        if sha256_of(path) != output.get("sha256"):
            return False
    return bool(outputs)


def append(folder: Path, row: dict) -> None:
    """Add ``row`` to the manifest as one line, in one write, on the disk before it
    returns."""
    path = Path(folder) / NAME
    data = (json.dumps(row, sort_keys=True) + "\n").encode()
    if path.exists() and path.stat().st_size:
        with open(path, "rb") as file:  # a line cut short must not swallow this one
            file.seek(-1, os.SEEK_END)
            if file.read(1) != b"\n":
                data = b"\n" + data
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)
    try:
        written = os.write(fd, data)
        if written != len(data):  # a full disk: the line is cut, and not read back
            raise OSError(28, "No space left on device", str(path))
        os.fsync(fd)
    finally:
        os.close(fd)
