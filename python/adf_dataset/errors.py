"""The module's one exception type, worded like adf's own errors: `<file>: <field>: <what>`."""

from __future__ import annotations

import os


class DatasetError(ValueError):
    """Bad input: a missing dataset, a missing or malformed file. `path` names the file."""

    def __init__(self, path: os.PathLike | str, field: str, what: str):
        self.path = os.fspath(path)
        self.field = field
        self.what = what
        super().__init__(f"{self.path}: {field}: {what}" if field else f"{self.path}: {what}")


class MissingFileError(DatasetError, FileNotFoundError):
    """A file the dataset needs does not exist (also a FileNotFoundError)."""
