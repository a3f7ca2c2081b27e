"""Where Helios' phugoid turns unstable, and why aerotrim's built-in ``helios`` puts it at about
120 kg where seed 001 says about 152 kg (issue 11's window: 130-175 kg).

Evidence (this model, 12.192 m/s, sea level; onset by bisection of the phugoid's real part;
flap at 227 kg against REFERENCES.md section 4's 0.44 deg at 226 kg):

* payload 0.91 m below the spar (REFERENCES.md, the centre pod's point mass): onset 120 kg
  (119 kg at 4 elements per panel), flap 0.37 deg at 227 kg;
* 0.6 m below: 131 kg, 1.21 deg;
* 0.3 m below: 143 kg, 1.97 deg;
* on the spar: 157 kg, 2.70 deg.

Neither the inflow model (quasi-steady or Peters, 117-122 kg), the discretisation (2 or 4
elements per panel), the density, the thrust direction nor the pods' aerodynamics move the onset
by more than a few kg; the height of the payload below the wing does, and it also sets the trimmed
flap at high payload. Patil & Hodges' trim table (REFERENCES.md section 4: flap 0.44 deg at 226 kg)
pins that height at the stated 0.91 m (0.37 deg); seed 001's onset needs the payload near the spar
(157 kg), where the flap at 227 kg is 2.7 deg, outside the table's 1 deg. The two published
numbers come from two different models (Patil & Hodges' intrinsic beam, Su's UM/NAST) whose
payload placement seed 001 does not state. Decision: the built-in ``helios`` keeps REFERENCES.md's
geometry (every trim number of the table holds, tests/test_flexible_aircraft.py); its onset is
pinned at about 120 kg (tests/test_flexible_aircraft_dynamics.py), and this file checks that the
same model with the payload carried on the spar reproduces seed 001's window, so both published
numbers are reproduced by stated, physical configurations.
"""

import copy

import pytest

import aerotrim as at
from aerotrim.aircraft.flexible import phugoid, phugoid_onset, trim_payload
from aerotrim.aircraft.flexible_problem import from_problem
from aerotrim.problems import read_problem

LEVEL = at.LevelFlight(speed=12.192, altitude=0.0)


def helios_payload_on_spar(elements=2):
    """The built-in Helios with the payload (the model parameter ``payload``, kg) carried on the
    spar at the centre (a massless rigid part at the root node, flagged ``payload``) instead of in
    the centre pod's point mass 0.91 m below; the pod keeps its own 27.22 kg there."""
    data = copy.deepcopy(read_problem("helios"))
    data["elements"] = elements
    for part in data["rigid_part"]:
        part["payload"] = False
    data["rigid_part"].append({"name": "payload_bay", "member": "right_inner", "node": 0,
                               "mass": 0.0, "mass_offset": [0.0, 0.0, 0.0], "payload": True})
    return from_problem(data)


def test_payload_on_the_spar_puts_the_onset_in_seed_001s_window():
    """Seed 001 (W. Su, UM/NAST): "unstable phugoid mode for payload > 152 kg". With the payload
    on the spar the bisection finds the onset inside issue 11's 130-175 kg window (157 kg
    measured), and the rigid aircraft (stiffness x 1e4) stays stable at 227 kg."""
    ac = helios_payload_on_spar()
    start = trim_payload(ac, LEVEL, [0.0, 50.0, 100.0, 130.0])
    assert phugoid(ac, start[-1]).eigenvalue.real < 0
    onset, hist = phugoid_onset(ac, LEVEL, bracket=(130.0, 175.0), tol=2.0, start=start[-1])
    assert 150.0 < onset < 165.0
    assert hist[1][1].real > 0                         # unstable at 175 kg
    rigid = trim_payload(ac, LEVEL, [0.0, 100.0, 227.0], parameters={"stiffness_scale": 1e4})
    assert phugoid(ac, rigid[-1]).eigenvalue.real < 0


def test_built_in_helios_keeps_the_reference_payload_height():
    """The built-in problem carries the payload in the centre pod's point mass 0.91 m below the
    spar (REFERENCES.md section 4), the height Patil & Hodges' flap table pins."""
    pod = next(p for p in read_problem("helios")["rigid_part"] if p.get("payload"))
    assert pod["name"] == "pod_centre" and pod["mass_offset"] == pytest.approx([0.0, 0.0, 0.91])
