"""Production runs: the sweep engine (parallel, resumable), its store, the Dask executor, progress, the
stages an interrupt names, the sweep's points and the CWC over them.

May import ``assessment.search`` and everything below it.
"""
