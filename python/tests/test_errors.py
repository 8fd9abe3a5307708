"""Errors: the library's messages verbatim, in exception classes Python
people expect."""

from __future__ import annotations

import numpy as np
import pytest

import armcheck

from conftest import URDF

BROKEN = """<robot name="r">
  <link name="base"/>
  <link name="l1"><inertial><mass value="-1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"""


def test_a_bad_urdf_names_file_line_column_and_link() -> None:
    with pytest.raises(armcheck.UrdfError) as e:
        armcheck.loads(BROKEN, source="bad.urdf")
    assert str(e.value) == (
        "bad.urdf:3:29: link 'l1' has mass -1 kg; a moving link needs a positive mass"
    )
    assert isinstance(e.value, armcheck.ArmcheckError)


def test_malformed_xml_names_line_and_column() -> None:
    with pytest.raises(armcheck.UrdfError, match=r"^<string>:3:1: malformed XML: expected 'link' tag"):
        armcheck.loads("<robot name='r'>\n<link>\n</robot>")


def test_a_missing_file_is_an_os_error(tmp_path: object) -> None:
    with pytest.raises(armcheck.UrdfReadError) as e:
        armcheck.load("/nonexistent/arm.urdf")
    assert isinstance(e.value, OSError)
    assert str(e.value).startswith("/nonexistent/arm.urdf: cannot read the file")


def test_an_unknown_tip_is_named() -> None:
    with pytest.raises(armcheck.UrdfError, match="no link named 'hand' \\(--tip\\)"):
        armcheck.load(URDF / "ur5.urdf", tip="hand")


def test_wrong_lengths_are_size_errors_in_the_library_words(ur5: armcheck.Model) -> None:
    with pytest.raises(armcheck.SizeError) as e:
        armcheck.crba(ur5, np.zeros(5))
    assert str(e.value) == "q has 5 values; the chain has 6 moving joints"
    assert isinstance(e.value, ValueError)
    with pytest.raises(armcheck.SizeError, match="^v has 7 values; the chain has 6"):
        armcheck.rnea(ur5, np.zeros(6), np.zeros(7), np.zeros(6))
    with pytest.raises(
        armcheck.SizeError, match="^each row of tau has 3 values; the chain has 6"
    ):
        armcheck.aba(ur5, np.zeros((4, 6)), np.zeros((4, 6)), np.zeros((4, 3)))


def test_mismatched_batches_are_size_errors(ur5: armcheck.Model) -> None:
    with pytest.raises(armcheck.SizeError, match="^v has 3 rows but q has 4"):
        armcheck.nonlinear_effects(ur5, np.zeros((4, 6)), np.zeros((3, 6)))
    with pytest.raises(armcheck.SizeError, match="^v is 1-D but q is 2-D"):
        armcheck.nonlinear_effects(ur5, np.zeros((4, 6)), np.zeros(6))
    with pytest.raises(armcheck.SizeError, match=r"^q has shape \[2, 3, 6\] \(3-D\)"):
        armcheck.crba(ur5, np.zeros((2, 3, 6)))
    with pytest.raises(armcheck.SizeError, match=r"^q has shape \[\] \(0-D\)"):
        armcheck.crba(ur5, 1.0)


def test_non_finite_inputs_are_named(ur5: armcheck.Model) -> None:
    q = np.zeros((3, 6))
    q[2, 4] = np.nan
    with pytest.raises(armcheck.NotFiniteError) as e:
        armcheck.gravity(ur5, q)
    assert str(e.value) == "q[2, 4] is NaN: every input must be a finite number"
    assert isinstance(e.value, ValueError)
    with pytest.raises(armcheck.NotFiniteError, match=r"^a\[0\] is inf"):
        armcheck.rnea(ur5, np.zeros(6), np.zeros(6), [np.inf, 0, 0, 0, 0, 0])


def test_not_an_array_is_a_type_error(ur5: armcheck.Model) -> None:
    with pytest.raises((TypeError, ValueError)):
        armcheck.crba(ur5, "not numbers")


def test_models_by_name(ur5: armcheck.Model) -> None:
    assert "recursive" in armcheck.model_names()
    assert "lagrange-euler" in armcheck.model_names()
    with pytest.raises(armcheck.UnknownModelError) as e:
        ur5.model("featherstone")
    assert str(e.value).startswith("no dynamics model is called 'featherstone'; the models are")
    assert isinstance(e.value, ValueError)
    with pytest.raises(armcheck.ModelDoesNotFitError, match="^model 'closed-form' does not fit"):
        ur5.model("closed-form")
    paper = armcheck.load(URDF / "spherical_arm.urdf").model("closed-form")
    assert paper.model_name == "closed-form"
    assert paper.crba(np.zeros(3)).shape == (3, 3)


def test_a_quantity_a_model_lacks_is_not_implemented(ur5: armcheck.Model) -> None:
    other = ur5.model("rapier")
    with pytest.raises(armcheck.UnavailableError) as e:
        other.coriolis_matrix(np.zeros(6), np.zeros(6))
    assert str(e.value) == "model 'rapier' does not provide a Coriolis matrix"
    assert isinstance(e.value, NotImplementedError)
    with pytest.raises(armcheck.UnavailableError, match="^state 0 of the batch: model"):
        other.coriolis_matrix(np.zeros((5, 6)), np.zeros((5, 6)))


def test_a_rust_panic_becomes_an_internal_error() -> None:
    from armcheck import _armcheck

    with pytest.raises(armcheck.InternalError) as e:
        _armcheck._raise_panic()
    assert "a panic raised on purpose by _raise_panic" in str(e.value)
    assert isinstance(e.value, Exception)
