"""Many trials over a Dask cluster (a local one of two worker processes): `gaitgen.id_file`
on every worker gives what `gaitgen.id` gives here, to the bit."""

import numpy as np
import pytest

import gaitgen
from test_measured import gait23, trial  # noqa: F401 (the fixture)

distributed = pytest.importorskip("dask.distributed")


def test_trials_over_a_local_dask_cluster(root, gait23):  # noqa: F811
    coordinates = [trial(root, "coordinates.mot")] * 4
    grfs = [trial(root, "grf.mot")] * 4
    options = dict(loads=trial(root, "grf_loads.xml"), cutoff=None)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        futures = client.map(gaitgen.id_file, [gait23] * 4, coordinates, grfs, pure=False, **options)
        results = client.gather(futures)
        workers = len(client.scheduler_info()["workers"])
    here = gaitgen.id_file(gait23, coordinates[0], grfs[0], **options)
    assert len(results) == 4 and workers == 2
    for r in results:
        np.testing.assert_array_equal(r["tau"], here["tau"])
        assert r["files"] == here["files"]
