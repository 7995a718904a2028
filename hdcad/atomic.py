"""Atomic output: files appear complete or not at all.

:class:`OutputSet` collects every file of one command in a temporary folder next to the
destination and moves them into place only when all were written; on error nothing new is left.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path


class OutputSet:
    """Context manager: ``with OutputSet(out_dir) as out: out.path("a.json").write_text(...)``."""

    def __init__(self, directory: str | Path):
        self.directory = Path(directory)
        self._tmp: Path | None = None
        self.written: list[Path] = []
        self._created_dir = False

    def __enter__(self) -> "OutputSet":
        if self.directory.exists() and not self.directory.is_dir():
            raise NotADirectoryError(f"output path {self.directory} exists and is not a folder")
        parent = self.directory.parent if self.directory.parent != Path("") else Path(".")
        parent.mkdir(parents=True, exist_ok=True)
        self._tmp = Path(tempfile.mkdtemp(prefix=".hdcad-", dir=parent))
        return self

    def path(self, name: str) -> Path:
        """Temporary path for output file ``name``."""
        assert self._tmp is not None
        return self._tmp / name

    def __exit__(self, exc_type, exc, tb):
        assert self._tmp is not None
        try:
            if exc_type is None:
                if not self.directory.exists():
                    self.directory.mkdir(parents=True)
                    self._created_dir = True
                for item in sorted(self._tmp.iterdir()):
                    target = self.directory / item.name
                    os.replace(item, target)
                    self.written.append(target)
        finally:
            shutil.rmtree(self._tmp, ignore_errors=True)
        return False


def write_file_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file beside it (complete or not at all)."""
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(f"output path {path} is a folder; give a file name")
    parent = path.parent if path.parent != Path("") else Path(".")
    parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".hdcad-", dir=parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)                 # mkstemp makes 0600; a normal file's mode
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
