"""Serial arms out of URDF files (ROS's Unified Robot Description Format, XML).

:func:`read_urdf_arm` turns the joints from a base link to a tip link into a
:class:`SerialChain`. A URDF joint's ``<origin>`` leads from its parent link's
frame to its child link's, which is the joint's frame: exactly a
:class:`RevoluteJoint`'s origin. Only ``<link>`` and ``<joint>`` elements
directly under ``<robot>`` are read (meshes, visuals, collisions, ``<gazebo>``,
``<transmission>`` are ignored); joints off the path are checked for their
type, parent and child only. Metres, radians, seconds. The standard library's
expat parses, and gives each element's line for the error messages.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement
from xml.parsers import expat

import numpy as np

from .errors import InputError
from .limits import PLAUSIBLE
from .kinematics import RevoluteJoint, SerialChain, homogeneous, rot_x, rot_y, rot_z
from .validation import frozen

MOVABLE = ("revolute", "continuous", "prismatic", "floating", "planar")
ROTATING = ("revolute", "continuous")
#: position limits, rad, given to a ``continuous`` joint (one turn either way)
CONTINUOUS_LIMIT = 2 * np.pi
#: the largest |position limit| (rad) of a ``revolute`` joint stx takes: two turns
#: either way (a FANUC LR Mate's J6 turns 720 degrees either way)
REVOLUTE_LIMIT = 4 * np.pi
#: the largest ``<origin xyz>`` component (m) stx takes: more than any robot's link,
#: and far enough from overflow for the squares forward kinematics and registration form
LONGEST_ORIGIN = 100.0
#: a joint name on the arm's path: it names a column of the CSV and JSON programs
#: stx writes (ROS names: letters, digits and ``_``; also ``/``, ``.`` and ``-``)
JOINT_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_/.\-]*")


class TiedTipsError(InputError):
    """Several leaves below link ``base`` tie for the default tip link: ``tips``."""

    def __init__(self, base: str, tips, source=None):
        self.base, self.tips = base, tuple(tips)
        super().__init__(f"{self.tips_tie()}: give tip_link", source)

    def tips_tie(self) -> str:
        """What ties, e.g. ``2 tip links below 'base' tie (left_gripper, right_gripper)``."""
        return f"{len(self.tips)} tip links below {self.base!r} tie ({', '.join(self.tips)})"


@dataclass(frozen=True, eq=False)
class UrdfArm:
    """One serial chain of a URDF, base link to tip link.

    Parameters
    ----------
    chain : SerialChain
        Revolute joints only, named as in the file; fixed joints folded in.
    lower, upper : ndarray, shape (dof,)
        Position limits, rad, from ``<limit lower= upper=>``.
    velocity : ndarray, shape (dof,)
        Speed limits, rad/s, from ``<limit velocity=>`` (at most 100 rad/s: a larger
        value is a placeholder, and is taken as 100).
    base_link, tip_link, source : str
        Link names and the file's path.
    robot : str
        The ``<robot name=...>`` (empty if it has none).
    """

    chain: SerialChain
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    base_link: str
    tip_link: str
    source: str
    robot: str = ""


class _Urdf:
    """A parsed file: its ``<link>`` and ``<joint>`` elements and each element's line."""

    def __init__(self, path):
        self.source = str(path)
        try:
            data = Path(path).read_bytes()
        except OSError as exc:
            raise InputError(f"cannot read the file: {exc.strerror or exc}", self.source) from None
        self.lines, stack = {}, []  # lines: element -> 1-based line of its start tag
        parser = expat.ParserCreate()

        def start(tag, attrs):
            element = SubElement(stack[-1], tag, attrs) if stack else Element(tag, attrs)
            self.lines[element] = parser.CurrentLineNumber
            stack.append(element)

        parser.StartElementHandler, parser.EndElementHandler = start, lambda tag: stack.pop()
        try:
            parser.Parse(data, True)
        except expat.ExpatError as exc:
            raise InputError(f"not XML: {expat.ErrorString(exc.code)}", self.source,
                             exc.lineno) from None
        robot = next(iter(self.lines))  # the first element started: the document's root
        if robot.tag != "robot":
            raise self.error(f"the root element is <{robot.tag}>, not <robot>", robot)
        self.robot = robot.get("name", "")
        self.links = {}
        for element in robot.findall("link"):
            name = element.get("name")
            if not name or name in self.links:
                raise self.error(f"a <link> with no name or a repeated name: {name!r}", element)
            self.links[name] = element
        self.parent_joint, self.children = {}, {name: [] for name in self.links}
        for joint in robot.findall("joint"):
            name, kind = joint.get("name"), joint.get("type")
            if kind not in MOVABLE + ("fixed",):
                raise self.error(f"joint {name!r} has type {kind!r}, unknown to URDF", joint)
            parent, child = self.end(joint, "parent"), self.end(joint, "child")
            if child in self.parent_joint:
                raise self.error(f"link {child!r} has two parents, joints "
                                 f"{self.parent_joint[child].get('name')!r} and {name!r}", joint)
            self.parent_joint[child] = joint
            self.children[parent].append(joint)
        reaches_root = set()
        for link in self.links:  # each link has one parent at most: walk up to a root
            seen = []
            while link in self.parent_joint and link not in reaches_root:
                if link in seen:
                    raise self.error(f"the joints form a cycle through link {link!r}",
                                     self.parent_joint[link])
                seen.append(link)
                link = self.end(self.parent_joint[link], "parent")
            reaches_root.update(seen)

    def error(self, reason: str, element=None) -> InputError:
        return InputError(reason, self.source, self.lines.get(element))

    def end(self, joint, which: str) -> str:
        """The link named by ``joint``'s ``<parent>`` or ``<child>`` element."""
        element = joint.find(which)
        if element is None or not element.get("link"):
            raise self.error(f"joint {joint.get('name')!r} has no <{which} link=...>", joint)
        if element.get("link") not in self.links:
            raise self.error(f"joint {joint.get('name')!r}: there is no link "
                             f"{element.get('link')!r}", element)
        return element.get("link")

    def known(self, link: str, role: str) -> str:
        names = list(self.links)
        if link not in names:
            more = f", ... ({len(names)} links)" if len(names) > 6 else ""
            raise self.error(f"no {role} link {link!r}; links are {', '.join(names[:6])}{more}")
        return link

    def numbers(self, element, attr: str, default: tuple, what: str) -> np.ndarray:
        """Attribute ``attr`` of ``element``: len(default) finite floats, ``default`` if absent."""
        text = None if element is None else element.get(attr)
        if text is None:
            return np.array(default, dtype=float)
        try:
            values = np.array([float(v) for v in text.split()])
        except ValueError:
            values = np.array([])
        if values.shape != (len(default),) or not np.isfinite(values).all():
            count = "a finite number" if len(default) == 1 else f"{len(default)} finite numbers"
            raise self.error(f"{what} {attr}={text!r} is not {count}", element)
        return values

    def origin(self, joint) -> np.ndarray:
        """``<origin xyz rpy>`` as (4, 4); rpy turns about fixed X, Y, Z: Rz(y) Ry(p) Rx(r)."""
        element, what = joint.find("origin"), f"joint {joint.get('name')!r}: <origin>"
        xyz = self.numbers(element, "xyz", (0.0, 0.0, 0.0), what)
        if np.abs(xyz).max() > LONGEST_ORIGIN:
            raise self.error(f"{what} xyz has a component of {np.abs(xyz).max():g} m, more "
                             f"than {LONGEST_ORIGIN:g} m", element)
        roll, pitch, yaw = self.numbers(element, "rpy", (0.0, 0.0, 0.0), what)
        return homogeneous(rot_z(yaw) @ rot_y(pitch) @ rot_x(roll), xyz)

    def limits(self, joint) -> tuple[float, float, float]:
        """(lower, upper, velocity) of a revolute or continuous joint: rad, rad, rad/s."""
        name, limit = joint.get("name"), joint.find("limit")
        if limit is None:
            raise self.error(f"{joint.get('type')} joint {name!r} has no <limit>", joint)
        what = f"joint {name!r}: <limit>"
        if "velocity" not in limit.attrib:
            raise self.error(f"{what} has no velocity=", limit)
        (velocity,) = self.numbers(limit, "velocity", (0.0,), what)
        slowest, fastest = PLAUSIBLE["velocity"]
        if not velocity >= slowest:
            raise self.error(f"joint {name!r}: velocity limit {velocity:g} rad/s is below "
                             f"{slowest:g} rad/s, the slowest stx retimes", limit)
        velocity = min(velocity, fastest)  # a placeholder (Baxter's head_pan: 10000 rad/s)
        if joint.get("type") == "continuous":
            return -CONTINUOUS_LIMIT, CONTINUOUS_LIMIT, velocity
        lower, upper = (self.numbers(limit, end, (0.0,), what)[0] for end in ("lower", "upper"))
        if lower >= upper:
            raise self.error(f"joint {name!r}: lower limit {lower:g} rad is not below upper "
                             f"limit {upper:g} rad (an absent one is 0)", limit)
        if max(-lower, upper) > REVOLUTE_LIMIT:
            raise self.error(f"joint {name!r}: limits [{lower:g}, {upper:g}] rad go beyond "
                             f"two turns either way (a joint that turns without end is "
                             f"'continuous')", limit)
        return lower, upper, velocity

    def default_tip(self, base: str) -> str:
        """The leaf below ``base`` with the most movable, then rotating, then any joints."""
        leaves, stack = [], [(base, (0, 0, 0))]
        while stack:
            link, (movable, rotating, depth) = stack.pop()
            if not self.children[link]:
                leaves.append(((movable, rotating, depth), link))
            for joint in self.children[link]:
                kind = joint.get("type")
                key = (movable + (kind in MOVABLE), rotating + (kind in ROTATING), depth + 1)
                stack.append((self.end(joint, "child"), key))
        best = max(key for key, _ in leaves)
        tips = sorted(link for key, link in leaves if key == best)
        if len(tips) > 1:
            raise TiedTipsError(base, tips, self.source)
        return tips[0]


