"""Online identification and control (source §1.4, §3.4, chapter 5).

* :mod:`robid.online.loop` — digital closed loop with in-loop noise and changing plant;
* :mod:`robid.online.iterative` — IDIM re-identified periodically with causal Jacobi
  filters inside a computed-torque PID (IDIM-ILIC, §3.4);
* :mod:`robid.online.simplified` — the simplified model ``tau = M qdd + N0 + N1 t``
  estimated in real time with modulating functions, and the adaptive controller (5.2);
* :mod:`robid.online.didim` — DIDIM closed-loop output-error identification (§1.4);
* :mod:`robid.online.studies` — the reproduction studies (``ONLINE_STUDIES``).
"""

from .didim import DIDIMResult, identify_didim
from .iterative import IterativeIDIMController, causal_jacobi_filters, friction_rows
from .loop import BackwardDifference, ClosedLoopRun, noise_std_for_snr, pid_gains, run_closed_loop
from .simplified import AdaptiveController, SimplifiedEstimate, SimplifiedModelEstimator

__all__ = ["AdaptiveController", "BackwardDifference", "ClosedLoopRun", "DIDIMResult",
           "IterativeIDIMController", "SimplifiedEstimate", "SimplifiedModelEstimator",
           "causal_jacobi_filters", "friction_rows", "identify_didim", "noise_std_for_snr",
           "pid_gains", "run_closed_loop"]
