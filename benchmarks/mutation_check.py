"""A small mutation check: does the test suite notice when one thing in the code is wrong?

Each named mutation swaps, perturbs or drops one thing in a COPY of the project (the
working tree is never touched), then runs the tests that should catch it and reports
which of them fail. A mutation that no test catches is a gap in the tests. Not run in CI
(each mutation costs a test run); run it after changing the numerics::

    .venv/bin/python benchmarks/mutation_check.py            # every mutation
    .venv/bin/python benchmarks/mutation_check.py swap-kappa-mu

The output is a Markdown table (docs/testing.md records one run).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutation:
    """Replace ``old`` (which must occur exactly once) by ``new`` in ``path``."""

    name: str
    what: str
    path: str
    old: str
    new: str
    tests: tuple[str, ...]


MUTATIONS = (
    Mutation("swap-kappa-mu", "exact rule: kappa and mu swapped in the fit weights",
             "jacobidiff/designs.py",
             "fit_weights(positions, 0.5 / n_int, mu, kappa)",
             "fit_weights(positions, 0.5 / n_int, kappa, mu)",
             ("tests/test_discretization.py", "tests/test_designs.py")),
    Mutation("kernel-constant", "kernel constant C_i: factor (mu+kappa+2n+2i+1) off by one",
             "jacobidiff/polynomials.py",
             "np.log(mu + kappa + 2 * n + 2 * i + 1)",
             "np.log(mu + kappa + 2 * n + 2 * i + 2)",
             ("tests/test_polynomials.py", "tests/test_discretization.py")),
    Mutation("trapezoid-ends", "trapezoidal rule: full weight at the window ends",
             "jacobidiff/discretization.py",
             "        c = np.ones(n_intervals + 1)\n        c[[0, -1]] = 0.5\n",
             "        c = np.ones(n_intervals + 1)\n        c[[0, -1]] = 1.0\n",
             ("tests/test_discretization.py",)),
    Mutation("edge-scaling", "shrink edges: the power-of-two scaling not undone",
             "jacobidiff/discretization.py",
             "return np.asarray(np.ldexp(scaled, exponent))",
             "return np.asarray(scaled)",
             ("tests/test_edges.py", "tests/fuzz/test_fuzz_apply.py")),
    Mutation("q-limit", "domain: the q <= 50 limit dropped",
             "jacobidiff/designs.py",
             'check.integer("q", self.q, low=0, high=check.MAX_Q)',
             'check.integer("q", self.q, low=0)',
             ("tests/fuzz/test_fuzz_constructors.py",)),
    Mutation("checker-sign", "testing checker: dz/dt with the wrong sign",
             "jacobidiff/testing.py",
             "dz_dt = -2 * np.longdouble(fs) / span",
             "dz_dt = 2 * np.longdouble(fs) / span",
             ("tests/test_testing.py",)),
    Mutation("mf-exact-dropped", "modulating functions: rule='exact' without its correction",
             "modfunc/base.py",
             'return self._moment_corrected(w, k) if rule == "exact" else w',
             "return w",
             ("tests/test_modfunc_exact_rule.py",)),
    Mutation("mf-smf-exponent", "SMF: derivative coefficients with l - 1 instead of l",
             "modfunc/smf.py",
             "coef = _sine_power_coefficients(power, k)",
             "coef = _sine_power_coefficients(power - 1, k)",
             ("tests/test_modfunc_functions.py", "tests/test_modfunc_exact_rule.py")),
)


def _copy_project(dest: Path) -> None:
    ignore = shutil.ignore_patterns(".git", ".venv", "__pycache__", "*.pyc", "figures",
                                    ".hypothesis", "_build")
    for item in ROOT.iterdir():
        if item.name in (".git", ".venv", "figures", ".hypothesis"):
            continue
        target = dest / item.name
        if item.is_dir():
            shutil.copytree(item, target, ignore=ignore)
        else:
            shutil.copy2(item, target)


def run(mutation: Mutation) -> tuple[list[str], float]:
    """Failing test ids with ``mutation`` applied to a fresh copy, and the seconds taken."""
    with tempfile.TemporaryDirectory(prefix="mutation-") as tmp:
        copy = Path(tmp)
        _copy_project(copy)
        path = copy / mutation.path
        text = path.read_text()
        if text.count(mutation.old) != 1:
            raise SystemExit(f"{mutation.name}: the code to mutate occurs "
                             f"{text.count(mutation.old)} times in {mutation.path}; update "
                             "the mutation")
        path.write_text(text.replace(mutation.old, mutation.new))
        env = {**os.environ, "PYTHONPATH": str(copy), "HYPOTHESIS_PROFILE": "ci"}
        start = time.perf_counter()
        done = subprocess.run(
            [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-rf",
             "--no-header", *mutation.tests], cwd=copy, env=env, capture_output=True,
            text=True, check=False)
        seconds = time.perf_counter() - start
    failed = sorted({m.group(1).split("[")[0] for m in
                     re.finditer(r"^FAILED (\S+)", done.stdout, re.M)})
    if done.returncode not in (0, 1):
        failed = failed or [f"(pytest exit {done.returncode})"]
    return failed, seconds


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="mutations to run (default: all)")
    args = parser.parse_args(argv)
    chosen = [m for m in MUTATIONS if not args.names or m.name in args.names]
    print("| mutation | what | caught by | s |")
    print("|---|---|---|---|")
    missed = 0
    for m in chosen:
        failed, seconds = run(m)
        missed += not failed
        caught = "<br>".join(f"`{f}`" for f in failed) if failed else "**not caught**"
        print(f"| {m.name} | {m.what} | {caught} | {seconds:.0f} |", flush=True)
    print(f"\n{len(chosen) - missed} of {len(chosen)} mutations caught.")
    return 1 if missed else 0


if __name__ == "__main__":
    raise SystemExit(main())
