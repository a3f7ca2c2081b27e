"""Design studies at scale: a problem, a grid or list of cases and a pipeline per case, run
in-process, on a local process pool or on Dask, into a resumable SQLite store.

    import aerotrim as at
    res = at.Sweep("studies/patil_sigma").run(workers=2)
    print(res.summary())
    res.plot("flutter_speed", x="sigma", path="flutter_sigma.png")

Modules: :mod:`.spec` (study files, cases, the plan), :mod:`.pipeline` (what a worker runs, its
cached models), :mod:`.store` (the SQLite store), :mod:`.executors` (sequential, process pool,
Dask), :mod:`.sweep` (:class:`Sweep`, :class:`StudyResults`). Command line: ``aerotrim sweep``.
"""

from .spec import read_study, study_from_dict
from .store import Store
from .sweep import RunStats, StudyResults, Sweep

__all__ = ["Sweep", "StudyResults", "RunStats", "Store", "read_study", "study_from_dict"]
