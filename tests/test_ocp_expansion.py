"""A collocation NLP evaluated through its mapped MX graph (the path of large models, whose full
SX expansion would grow with N) solves the same problem as the expanded one."""

import numpy as np
import pytest

import aerotrim as at
from aerotrim.ocp import transcription


def _pullup(N=40):
    ocp = at.load("manoeuvres/navion_pullup")
    return ocp, at.Collocation(intervals=N, degree=3)


def test_small_nlps_expand_and_large_ones_keep_the_mapped_graph(monkeypatch):
    ocp, method = _pullup()
    tr = transcription.Transcription(ocp, method)
    assert tr._expand_nlp()                      # 40 x 3e3 operations
    monkeypatch.setattr(transcription, "_EXPAND_LIMIT", 0)
    assert not tr._expand_nlp()


def test_the_mapped_graph_gives_the_expanded_solution(monkeypatch):
    """Navion pull-up, N = 40: same optimum (final time to 1e-9 relative, states to 1e-6 of
    their scales) either way."""
    ocp, method = _pullup()
    expanded = ocp.solve(method, verify=False)
    monkeypatch.setattr(transcription, "_EXPAND_LIMIT", 0)
    ocp2, _ = _pullup()
    mapped = ocp2.solve(method, verify=False)
    assert mapped.success and expanded.success
    assert mapped.final_time == pytest.approx(expanded.final_time, rel=1e-9)
    scale = mapped.stage.z_scale[:, None]
    assert np.max(np.abs(mapped.Z - expanded.Z) / scale) < 1e-6