def urdf_links(path) -> tuple[str, ...]:
    """Names of the links of the URDF file ``path``, in file order."""
    return tuple(_Urdf(path).links)


def read_urdf_arm(path, base_link: str | None = None, tip_link: str | None = None) -> UrdfArm:
    """The serial chain of the URDF file ``path`` from ``base_link`` to ``tip_link``.

    ``base_link`` defaults to the root link (no joint's child). ``tip_link``
    defaults to the leaf below the base whose path has the most movable
    (non-fixed) joints; among ties, the most revolute and continuous ones; among
    those, the most joints of all. Leaves that still tie (Baxter's two arms)
    raise TiedTipsError: give ``tip_link``. The tip must lie below the base.

    ``revolute`` joints take ``<limit lower upper velocity>`` (absent lower or
    upper: 0; at most two turns either way, REVOLUTE_LIMIT); ``continuous``
    joints get [-2 pi, 2 pi] rad (CONTINUOUS_LIMIT) and need ``<limit
    velocity=>``. A velocity limit below 0.01 rad/s is refused (the retimer's
    floor, :data:`~.limits.PLAUSIBLE`) and one above 100 rad/s taken as 100.
    Joints on the path need plain, distinct names (:data:`JOINT_NAME`: they
    name program columns); origins no component beyond LONGEST_ORIGIN. ``fixed`` joints before the first revolute
    one make the chain's base, those after the last its tool, the others fold
    into the next origin. ``<axis>`` defaults to (1, 0, 0), ``<origin>`` to 0.
    A ``prismatic``, ``floating``, ``planar`` or ``<mimic>`` joint on the path,
    and anything malformed, raise InputError, one line ``file:line: reason``.
    """
    urdf = _Urdf(path)
    if base_link is None:
        roots = [link for link in urdf.links if link not in urdf.parent_joint]
        if len(roots) != 1:
            raise urdf.error(f"{len(roots)} root links ({', '.join(roots[:6]) or 'no links'}): "
                             f"give base_link")
        base_link = roots[0]
    base_link = urdf.known(base_link, "base")
    tip_link = urdf.default_tip(base_link) if tip_link is None else urdf.known(tip_link, "tip")
    path_joints, link = [], tip_link
    while link != base_link:
        if link not in urdf.parent_joint:
            raise urdf.error(f"tip link {tip_link!r} is not below base link {base_link!r}")
        path_joints.append(urdf.parent_joint[link])
        link = urdf.end(path_joints[-1], "parent")
    joints, limits, base, pending = [], [], None, np.eye(4)
    for joint in reversed(path_joints):
        name, kind = joint.get("name"), joint.get("type")
        if kind == "fixed":
            pending = pending @ urdf.origin(joint)
            continue
        if kind not in ROTATING:
            raise urdf.error(f"joint {name!r} is {kind}: stx's chains are revolute only", joint)
        if name is None or not JOINT_NAME.fullmatch(name):
            raise urdf.error(f"joint name {name!r} is not a plain name (letters, digits, _, /, "
                             f". and -; not a digit first): it names a program column", joint)
        if name in (j.name for j in joints):
            raise urdf.error(f"joint name {name!r} is used twice on the arm", joint)
        if joint.find("mimic") is not None:
            raise urdf.error(f"joint {name!r} mimics another joint: <mimic> is not supported",
                             joint.find("mimic"))
        axis_element = joint.find("axis")
        axis = urdf.numbers(axis_element, "xyz", (1.0, 0.0, 0.0), f"joint {name!r}: <axis>")
        if np.linalg.norm(axis) < 1e-12:
            raise urdf.error(f"joint {name!r}: the axis is zero", axis_element)
        limits.append(urdf.limits(joint))
        if base is None:
            base, pending = pending, np.eye(4)
        joints.append(RevoluteJoint(name, pending @ urdf.origin(joint), axis))
        pending = np.eye(4)
    if not joints:
        raise urdf.error(f"no revolute joint between {base_link!r} and {tip_link!r}")
    lower, upper, velocity = (frozen(v) for v in zip(*limits))
    return UrdfArm(SerialChain(joints, base=base, tool=pending), lower, upper, velocity,
                   base_link, tip_link, urdf.source, urdf.robot)
