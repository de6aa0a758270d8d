"""Compile generated C with the system compiler and call it through ctypes (test helper).

Every build uses the flags of the issue, ``cc -std=c99 -Wall -Wextra -Werror -O2``, so a
warning in the generated code fails the test. Without a compiler the tests skip.
"""

from __future__ import annotations

import ctypes
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-O2"]
CTYPES = {"double": (ctypes.c_double, np.float64), "float": (ctypes.c_float, np.float32),
          "q15": (ctypes.c_int16, np.int16), "q31": (ctypes.c_int32, np.int32)}


def compiler() -> str:
    """Path of ``cc``; skips the test when there is none."""
    cc = shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler: 'cc' is not on PATH (the generated C is checked in CI)")
    return cc


def build(directory: Path, sources: list[str], lib: str = "libfilter.so") -> ctypes.CDLL:
    """Compile ``sources`` (in ``directory``) to a shared library and load it."""
    cc = compiler()
    out = directory / lib
    cmd = [cc, *CFLAGS, "-shared", "-fPIC", "-I", str(directory), "-o", str(out),
           *[str(directory / s) for s in sources]]
    run = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if run.returncode != 0:
        raise AssertionError(f"compilation failed: {' '.join(cmd)}\n{run.stderr}")
    return ctypes.CDLL(str(out))


def driver(name: str, ctype: str, out_type: str | None = None) -> str:
    """C source of ``run(x, y, n)``: init, then process_block, and ``run_reset``."""
    out_type = out_type or ctype
    return f"""#include <stddef.h>
#include "{name}.h"

void run(const {ctype} *x, {out_type} *y, size_t n)
{{
    {name}_state s;
    {name}_init(&s);
    {name}_process_block(&s, x, y, n);
}}

void run_steps_after_reset({ctype} x0, const {ctype} *x, {out_type} *y, size_t n)
{{
    size_t i;
    {name}_state s;
    {name}_reset(&s, x0);
    for (i = 0; i < n; ++i) {{
        y[i] = {name}_step(&s, x[i]);
    }}
}}
"""


def call(lib: ctypes.CDLL, function: str, x: np.ndarray, dtype: str,
         *head: object) -> np.ndarray:
    """Call ``function(*head, x, y, n)`` of ``lib`` on ``x`` and return ``y``."""
    ctype, npt = CTYPES[dtype]
    xs = np.ascontiguousarray(x, dtype=npt)
    ys = np.zeros_like(xs)
    fn = getattr(lib, function)
    fn.restype = None
    args = [ctype(v) for v in head]  # type: ignore[arg-type]
    fn(*args, xs.ctypes.data_as(ctypes.POINTER(ctype)), ys.ctypes.data_as(ctypes.POINTER(ctype)),
       ctypes.c_size_t(xs.size))
    return ys
