"""Every reproduced study of the source (``python -m robid reproduce``).

Imports the study modules — :mod:`robid.studies.offline` (chapters 2 and 4) and
:mod:`robid.online.studies` (chapters 1, 3 and 5) — which register their
:class:`~robid.study.Study` objects in :mod:`robid.study`, and exposes the registry as
``STUDIES``. Every study has ``run(quick=False) -> dict`` (JSON-serialisable) and
``render(result) -> str``; ``quick=True`` runs a reduced version (shorter data, fewer
seeds). The noisy studies (``table-2.1``, ``noisy-4.2-4.3``, ``payload-4r``, ``didim``)
also run over spawned noise seeds on any executor: see :mod:`robid.montecarlo`.

The names below are re-exported from the modules that define them, for existing users.

Examples
--------
>>> sorted(n for n, s in STUDIES.items() if s.noisy)
['didim', 'noisy-4.2-4.3', 'payload-4r', 'table-2.1']
"""

from __future__ import annotations

from .online.studies import ONLINE_STUDIES
from .studies.ingredients import (
    FS_2R,
    MODEL_ROWS,
    PARAMS_2R,
    butterworth_filters,
    jacobi_filters,
    run_model,
    source_bank,
    two_r_data,
)
from .studies.offline import (
    FS_1R,
    OFFLINE_STUDIES,
    SOURCE_2_1,
    SOURCE_2_2,
    SOURCE_4_2,
    SOURCE_4_3,
    SOURCE_PENDULUM,
    SOURCE_RANKING,
    mf_one_r_system,
    one_r_data,
    pendulum_rows,
)
from .study import Study, registered

#: Name -> study, in registration order (`robid reproduce --list` sorts them).
STUDIES: dict[str, Study] = registered()

__all__ = ["FS_1R", "FS_2R", "MODEL_ROWS", "OFFLINE_STUDIES", "ONLINE_STUDIES", "PARAMS_2R",
           "SOURCE_2_1", "SOURCE_2_2", "SOURCE_4_2", "SOURCE_4_3", "SOURCE_PENDULUM",
           "SOURCE_RANKING", "STUDIES", "Study", "butterworth_filters", "jacobi_filters",
           "mf_one_r_system", "one_r_data", "pendulum_rows", "run_model", "source_bank",
           "two_r_data"]
