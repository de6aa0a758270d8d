"""The type of a reproducible study, shared by the offline and online registries."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Study:
    """A reproducible study: ``run(quick)`` returns data, ``render(result)`` a table."""

    name: str
    description: str
    runner: Callable[[bool], dict[str, Any]]
    renderer: Callable[[dict[str, Any]], str]

    def run(self, quick: bool = False) -> dict[str, Any]:
        """Run the study (``quick``: reduced version) and return a JSON-serialisable dict."""
        out = self.runner(bool(quick))
        return {"study": self.name, "description": self.description, "quick": bool(quick),
                **out}

    def render(self, result: dict[str, Any]) -> str:
        """Readable text tables of a :meth:`run` result."""
        return self.renderer(result)
