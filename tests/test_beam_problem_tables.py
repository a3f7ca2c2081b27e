"""Problem-file keys of the issue #10 beam gaps: [[member.element]] spanwise tables, cm_alpha,
force_direction, [[point_load]] with an offset; strict loading still refuses misspelt keys."""

import numpy as np
import pytest

from aerotrim.beam import BeamStructure, Member, PointLoad, Section
from aerotrim.beam.flexible_wing import FlexibleWing
from aerotrim.beam.members import Aerofoil
from aerotrim.errors import InputError
from aerotrim.problems import read_problem

TOML = """
name = "tapered"
kind = "flexible_wing"
[flight]
speed = 20.0
density = 0.5

[[member]]
name = "wing"
length = 6.0
elements = 3
EI_chord = 4.0e5
GJ = 1.0e4
EI_flap = 2.0e4
mass = 0.8
inertia = 0.1
[member.aero]
chord = 1.0
cl_alpha = 6.0
cm_alpha = 0.1
inflow_states = 2
tip_loss = 1.0
force_direction = "normal"
[[member.element]]
[[member.element]]
GJ = 8.0e3
mass = 0.6
cg = [0.02, 0.0]
[member.element.aero]
chord = 0.8
[[member.element]]
stiffness = [[1e9, 0, 0, 0], [0, 6e3, 0, 0], [0, 0, 1.2e4, 0], [0, 0, 0, 3e5]]
mass = 0.4
inertia = 0.05
[member.element.aero]
chord = 0.6
ref_axis = 0.45

[[point_load]]
member = "wing"
node = -1
force = [0.0, 0.0, -10.0]
offset = [0.0, -0.1, 0.0]
"""


def built_by_hand():
    secs = [Section.isotropic(1e9, 1e4, 2e4, 4e5, 0.8, inertia=0.1),
            Section.isotropic(1e9, 8e3, 2e4, 4e5, 0.6, inertia=0.1, cg=(0.02, 0.0)),
            Section.isotropic(1e9, 6e3, 1.2e4, 3e5, 0.4, inertia=0.05)]
    kw = dict(cl_alpha=6.0, cm_alpha=0.1, inflow_states=2, tip_loss=1.0, force_direction="normal")
    aeros = [Aerofoil(1.0, **kw), Aerofoil(0.8, **kw), Aerofoil(0.6, ref_axis=0.45, **kw)]
    st = BeamStructure([Member("wing", 6.0, 3, secs)])
    return FlexibleWing(st, {"wing": aeros}, speed=20.0, density=0.5,
                        loads=[PointLoad("wing", -1, force=(0, 0, -10.0), offset=(0, -0.1, 0))])


def load(tmp_path, text):
    f = tmp_path / "tapered.toml"
    f.write_text(text)
    from aerotrim.beam.flexible_wing import from_problem
    return from_problem(read_problem(str(f)))


def test_element_tables_cm_alpha_force_direction_and_point_loads_from_a_problem_file(tmp_path):
    w = load(tmp_path, TOML)
    ref = built_by_hand()
    a = w.equilibrium(speed=20.0, root_angle=0.02)
    b = ref.equilibrium(speed=20.0, root_angle=0.02)
    assert np.abs(a.tip_twist) > 1e-4
    assert np.abs(a.eps - b.eps).max() <= 1e-12 * np.abs(a.eps).max()
    assert [s.aerofoil.chord for s in w.strips.strips] == [1.0, 0.8, 0.6]


@pytest.mark.parametrize("bad, key", [("cm_alpah = 0.1", "cm_alpah"),
                                      ("[[member.element]]\nGj = 1.0", "Gj")])
def test_misspelt_keys_are_refused(tmp_path, bad, key):
    text = TOML.replace("force_direction = \"normal\"", "force_direction = \"normal\"\n" + bad, 1) \
        if "cm_" in bad else TOML.replace("[[point_load]]", bad + "\n[[point_load]]")
    with pytest.raises(InputError, match=key):
        load(tmp_path, text)


def test_element_table_count_and_force_direction_are_checked(tmp_path):
    with pytest.raises(InputError, match="one table per element"):
        load(tmp_path, TOML.replace("elements = 3", "elements = 4"))
    with pytest.raises(InputError, match="force_direction"):
        load(tmp_path, TOML.replace('force_direction = "normal"', 'force_direction = "chord"'))
