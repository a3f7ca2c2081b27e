"""One serialisable record for every result kind: trim, linearisation, equilibrium, flutter,
simulation and manoeuvre results all give ``record()`` as plain JSON types with a ``kind``."""

import json

import numpy as np

import aerotrim as at
from aerotrim.results import jsonable, save_json


def _roundtrip(result, kind):
    rec = result.record()
    assert rec["kind"] == kind
    assert json.loads(json.dumps(rec)) == rec          # plain JSON types only
    return rec


def test_every_result_kind_gives_a_json_record(tmp_path):
    ac = at.load("navion")
    op = at.trim(ac, at.LevelFlight(speed=53.64, altitude=0.0))
    rec = _roundtrip(op, "trim")
    assert rec["airspeed"] == op.outputs["airspeed"]
    lin = at.linearize(ac, op)
    rec = _roundtrip(lin, "linearization")
    assert rec["state_names"] == lin.state_names and len(rec["eigenvalues"]) == len(lin.state_names)
    sim = at.simulate(ac, op, 1.0, points=11)
    assert _roundtrip(sim, "simulation")["t"][-1] == 1.0
    flutter = at.flutter(at.load("typical_section_hp"), method="pk", speeds=(1.0, 3.0, 21))
    assert _roundtrip(flutter, "flutter")["flutter_speed"] is not None
    wing = at.load("patil_hale_wing_nonlinear", elements=4)
    eq = wing.equilibrium(speed=20.0, root_angle=0.02)
    _roundtrip(eq, "equilibrium")
    save_json(op, tmp_path / "trim.json")
    assert json.loads((tmp_path / "trim.json").read_text())["kind"] == "trim"


def test_jsonable_converts_numpy_complex_and_non_finite_values():
    d = jsonable({"a": np.arange(3), "z": 1 + 2j, "n": np.float64("nan"), 1: (np.int64(4),)})
    assert d == {"a": [0, 1, 2], "z": [1.0, 2.0], "n": None, "1": [4]}
