"""Design studies (aerotrim.studies, ``aerotrim sweep``): spec checking, the plan, the store,
failed cases, resume after an interrupt, and the same numbers on every executor."""

import json
import math
import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

import aerotrim as at
from aerotrim.errors import InputError, UnknownNameError
from aerotrim.studies import Store, Sweep
from aerotrim.studies.executors import ProcessPool
from aerotrim.studies.spec import case_id, plan, study_from_dict


def navion_study(speeds=(40.0, 50.0, 60.0, 70.0), altitudes=(0.0, 2000.0), batch=4, **extra):
    spec = {"kind": "study", "name": "nav_test", "problem": "navion",
            "pipeline": ["trim", "linearize", "modes"], "continuation": "speed", "batch": batch,
            "grid": {"speed": list(speeds), "altitude": list(altitudes)},
            "modes": {"names": ["phugoid", "short period", "dutch roll"]}}
    spec.update(extra)
    return spec


def outputs_by_case(res):
    return {r["case_id"]: (r["status"], r["outputs"]) for r in res.rows}


def assert_same(a, b, rtol=1e-10):
    assert a.keys() == b.keys()
    for cid in a:
        (sa, oa), (sb, ob) = a[cid], b[cid]
        assert sa == sb
        assert oa.keys() == ob.keys()
        for k in oa:
            if isinstance(oa[k], float):
                assert ob[k] == pytest.approx(oa[k], rel=rtol, abs=1e-10 * max(1.0, abs(oa[k]))), k
            else:
                assert oa[k] == ob[k], k


