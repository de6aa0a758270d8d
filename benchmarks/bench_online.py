"""Per-update cost of the chapter-5 simplified-model estimator (goal <= 100 us at 1 kHz).

Run: ``python benchmarks/bench_online.py`` (writes the ``online`` section of RESULTS.md;
``--no-write`` only prints). Measures, for the 2R and the source's configuration (0.1 s
window at 1 kHz, JMF (5.9) l = 10..30, k = 0, 1: 42 functions x 101 taps):

* ``solve`` — the window least squares (the four tap-matrix products + 3-unknown LS);
* ``step`` — the bounded update actually used by the controller;
* ``controller`` — one full control period of :class:`AdaptiveController` with an update;
* ``direct lstsq`` — the same estimate from ``numpy.linalg.lstsq`` on the full 84 x 7
  system (5.8), the straightforward implementation, for comparison;
* one closed-loop simulated second (RK4 plant + controller, Python loop) for scale.
"""

from __future__ import annotations

import argparse

import numpy as np
from _report import machine_line, median_time, write_section

from robid.online.simplified import AdaptiveController, SimplifiedEstimate, SimplifiedModelEstimator


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--no-write", action="store_true", help="print only")
    args = ap.parse_args(argv)
    fs = 1000.0
    est = SimplifiedModelEstimator(2, fs, 0.1, max_step_M=0.02, max_step_N=0.5)
    rng = np.random.default_rng(0)
    q = np.cumsum(rng.standard_normal((est.n_window, 2)), axis=0) * 1e-3
    tau = rng.standard_normal((est.n_window, 2))
    prev = SimplifiedEstimate(np.eye(2), np.zeros(2), np.zeros(2))
    t_solve = median_time(lambda: est.solve(q, tau), repeat=31, number=200)
    t_step = median_time(lambda: est.step(prev, q, tau), repeat=31, number=200)

    def direct() -> None:
        A, B = est.system(q, tau)
        np.linalg.lstsq(A, B, rcond=None)

    t_direct = median_time(direct, repeat=15, number=100)
    ctrl = AdaptiveController(est, [49.0, 580.0], [31.6, 46.0], [30.0, 3000.0],
                              M0=np.eye(2), update_every=1)
    ref = (np.zeros(2), np.zeros(2), np.zeros(2))
    for k in range(est.n_window):
        ctrl.control(k, k / fs, q[k], ref)
        ctrl.observe_torque(k, tau[k])
    k_box = [est.n_window]

    def one_period() -> None:
        k = k_box[0]
        ctrl.control(k, k / fs, q[k % est.n_window], ref)
        ctrl.observe_torque(k, tau[k % est.n_window])
        k_box[0] += 1

    t_ctrl = median_time(one_period, repeat=31, number=200)

    from robid.online.studies import simplified_run

    t_sim = median_time(lambda: simplified_run(1.0, jumps=False), repeat=3, warmup=1)
    rows = [("estimator solve (window LS)", t_solve), ("estimator bounded step", t_step),
            ("controller period incl. update", t_ctrl),
            ("direct numpy lstsq of the 84x7 system", t_direct)]
    lines = ["## Online: simplified-model estimator (chapter 5)", "",
             f"Machine: {machine_line()}", "",
             f"2 joints, window {est.n_window} samples at {fs:g} Hz, {est.n_functions} JMF "
             "(5.9). Goal: <= 100 us per update.", "",
             "| operation | median time (us) |", "|---|---:|"]
    lines += [f"| {name} | {1e6 * t:.1f} |" for name, t in rows]
    lines += ["", f"One simulated second of closed loop (1000 periods, RK4 plant, Python loop): "
              f"{t_sim:.2f} s."]
    body = "\n".join(lines)
    print(body)
    if not args.no_write:
        write_section("online", body)


if __name__ == "__main__":
    main()
