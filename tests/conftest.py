"""Test-wide settings: headless Exudyn and the Agg backend, set before anything imports them."""
import os

import pytest

os.environ.setdefault("EXUDYN_SUPPRESS_UI_WINDOW_OPEN", "1")
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session")
def dask_cluster():
    """A Dask LocalCluster of 2 workers (one retry after a worker death), shared by the Dask tests.

    This process's Exudyn module is fixed first (imported, the environment set to match), so that
    the workers, which start now, load the same one as the local runs they are compared with.
    """
    pytest.importorskip("distributed")
    import exudyn  # noqa: F401

    from assessment.runs.cwc import select_exudyn_module
    from assessment.runs.dask_executor import local_cluster
    select_exudyn_module(fast=False)
    cluster = local_cluster(2, worker_retries=1)
    yield cluster
    cluster.close()
