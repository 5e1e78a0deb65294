import numpy as np
import pytest

from stx.adapters.baxter import BaxterRightArm
from stx.adapters.motoman import MotomanHP3JC
from stx.core import RevoluteJoint, SerialChain, ValidationError, dh_chain
from stx.plugins.testing import check_skeleton


def trans_z(d):
    m = np.eye(4)
    m[2, 3] = d
    return m


def trans_x(a):
    m = np.eye(4)
    m[0, 3] = a
    return m


def rot_z(t):
    m = np.eye(4)
    m[:2, :2] = [[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]]
    return m


def rot_x(t):
    m = np.eye(4)
    m[1:3, 1:3] = [[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]]
    return m


def dh_product(rows, q):
    """Thesis eqs. 3.1-3.5 literally: T = prod Trans_z(d) Rot_z(theta) Trans_x(a) Rot_x(alpha)."""
    frames, t = [np.eye(4)], np.eye(4)
    for (offset, d, a, alpha), qi in zip(rows, q):
        t = t @ trans_z(d) @ rot_z(qi + offset) @ trans_x(a) @ rot_x(alpha)
        frames.append(t)
    return frames


ROWS = [(0.0, 0.157, 0.0, -np.pi / 2), (-np.pi / 2, 0, 0.26, np.pi), (0, 0, 0.03, -np.pi / 2),
        (0, -0.27, 0, np.pi / 2), (0, 0, 0, -np.pi / 2), (0, -0.135, 0, 0), (0.3, 0.1, 0.2, 1.0)]


def test_dh_chain_equals_the_product_of_primitive_transforms():
    chain = dh_chain([f"j{i}" for i in range(7)], ROWS)
    rng = np.random.default_rng(0)
    for q in rng.uniform(-3, 3, size=(25, 7)):
        frames = dh_product(ROWS, q)
        np.testing.assert_allclose(chain.fk(q), frames[-1], atol=1e-12)
        # joint k's frame sits at DH frame k-1 (the axis it turns about)
        got = chain.fk_all(q)
        for k in range(7):
            np.testing.assert_allclose(got[k, :3, 3], frames[k][:3, 3], atol=1e-12)
            np.testing.assert_allclose(got[k, :3, 2], frames[k][:3, 2], atol=1e-12)


def test_batched_shapes_and_large_batches_match_single_evaluations():
    chain = dh_chain([f"j{i}" for i in range(7)], ROWS)
    rng = np.random.default_rng(1)
    q = rng.uniform(-3, 3, size=(2, 3, 7))
    assert chain.fk(q).shape == (2, 3, 4, 4)
    assert chain.fk_all(q).shape == (2, 3, 8, 4, 4)
    assert chain.jacobian(q).shape == (2, 3, 6, 7)
    np.testing.assert_allclose(chain.fk(q)[1, 2], chain.fk(q[1, 2]), atol=1e-13)
    big = rng.uniform(-3, 3, size=(70000, 7))  # more than one internal chunk
    pos = chain.tool_positions(big)
    picks = [0, 65535, 65536, 69999]
    np.testing.assert_allclose(pos[picks], chain.tool_positions(big[picks]), atol=1e-13)


def test_planar_two_link_jacobian_by_hand():
    a1, a2 = 0.7, 0.4
    chain = dh_chain(["q1", "q2"], [(0, 0, a1, 0), (0, 0, a2, 0)])
    q1, q2 = 0.3, -1.1
    s1, c1, s12, c12 = np.sin(q1), np.cos(q1), np.sin(q1 + q2), np.cos(q1 + q2)
    want = np.array([[-a1 * s1 - a2 * s12, -a2 * s12],
                     [a1 * c1 + a2 * c12, a2 * c12],
                     [0, 0], [0, 0], [0, 0], [1, 1]])
    np.testing.assert_allclose(chain.jacobian([q1, q2]), want, atol=1e-12)
    np.testing.assert_allclose(chain.tool_positions([q1, q2]),
                               [a1 * c1 + a2 * c12, a1 * s1 + a2 * s12, 0], atol=1e-12)


@pytest.mark.parametrize("platform", [MotomanHP3JC(), BaxterRightArm(), BaxterRightArm(frame="s0")],
                         ids=["motoman", "baxter", "baxter-s0"])
def test_platforms_pass_the_conformance_checks(platform):
    # includes the Jacobian against central finite differences
    check_skeleton(platform, n_configs=50)


def test_generic_axes_and_offsets():
    # a joint about x with an offset, after a fixed translation
    origin = np.eye(4)
    origin[:3, 3] = [0, 0, 1]
    chain = SerialChain([RevoluteJoint("a", origin, (2, 0, 0), offset=0.5)],
                        tool=np.array([[1, 0, 0, 0], [0, 1, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1.0]]))
    th = 0.25 + 0.5
    np.testing.assert_allclose(chain.tool_positions(0.25 * np.ones(1)),
                               [0, np.cos(th), 1 + np.sin(th)], atol=1e-12)


def test_wrong_joint_count_is_refused():
    with pytest.raises(ValidationError, match=r"expected \(\.\.\., 6\)"):
        MotomanHP3JC().fk(np.zeros(5))
