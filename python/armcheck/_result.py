"""The result of a check: the CLI's ``--json`` document as an object."""

from __future__ import annotations

import json
from typing import Any, Dict, Optional

import numpy as np


class Result:
    """A check's report: its attributes are the keys of the CLI's ``--json``
    (same names, same values), ``to_dict()`` and ``to_json()`` give the
    document back, ``str()`` is the CLI's text where the library renders it
    (``derive``, ``simulate``), else the document. Some checks add numpy arrays the
    document leaves out (``log_check``'s ``predicted``, ``simulate``'s ``trajectories``): attributes too, not
    in ``to_dict()``. Pickles as its document, text and arrays."""

    def __init__(
        self,
        command: str,
        document: Dict[str, Any],
        text: Optional[str] = None,
        arrays: Optional[Dict[str, Any]] = None,
    ) -> None:
        self._command = command
        self._document = document
        self._text = text
        self._arrays = arrays if arrays is not None else {}

    @property
    def command(self) -> str:
        """The CLI command whose ``--json`` this is (``audit``, …)."""
        return self._command

    def __getattr__(self, key: str) -> Any:
        if key.startswith("_"):
            raise AttributeError(key)
        if key in self._arrays:
            return self._arrays[key]
        try:
            return self._document[key]
        except KeyError:
            raise AttributeError(
                f"{self._command} result has no key {key!r}; its keys are {sorted(self._document)}"
            ) from None

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self._document) | set(self._arrays))

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Result)
            and other._command == self._command
            and other._document == self._document
            and other._text == self._text
            and _same_arrays(other._arrays, self._arrays)
        )

    def to_dict(self) -> Dict[str, Any]:
        """The document (a deep copy)."""
        copy: Dict[str, Any] = json.loads(self.to_json())
        return copy

    def to_json(self, indent: int | None = None) -> str:
        """The document as JSON text, as ``armcheck COMMAND --json`` prints it."""
        return json.dumps(self._document, indent=indent, ensure_ascii=False)

    def __str__(self) -> str:
        return self._text if self._text is not None else self.to_json(indent=2)

    def __repr__(self) -> str:
        return f"<armcheck.Result of {self._command}: keys {list(self._document)}>"

    def __getstate__(self) -> Dict[str, Any]:
        return {
            "command": self._command,
            "document": self._document,
            "text": self._text,
            "arrays": self._arrays,
        }

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self._command = state["command"]
        self._document = state["document"]
        self._text = state["text"]
        self._arrays = state.get("arrays", {})


def _same_arrays(a: Any, b: Any) -> bool:
    """Whether two nests of dicts and numpy arrays hold equal values."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same_arrays(a[k], b[k]) for k in a)
    return bool(np.array_equal(a, b))
