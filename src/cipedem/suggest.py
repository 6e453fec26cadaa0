"""The closest match to a misspelt name, for one-line error messages.

``cipedem run dambreak`` or a case's ``--cels 60`` should say what was probably meant in
one line, not list everything or bury the hint under a usage text.  :func:`closest` is
:func:`difflib.get_close_matches` with one candidate; :func:`hint` is the sentence.
"""
from __future__ import annotations

import difflib
from typing import Iterable, Optional


def closest(word: str, candidates: Iterable[str], cutoff: float = 0.6) -> Optional[str]:
    """The candidate most like ``word`` (difflib's ratio ≥ ``cutoff``), or None.  An option
    given as ``--name=value`` is compared by its name."""
    key = word.split("=", 1)[0] if word.startswith("-") else word
    got = difflib.get_close_matches(key, list(candidates), n=1, cutoff=cutoff)
    return got[0] if got else None


def hint(word: str, candidates: Iterable[str]) -> str:
    """``"; did you mean X?"`` for the closest candidate, or ``""`` when none is close."""
    best = closest(word, candidates)
    return f"; did you mean {best}?" if best else ""
