"""Extension points: lower layers declare a capability, higher layers provide it.

``Filter.cutoff``, ``Filter.error_bounds``, ``FIRFilter.export`` / ``quantize``,
``FrequencyResponse.cutoff`` / ``plot`` and the array types ``Filter.apply`` accepts (dask)
are implemented by modules of higher layers (analysis, adapters). Those modules register
their implementation here when ``jacobidiff`` is imported, so the filter layer never imports
them and the import graph stays acyclic (dependency inversion). The functions themselves
(``cutoff(f)``, ``error_bounds(f)``, ``bode_plot``, ``export_filter``, ``quantize``) are the
primary API; the methods are conveniences.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

__all__ = ["ArrayAdapter", "array_adapter", "extension", "register_array_adapter",
           "register_filter_extension"]


class ArrayAdapter(NamedTuple):
    """How :meth:`FIRFilter.apply` handles an array type of a higher layer (e.g. dask).

    ``accepts(x)`` says whether ``x`` is of that type (without importing its library);
    ``apply(filter, x, axis, edges)`` filters it and returns the same kind of array.
    """

    accepts: Callable[[Any], bool]
    apply: Callable[[Any, Any, int, str], Any]


_ARRAY_ADAPTERS: list[ArrayAdapter] = []
_FILTER_EXTENSIONS: dict[str, Callable[..., Any]] = {}


def register_array_adapter(adapter: ArrayAdapter) -> None:
    """Let :meth:`Filter.apply` accept another array type (used by ``jacobidiff.chunked``)."""
    if adapter not in _ARRAY_ADAPTERS:
        _ARRAY_ADAPTERS.append(adapter)


def array_adapter(x: Any) -> ArrayAdapter | None:
    """The registered adapter that accepts ``x``, or ``None`` for in-memory arrays."""
    for adapter in _ARRAY_ADAPTERS:
        if adapter.accepts(x):
            return adapter
    return None


def register_filter_extension(name: str, function: Callable[..., Any]) -> None:
    """Provide the implementation of the method ``name`` (``cutoff``, ``error_bounds``,
    ``export``, ``quantize``, ``response_cutoff``, ``response_plot``)."""
    _FILTER_EXTENSIONS[name] = function


def extension(name: str) -> Callable[..., Any]:
    """The registered implementation of ``name``."""
    try:
        return _FILTER_EXTENSIONS[name]
    except KeyError:
        raise RuntimeError(f"{name} is provided by a jacobidiff module that is "
                           "not installed or not imported") from None
