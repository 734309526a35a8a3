"""pymunk grasp and place trials: physical outcomes on hand-worked shapes (Defs 2.2, 2.3)."""
import numpy as np
import pytest

from pptutor.geometry.antipodal import friction_half_angle
from pptutor.geometry.placement import hull_faces, stable_placements
from pptutor.objects.polygons2d import Polygon2D, novel_polygon
from pptutor.sim.world2d import GripperSettings, convex_pieces, simulate_grasp, simulate_place

SQUARE = Polygon2D(np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], float) * 0.02)


def tilted(deg):
    """Contacts on the left and right sides of SQUARE, line tilted ``deg`` degrees from the normals."""
    return np.array([-0.02, 0.0]), np.array([0.02, 0.04 * np.tan(np.radians(deg))])


def test_centred_side_grasp_is_rigid_under_both_controls():
    for control in ("force", "position"):
        out = simulate_grasp(SQUARE, tilted(0), mu=0.5, seed=0, settings=GripperSettings(control=control))
        assert out.rigid and out.contact_made and bool(out)
        assert out.max_shift < 0.002 and out.max_turn < np.radians(2)


@pytest.mark.parametrize("mu, inside_deg, outside_deg", [(0.5, 15, 35), (0.2, 5, 20)])
def test_grasp_holds_inside_the_cone_and_slips_outside(mu, inside_deg, outside_deg):
    half = np.degrees(friction_half_angle(mu))
    assert inside_deg < half < outside_deg
    assert simulate_grasp(SQUARE, tilted(inside_deg), mu, seed=1).rigid
    out = simulate_grasp(SQUARE, tilted(outside_deg), mu, seed=1)
    # the object slips: it is squeezed out, or it turns in the grip until the line is inside the cone
    tol = GripperSettings()
    assert not out.rigid and (out.max_shift > tol.tol_shift or out.max_turn > tol.tol_turn)


def test_no_friction_cannot_hold_against_gravity():
    out = simulate_grasp(SQUARE, tilted(0), mu=0.0, seed=0)
    assert not out.rigid and out.max_shift > 0.05


def test_same_seed_same_trial_and_frames_recorded():
    a = simulate_grasp(SQUARE, tilted(10), 0.5, seed=3, record_every=50)
    b = simulate_grasp(SQUARE, tilted(10), 0.5, seed=3, record_every=50)
    assert (a.rigid, a.max_shift, a.max_turn) == (b.rigid, b.max_shift, b.max_turn)
    assert len(a.frames) >= 10 and set(a.frames[0]) == {"t", "palm", "fingers", "object"}
    # the palm is lifted by lift_height before the shake
    assert max(f["palm"][1] for f in a.frames) - a.frames[0]["palm"][1] == pytest.approx(0.08, abs=0.002)


def test_bad_grasp_inputs_raise():
    with pytest.raises(ValueError, match="mu"):
        simulate_grasp(SQUARE, tilted(0), -0.1, seed=0)
    with pytest.raises(ValueError, match="coincide"):
        simulate_grasp(SQUARE, ([0.0, 0.02], [0.0, 0.02]), 0.5, seed=0)
    with pytest.raises(ValueError, match="control"):
        simulate_grasp(SQUARE, tilted(0), 0.5, seed=0, settings=GripperSettings(control="torque"))
    with pytest.raises(TypeError, match="grasp"):
        simulate_grasp(SQUARE, 3.0, 0.5, seed=0)
    with pytest.raises(TypeError, match="obj"):
        simulate_grasp(SQUARE.vertices, tilted(0), 0.5, seed=0)
    with pytest.raises(TypeError, match="mu"):
        simulate_grasp(SQUARE, tilted(0), "rubber", seed=0)
    with pytest.raises(ValueError, match="grip_force"):
        GripperSettings(grip_force=-5.0)
    with pytest.raises(ValueError, match="tol_shift"):
        GripperSettings(tol_shift=np.nan)
    with pytest.raises(ValueError, match="opening"):
        simulate_grasp(SQUARE, ([-0.2, 0.0], [0.2, 0.0]), 0.5, seed=0)     # wider than the gripper


def test_bad_place_inputs_raise():
    down = np.array([0.0, -1.0])
    with pytest.raises(TypeError, match="obj"):
        simulate_place(SQUARE.vertices, down, seed=0)
    with pytest.raises(ValueError, match="settle_time"):
        simulate_place(SQUARE, down, seed=0, settle_time=-1.0)
    with pytest.raises(ValueError, match="angle_noise"):
        simulate_place(SQUARE, down, seed=0, angle_noise=-0.1)
    with pytest.raises(ValueError, match="face"):
        simulate_place(SQUARE, [np.nan, 1.0], seed=0)
    with pytest.raises(ValueError, match="seed"):
        simulate_place(SQUARE, down, seed=-1)
    with pytest.raises(TypeError, match="shake_hz"):
        GripperSettings(shake_hz="fast")


def test_convex_pieces_cover_a_nonconvex_object():
    obj = next(novel_polygon(s) for s in range(50) if not novel_polygon(s).convex)
    pieces = convex_pieces(obj)
    assert len(pieces) >= 2
    area = sum(Polygon2D(p).area for p in pieces)
    assert area == pytest.approx(obj.area, rel=1e-3)


def test_obtuse_triangle_rests_on_long_sides_and_tips_off_the_short_one():
    tri = np.array([[0, 0], [0.06, 0], [0.05, 0.01]])
    tri = Polygon2D(tri - tri.mean(axis=0))
    stable = stable_placements(tri.vertices, tri.com)
    for face in hull_faces(tri.vertices):
        predicted = any(np.allclose(face.normal, s) for s in stable)
        assert simulate_place(tri, face.normal, seed=0) == predicted
    # hand-worked: the short side from (0.06, 0) to (0.05, 0.01) cannot hold the com
    assert len(stable) == 2
    with pytest.raises(ValueError, match="face"):
        simulate_place(tri, np.array([0.0, 1.0]), seed=0)
