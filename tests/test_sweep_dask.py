"""Design studies on Dask distributed (a 2-worker LocalCluster started here): the same numbers as
in-process, and a worker killed mid-study still yields every case once."""

import os
import signal

import pytest

pytest.importorskip("distributed")

from aerotrim.studies import Store, Sweep  # noqa: E402
from aerotrim.studies.executors import Dask  # noqa: E402

from test_sweep import assert_same, navion_study, outputs_by_case  # noqa: E402


@pytest.fixture
def cluster():
    ex = Dask(workers=2, local=True)
    ex.start()
    try:
        yield ex
    finally:
        ex.close()


def test_dask_local_cluster_gives_the_sequential_numbers(tmp_path, cluster):
    spec = navion_study(speeds=(40.0, 50.0, 60.0, 70.0), altitudes=(0.0, 2000.0, 4000.0),
                        batch=2)
    seq = Sweep(spec).run(store=tmp_path / "seq.sqlite")
    dsk = Sweep(spec).run(store=tmp_path / "dask.sqlite", executor=cluster)
    assert dsk.stats.executor == "dask" and dsk.stats.workers == 2
    assert len(dsk.ok) == 12
    assert 1 <= len(dsk.stats.build_times) <= 2        # the model is built once per worker
    assert dsk.stats.installed >= 4                    # with the shipped, serialised Functions
    assert_same(outputs_by_case(seq), outputs_by_case(dsk))
    # a running scheduler by its address: the only change from a laptop to a cluster
    addr = Sweep(spec).run(store=tmp_path / "addr.sqlite",
                           scheduler=cluster.cluster.scheduler_address)
    assert addr.stats.executor == "dask" and addr.stats.workers == 2
    assert_same(outputs_by_case(seq), outputs_by_case(addr))


def test_dask_worker_killed_mid_study_still_yields_every_case(tmp_path, cluster):
    spec = navion_study(speeds=tuple(40.0 + 2.0 * i for i in range(12)),
                        altitudes=(0.0, 2000.0, 4000.0), batch=2,
                        trim={"condition": "LevelFlight", "method": "ipopt"})
    pids = cluster.client.run(os.getpid)
    killed = []

    def kill_one(row):
        if not killed:
            pid = sorted(pids.values())[0]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    res = Sweep(spec).run(store=tmp_path / "k.sqlite", executor=cluster, on_row=kill_one)
    assert killed
    assert len(res.ok) == 36 and not res.failed
    with Store(tmp_path / "k.sqlite") as st:
        every = st.rows(latest=False)
    assert len(every) == 36 and len({r["case_id"] for r in every}) == 36
    ref = Sweep(spec).run(store=tmp_path / "ref.sqlite")
    assert_same(outputs_by_case(ref), outputs_by_case(res))
