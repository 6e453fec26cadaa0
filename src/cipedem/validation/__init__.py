"""Published reference data and the comparisons against it (docs/validation.md).

The data files live outside the package, in the project's shared ``validation`` folder
(``../shared/validation`` beside the repository).  One setting says where: the environment
variable ``CIPEDEM_VALIDATION`` (a directory), else that default.  :func:`data_path` names
the file and the setting when a file is missing.
"""
from __future__ import annotations

import os

import numpy as np

_REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
DEFAULT = os.path.join(os.path.dirname(_REPO), "shared", "validation")


def data_dir() -> str:
    return os.environ.get("CIPEDEM_VALIDATION", DEFAULT)


def data_path(name: str) -> str:
    path = os.path.join(data_dir(), name)
    if not os.path.exists(path):
        raise FileNotFoundError(f"validation data {name!r} not found in {data_dir()} "
                                "(set CIPEDEM_VALIDATION to the folder that holds it)")
    return path


def missing(names) -> str:
    """'' if every file of ``names`` is in :func:`data_dir`, else a message naming the missing
    ones and the setting: a case asks at start-up and skips its comparison, saying so (rather
    than fail at its very end, in the report)."""
    gone = [n for n in names if not os.path.exists(os.path.join(data_dir(), n))]
    if not gone:
        return ""
    return (f"validation data {', '.join(gone)} not found in {data_dir()} (set CIPEDEM_VALIDATION to the "
            f"folder that holds it)")


def table(name: str):
    """A reference CSV (header line, then rows) as a NumPy record array."""
    return np.genfromtxt(data_path(name), delimiter=",", names=True)
