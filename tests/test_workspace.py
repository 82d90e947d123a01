"""Workspace (§3.1.1): zones, contact checks and the wafer grid, against hand-derived cases."""

import numpy as np
import pytest

from gam.errors import InputError
from gam.workspace import Chip, Wafer, check_contacts

MM = 1e-3


def test_thesis_chip_dimensions():
    c = Chip()
    assert c.half == pytest.approx((2.5 * MM, 2.5 * MM))
    assert c.no_go == pytest.approx((2.0 * MM, 2.0 * MM))      # 4 × 4 mm zone
    assert c.reach == pytest.approx((3.0 * MM, 3.0 * MM))      # rim + 0.5 mm gap
    assert c.top_z == pytest.approx(0.25 * MM)
    assert c.pitch == pytest.approx((5.5 * MM, 5.5 * MM))


@pytest.mark.parametrize("xy_mm, zone", [
    ((0, 0), "no-go"), ((1.99, -1.99), "no-go"), ((2.0, 0.0), "rim"), ((2.2, 2.2), "rim"),
    ((-2.5, 2.5), "rim"), ((2.6, 0.0), "gap"), ((-2.9, -2.9), "gap"), ((3.1, 0.0), "outside"),
    ((0.0, -5.5), "outside")])
def test_zone_of(xy_mm, zone):
    assert Chip().zone_of(np.array(xy_mm) * MM) == zone


def test_zone_of_vectorised():
    z = Chip().zone_of(np.array([[0, 0], [2.2, 2.2], [2.7, 0]]) * MM)
    assert list(z) == ["no-go", "rim", "gap"]


def test_non_square_chip_zones():
    c = Chip(size_x=6 * MM, size_y=4 * MM, rim=0.5 * MM)
    assert c.no_go == pytest.approx((2.5 * MM, 1.5 * MM))
    assert c.zone_of((2.4 * MM, 0)) == "no-go" and c.zone_of((0, 1.6 * MM)) == "rim"


def test_check_contacts_names_the_offender():
    pos = np.array([[2.2, 2.2, 0.25], [-2.2, 2.2, 0.25], [1.0, 0.0, 0.25]]) * MM
    with pytest.raises(InputError) as e:
        check_contacts(Chip(), pos, file="x.toml")
    msg = str(e.value)
    assert e.value.field == "contacts[2].position_mm"
    assert msg.startswith("x.toml: field 'contacts[2].position_mm': ")
    assert "contacts[2] at (1.0, 0.0) mm lies in the 4×4 mm no-go zone" in msg


def test_check_contacts_outside_and_off_chip():
    with pytest.raises(InputError, match="beyond the rim"):
        check_contacts(Chip(), np.array([[3.2, 0, 0.25]]) * MM)
    with pytest.raises(InputError, match="off the chip"):
        check_contacts(Chip(), np.array([[2.2, 2.2, 0.5]]) * MM)
    check_contacts(Chip(), np.array([[2.2, 2.2, 0.25], [2.5, 0, 0.0], [-2.5, 0, -0.25]]) * MM)


def test_chip_rejects_rim_without_no_go_zone():
    with pytest.raises(ValueError):
        Chip(rim=2.5 * MM)


def test_wafer_grid():
    w = Wafer(nx=3, ny=2, origin=(1 * MM, 2 * MM))
    c = w.centres()
    assert c.shape == (6, 2)
    assert w.chip_ids() == ["r0c0", "r0c1", "r0c2", "r1c0", "r1c1", "r1c2"]
    assert c[1] == pytest.approx([6.5 * MM, 2 * MM])      # one pitch (5 + 0.5 mm) along x
    assert c[4] == pytest.approx([6.5 * MM, 7.5 * MM])
    assert w.chip_at((6.5 * MM + 2.4 * MM, 2 * MM)) == "r0c1"
    assert w.chip_at((1 * MM + 2.75 * MM, 2 * MM)) is None                     # in the dicing gap
    assert w.chip_at((1 * MM + 2.75 * MM, 2 * MM), capture=3 * MM) == "r0c0"   # nearest within 3 mm
    assert w.chip_at((100 * MM, 0), capture=1 * MM) is None


@pytest.mark.parametrize("xy_mm", [(2.5, 0.0), (-2.5, 2.5), (1.0, -2.5), (2.5009, 1.0), (0.0, 2.4991)])
def test_side_face_contacts_pass(xy_mm):
    check_contacts(Chip(), np.array([[*xy_mm, 0.0]]) * MM)


@pytest.mark.parametrize("xy_mm, off_mm", [((2.8, 0.0), 0.3), ((0.0, -2.502), 0.002),
                                            ((2.5, 2.7), 0.2), ((2.8, 2.9), 0.5)])
def test_gap_contact_off_the_side_face_is_rejected(xy_mm, off_mm):
    with pytest.raises(InputError) as e:
        check_contacts(Chip(), np.array([[2.2, 2.2, 0.25], [*xy_mm, 0.0]]) * MM, file="g.toml")
    assert e.value.field == "contacts[1].position_mm"
    assert f"dicing gap {off_mm:g} mm off the chip" in str(e.value)
    assert str(e.value).startswith("g.toml: field 'contacts[1].position_mm': ")


def test_side_face_on_a_rectangular_chip():
    c = Chip(size_x=6 * MM, size_y=4 * MM)
    assert c.on_side_face((3 * MM, 1.9 * MM)) and c.on_side_face((-2.9 * MM, -2 * MM))
    assert not c.on_side_face((2 * MM, 2.3 * MM)) and not c.on_side_face((3 * MM, 2.1 * MM))
    assert list(c.on_side_face(np.array([[3, 0], [0, 0]]) * MM)) == [True, False]
