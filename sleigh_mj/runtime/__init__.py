"""Where work runs and how it is kept: pools and Dask (:mod:`.executor`), resumable
sweep parts (:mod:`.store`), work and memory limits (:mod:`.limits`) and atomic files,
progress and signals (:mod:`.io`).

Nothing here knows the sleigh: every layer above imports these, and they import only
:mod:`sleigh_mj.errors`.
"""

__all__: list[str] = []
