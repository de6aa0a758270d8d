"""The source's studies, as :class:`robid.study.Study` objects.

* :mod:`robid.studies.ingredients` — the 2R data, filters and banks the offline and online
  studies share;
* :mod:`robid.studies.offline` — chapters 2 and 4 (Tables 2.1, 2.2, 4.2, 4.3, the pendulum
  and the noisy Tables 4.2/4.3).

The online studies live in :mod:`robid.online.studies`; both register in
:mod:`robid.study`, and :mod:`robid.reproduce` collects them. This package imports
nothing, so that importing one study module never imports the others.
"""