# ---------------------------------------------------------------------- spec and plan
def test_spec_unknown_key_names_file_table_and_suggestion(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('kind = "study"\nname = "s"\nproblem = "navion"\npipeline = ["trim"]\n'
                 '[grid]\nspeed = [50.0]\n[trim]\ncondtion = "LevelFlight"\n')
    with pytest.raises(UnknownNameError) as e:
        Sweep(str(f))
    msg = str(e.value)
    assert "s.toml" in msg and "[trim]" in msg and "condtion" in msg and "'condition'" in msg
    f.write_text('kind = "study"\nname = "s"\nproblem = "navion"\npipeline = ["trim"]\n'
                 '[grd]\nspeed = [50.0]\n')
    with pytest.raises(UnknownNameError, match=r"unknown table '\[grd\]'.*\[grid\]"):
        Sweep(str(f))


def test_spec_errors():
    with pytest.raises(UnknownNameError, match="step"):
        Sweep(navion_study(pipeline=["trim", "modez"]))
    with pytest.raises(InputError, match="'linearize' before 'modes'"):
        Sweep(navion_study(pipeline=["trim", "modes"]))
    with pytest.raises(UnknownNameError, match="continuation"):
        Sweep(navion_study(continuation="payload"))
    with pytest.raises(UnknownNameError, match="spead"):        # resolved against the model
        Sweep(navion_study(grid={"spead": [50.0]}, continuation=None)).check()
    with pytest.raises(InputError, match="grid"):
        Sweep(navion_study(grid={"speed": {"start": 1.0, "stop": 2.0}}))


def test_plan_is_chains_along_continuation_cut_into_batches():
    spec = study_from_dict(navion_study(speeds=(60.0, 40.0, 50.0), altitudes=(0.0, 1000.0), batch=2))
    batches = plan(spec)
    # two chains (one per altitude), sorted by speed, each cut into 2 + 1
    assert [len(b) for b in batches] == [2, 1, 2, 1]
    assert [c[2]["speed"] for c in batches[0].cases + batches[1].cases] == [40.0, 50.0, 60.0]
    assert {c[2]["altitude"] for c in batches[0].cases + batches[1].cases} == {0.0}
    assert all(b.warm for b in batches)
    assert case_id({"speed": 40.0, "altitude": 0.0}) == batches[0].cases[0][1]
    nocont = plan(study_from_dict(navion_study(continuation=None, batch=3)))
    assert [len(b) for b in nocont] == [3, 3, 2] and not any(b.warm for b in nocont)


def test_builtin_studies_load():
    nav = Sweep("studies/navion_envelope")
    assert len(nav.cases) == 50
    assert {c["speed"] for c in nav.cases} == {35.0 + 5.0 * i for i in range(10)}
    assert {c["altitude"] for c in nav.cases} == {0.0, 1000.0, 2000.0, 3000.0, 4000.0}
    hel = Sweep("studies/helios_payload")
    assert hel.spec["continuation"] == "payload" and len(hel.batches) == 1   # one chain, one task
    assert [c["payload"] for c in hel.cases][0] == 0.0 and hel.cases[-1]["payload"] == 227.0
    pat = Sweep("patil_sigma")
    assert pat.spec["pipeline"] == ["flutter"] and len(pat.cases) == 16
    pat.check()
    assert "study" in dict((n, k) for n, k, _ in
                           [(n, k, d) for n, k, d in at.problems.describe_problems()]).values()


# ---------------------------------------------------------------------- runs
def test_sequential_run_store_and_summary(tmp_path):
    sw = Sweep(navion_study())
    res = sw.run(store=tmp_path / "s.sqlite", progress=False)
    assert len(res.ok) == 8 and not res.failed
    op = at.trim(at.load("navion"), at.LevelFlight(speed=50.0, altitude=2000.0))
    assert res.value("alpha", speed=50.0, altitude=2000.0) == pytest.approx(op.outputs["alpha"],
                                                                               abs=1e-9)
    lin = at.linearize(at.load("navion"), op)
    ph = lin.modes.by_name("phugoid")
    assert res.value("phugoid_zeta", speed=50.0, altitude=2000.0) == pytest.approx(
        ph.damping_ratio, rel=1e-7)
    # the model is built once per worker, not per case
    assert len(res.stats.build_times) == 1
    text = res.summary()
    assert "8 ok, 0 failed" in text and "alpha" in text
    # the store: WAL, one row per case with inputs, outputs, status and timing
    db = sqlite3.connect(tmp_path / "s.sqlite")
    assert db.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    rows = db.execute("SELECT inputs, outputs, status, elapsed FROM cases").fetchall()
    assert len(rows) == 8 and all(r[2] == "ok" and r[3] > 0 for r in rows)
    assert json.loads(rows[0][0]).keys() == {"speed", "altitude"}
    # rerun: nothing left to compute
    again = sw.run(store=tmp_path / "s.sqlite", progress=False)
    assert again.stats.ran == 0 and again.stats.skipped == 8
    fig = res.plot("alpha", "speed", by="altitude", path=tmp_path / "a.png")
    assert (tmp_path / "a.png").stat().st_size > 1000 and fig is not None
    res.plot("short_period_omega_n", "speed", by="altitude", contour=True,
             path=tmp_path / "c.png")
    assert (tmp_path / "c.png").is_file()
    res.locus("phugoid", by="speed", path=tmp_path / "l.png")
    assert (tmp_path / "l.png").stat().st_size > 1000
    with pytest.raises(InputError, match="a mode of the study"):
        res.locus("phugoyd")


def test_store_of_another_study_is_refused(tmp_path):
    Sweep(navion_study(speeds=(50.0,), altitudes=(0.0,))).run(store=tmp_path / "s.sqlite")
    with pytest.raises(InputError, match="same settings"):
        Sweep(navion_study(speeds=(50.0,), altitudes=(0.0,), batch=7)).run(store=tmp_path / "s.sqlite")


def test_failed_case_is_recorded_with_its_message_and_the_study_goes_on(tmp_path):
    # 20 m/s is below the Navion's stall speed: the trim hits alpha_max and fails
    sw = Sweep(navion_study(speeds=(20.0, 50.0, 60.0), altitudes=(0.0,)))
    res = sw.run(store=tmp_path / "f.sqlite")
    assert len(res.ok) == 2 and len(res.failed) == 1
    bad = res.failed[0]
    assert bad["inputs"]["speed"] == 20.0
    assert bad["message"].startswith("TrimError: trim of 'navion'") and "alpha" in bad["message"]
    assert "failures:" in res.summary() and "TrimError" in res.summary()
    # a flutter case with no flutter in its speed range is a failure with that reason
    wing = Sweep({"kind": "study", "name": "nf", "problem": "patil_hale_wing",
                  "pipeline": ["flutter"], "grid": {"sigma": [1.0]},
                  "inputs": {"sigma": {"scale": {"GJ": 1.0e4, "EI": 2.0e4}}},
                  "flutter": {"method": "pk", "speeds": [5.0, 15.0, 6]}})
    r = wing.run(store=tmp_path / "nf.sqlite").rows[0]
    assert r["status"] == "failed" and r["message"] == "no flutter in 5-15 m/s"
    assert r["outputs"]["flutter_speed"] is None
    # failed cases are finished: a rerun skips them unless asked to retry
    assert sw.run(store=tmp_path / "f.sqlite").stats.ran == 0
    retry = sw.run(store=tmp_path / "f.sqlite", retry_failed=True)
    assert retry.stats.ran == 1 and len(retry.failed) == 1


def test_interrupted_study_resumes_and_computes_every_case_once(tmp_path):
    spec = navion_study(speeds=(40.0, 45.0, 50.0, 55.0, 60.0, 65.0), altitudes=(0.0, 3000.0),
                        batch=6)
    store = tmp_path / "i.sqlite"
    reference = Sweep(spec).run(store=tmp_path / "ref.sqlite")

    seen = []

    def stop_after_five(row):
        seen.append(row["case_id"])
        if len(seen) == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        Sweep(spec).run(store=store, on_row=stop_after_five)
    with Store(store) as st:
        assert st.count() == 5                        # every finished case was committed
    res = Sweep(spec).run(store=store)
    assert res.stats.skipped == 5 and res.stats.ran == 7
    with Store(store) as st:
        every = st.rows(latest=False)
    assert len(every) == 12 and len({r["case_id"] for r in every}) == 12
    # the resumed chain warm-started from the stored neighbour: same numbers as one run
    assert_same(outputs_by_case(reference), outputs_by_case(res))


def test_process_pool_same_results_build_once_per_worker_and_survives_a_killed_worker(tmp_path):
    spec = navion_study(speeds=(40.0, 45.0, 50.0, 55.0, 60.0, 65.0, 70.0, 75.0),
                        altitudes=(0.0, 2000.0, 4000.0), batch=2)
    seq = Sweep(spec).run(store=tmp_path / "seq.sqlite")
    pool = Sweep(spec).run(store=tmp_path / "pool.sqlite", workers=2)
    assert pool.stats.executor == "process pool" and pool.stats.workers == 2
    assert 1 <= len(pool.stats.build_times) <= 2          # once per worker, 12 batches
    # the base model's Functions were built once here and shipped serialised to the workers
    assert pool.stats.shipped_bytes > 10_000 and pool.stats.installed >= 4
    assert_same(outputs_by_case(seq), outputs_by_case(pool))
    assert len({r["worker"] for r in pool.rows}) == 2

    ex = ProcessPool(2)
    ex.start()
    killed = []

    def kill_one(row):
        if not killed:
            pid = next(iter(ex.pool._processes))
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    slow = dict(spec, trim={"condition": "LevelFlight", "method": "ipopt"})
    try:
        res = Sweep(slow).run(store=tmp_path / "kill.sqlite", executor=ex, on_row=kill_one)
    finally:
        ex.close()
    assert killed and ex.restarts >= 1
    assert len(res.ok) == 24
    with Store(tmp_path / "kill.sqlite") as st:
        every = st.rows(latest=False)
    assert len(every) == 24 and len({r["case_id"] for r in every}) == 24


def test_cli_sweep_json_plot_and_bad_input(tmp_path):
    spec = tmp_path / "mini.toml"
    spec.write_text('kind = "study"\nname = "mini"\nproblem = "navion"\n'
                    'pipeline = ["trim", "linearize", "modes"]\n'
                    '[grid]\nspeed = [45.0, 55.0]\naltitude = [0.0]\n'
                    '[[plot]]\ny = "alpha"\nx = "speed"\n')
    from aerotrim.cli import main
    out = tmp_path / "out"
    rc = main(["sweep", str(spec), "--out", str(out), "--plot", "--json"])
    assert rc == 0
    assert (out / "mini.sqlite").is_file() and (out / "mini_alpha_vs_speed.png").is_file()
    # plots are outputs: not overwritten without --force
    assert main(["sweep", str(spec), "--out", str(out), "--plot"]) == 2
    assert main(["sweep", str(spec), "--out", str(out), "--plot", "--force"]) == 0
    bad = tmp_path / "bad.toml"
    bad.write_text('kind = "study"\nproblem = "navion"\npipeline = ["trim"]\n'
                   '[grid]\nspeed = [45.0]\n[flutter]\nmethod = "pk"\n')
    p = subprocess.run([sys.executable, "-m", "aerotrim", "sweep", str(bad), "--out", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "bad.toml" in lines[0] and "[flutter]" in lines[0]


def test_ctrl_c_exits_130_with_one_line_and_the_rerun_finishes(tmp_path):
    spec = tmp_path / "long.toml"
    speeds = ", ".join(f"{40.0 + 0.4 * i:.1f}" for i in range(100))     # 200 cases
    spec.write_text('kind = "study"\nname = "long"\nproblem = "navion"\n'
                    'pipeline = ["trim", "linearize"]\nbatch = 2\n'
                    f'[grid]\nspeed = [{speeds}]\naltitude = [0.0, 3000.0]\n'
                    '[trim]\nmethod = "ipopt"\n')
    out = tmp_path / "out"
    store = out / "long.sqlite"
    cmd = [sys.executable, "-m", "aerotrim", "sweep", str(spec), "--out", str(out),
           "--workers", "2", "--no-progress"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    try:
        n, t0 = 0, time.time()
        while time.time() - t0 < 120 and p.poll() is None:
            time.sleep(0.05)
            if store.exists():
                try:
                    with sqlite3.connect(store, timeout=1) as db:
                        n = db.execute("SELECT COUNT(*) FROM cases").fetchone()[0]
                except sqlite3.Error:
                    n = 0
                if n >= 4:
                    break
        assert p.poll() is None, "the study finished before it could be interrupted"
        os.killpg(p.pid, signal.SIGINT)            # Ctrl-C: the whole process group
        _, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130, err
    assert err.strip().splitlines() == ["aerotrim: interrupted (Ctrl-C)"]
    with Store(store) as st:
        kept = st.count()
    assert 4 <= kept < 200
    p2 = subprocess.run(cmd + ["--json"], capture_output=True, text=True, timeout=300)
    assert p2.returncode == 0, p2.stderr
    d = json.loads(p2.stdout)
    assert d["ok"] == 200 and d["skipped"] == kept and d["ran"] == 200 - kept
    with Store(store) as st:
        every = st.rows(latest=False)
    assert len(every) == 200 and len({r["case_id"] for r in every}) == 200


def test_patil_sigma_builtin_at_sigma_one_matches_patil(tmp_path):
    """Seed 000: sigma = 1 is the published wing: flutter 32.21 m/s (finite-state inflow),
    divergence 37.29 m/s (Patil, Hodges & Cesnik 2001)."""
    sw = Sweep("studies/patil_sigma", grid={"sigma": [1.0, 2.0]})
    res = sw.run(store=tmp_path / "p.sqlite")
    assert len(res.ok) == 2
    vf, vd = res.value("flutter_speed", sigma=1.0), res.value("divergence_speed", sigma=1.0)
    assert vf == pytest.approx(32.21, rel=0.01) and vd == pytest.approx(37.29, rel=0.01)
    # EI and GJ both scale with sigma: the stiffness matrix scales, speeds go as sqrt(sigma)
    assert res.value("divergence_speed", sigma=2.0) == pytest.approx(vd * math.sqrt(2.0), rel=1e-6)


def test_a_pool_kept_open_for_several_runs_writes_each_case_once_per_store(tmp_path):
    """Rows a worker sends as cases finish are tagged with their run: a pool reused for the next
    run must not write a late row of the previous one (found by benchmarks/sweep.py: 201 rows for
    200 cases)."""
    ex = ProcessPool(2)
    try:
        for k in range(3):
            res = Sweep(navion_study(batch=2)).run(store=tmp_path / f"s{k}.sqlite", executor=ex,
                                                   progress=False)
            assert len(res.ok) == 8
            assert Store(tmp_path / f"s{k}.sqlite").count() == 8
    finally:
        ex.close()
