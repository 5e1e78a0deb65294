"""Acclaim skeleton files (ASF): the bones, their rest directions and their dofs.

Grammar (shared/reference/cmu-asf-amc.md section 1): line oriented, ``#``
starts a comment, commas and parentheses are white space, sections start with
a ``:keyword`` line and may come in any order, CRLF or LF. ``:units`` lengths
are multipliers (local = file value / multiplier); local units are inches as
in the CMU database, so CMU's ``length 0.45`` gives 0.0254 / 0.45 = 0.056444 m
per file unit. Angles in the ASF (``axis``, ``limits``) follow ``angle deg|rad``.

Everything returned is SI: directions are unit vectors in the global rest
frame (y up), lengths metres, angles radians, axis matrices 3x3.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from stx.core.errors import InputError

from .rotations import euler_matrix
from .skeleton import AsfSkeleton, Bone
from .text import read_text, tokenized_lines

METRES_PER_LOCAL_UNIT = 0.0254  # CMU: local length units are inches
#: Longest bone accepted, metres: longer is a unit mistake or a broken file, and the
#: arm's forward kinematics would overflow.
MAX_BONE_METRES = 10.0
#: Largest axis or root angle accepted, in the file's unit (as the AMC reader's MAX_VALUE).
MAX_ANGLE = 1e6
ROTATION_DOFS = ("rx", "ry", "rz")
TRANSLATION_DOFS = ("tx", "ty", "tz")
DOF_TOKENS = ROTATION_DOFS + TRANSLATION_DOFS + ("l",)
KNOWN_SECTIONS = ("version", "name", "units", "documentation", "root", "bonedata",
                  "hierarchy", "skin")


def _number(token: str, source, line: int, what: str) -> float:
    try:
        value = float(token)
    except ValueError:
        raise InputError(f"{what}: {token!r} is not a number", source=source, line=line) from None
    if math.isnan(value):
        raise InputError(f"{what} is NaN", source=source, line=line)
    return value


def _finite(token: str, source, line: int, what: str) -> float:
    value = _number(token, source, line, what)
    if not math.isfinite(value):
        raise InputError(f"{what} is not finite: {token!r}", source=source, line=line)
    return value


def _numbers(tokens, count: int, source, line: int, what: str) -> list:
    if len(tokens) != count:
        raise InputError(f"{what} needs {count} values, got {len(tokens)}", source=source, line=line)
    return [_finite(t, source, line, what) for t in tokens]


class _Parser:
    def __init__(self, lines, source, metres_per_local_unit):
        self.lines = lines  # (line number, tokens, raw text)
        self.source = source
        self.local = metres_per_local_unit
        self.length_multiplier = 1.0
        self.angle_unit = "deg"
        self.name = ""
        self.documentation = []
        self.root = {"order": ("tx", "ty", "tz", "rx", "ry", "rz"), "axis": "XYZ",
                     "position": [0.0, 0.0, 0.0], "orientation": [0.0, 0.0, 0.0]}
        self.raw_bones = []
        self.hierarchy = []
        self.seen = {}

    def fail(self, reason, line):
        raise InputError(reason, source=self.source, line=line)

    def parse(self):
        i = 0
        while i < len(self.lines):
            lineno, tokens, _ = self.lines[i]
            head = tokens[0]
            if not head.startswith(":"):
                self.fail(f"expected a ':keyword' section, got {head!r}", lineno)
            key = head[1:].lower()
            if key in self.seen and key in ("units", "root", "bonedata", "hierarchy"):
                self.fail(f"section :{key} appears twice (first at line {self.seen[key]})", lineno)
            self.seen[key] = lineno
            end = i + 1
            while end < len(self.lines) and not self.lines[end][1][0].startswith(":"):
                end += 1
            body = self.lines[i + 1:end]
            handler = getattr(self, f"_section_{key}", None)
            if handler is not None:
                handler(tokens[1:], body, lineno)
            elif key not in KNOWN_SECTIONS:
                pass  # vendor sections (the spec allows them): skipped
            i = end
        for key in ("bonedata", "hierarchy"):
            if key not in self.seen:
                last = self.lines[-1][0] if self.lines else 1
                self.fail(f"no :{key} section (truncated file?)", last)

    # -- sections -------------------------------------------------------------
    def _section_name(self, args, body, lineno):
        self.name = " ".join(args)

    def _section_documentation(self, args, body, lineno):
        self.documentation = [raw.strip() for _, _, raw in body]

    def _section_units(self, args, body, lineno):
        for line, tokens, _ in body:
            key = tokens[0].lower()
            if key == "length" or key == "mass":
                (value,) = _numbers(tokens[1:], 1, self.source, line, f"units {key}")
                if value <= 0:
                    self.fail(f"units {key} must be positive, got {value}", line)
                if key == "length":
                    self.length_multiplier = value
            elif key == "angle":
                if len(tokens) != 2 or tokens[1].lower() not in ("deg", "rad"):
                    self.fail("units angle must be 'deg' or 'rad'", line)
                self.angle_unit = tokens[1].lower()
            else:
                self.fail(f"unknown unit {tokens[0]!r} (expected mass, length, angle)", line)

    def _section_root(self, args, body, lineno):
        for line, tokens, _ in body:
            key = tokens[0].lower()
            if key == "order":
                order = tuple(t.lower() for t in tokens[1:])
                bad = [t for t in order if t not in DOF_TOKENS[:-1]]
                if bad or len(set(order)) != len(order):
                    self.fail(f"root order {' '.join(tokens[1:])!r} is not a set of "
                              "TX TY TZ RX RY RZ", line)
                self.root["order"] = order
            elif key == "axis":
                if len(tokens) != 2:
                    self.fail("root axis needs one order token such as XYZ", line)
                self.root["axis"] = tokens[1]
                self._check_order(tokens[1], line)
            elif key == "orientation":
                self.root[key] = self.angle_values(tokens[1:], line, "root orientation")
            elif key == "position":
                self.root[key] = _numbers(tokens[1:], 3, self.source, line, "root position")
            else:
                self.fail(f"unknown root field {tokens[0]!r}", line)

    def _check_order(self, token, line):
        if sorted(token.upper()) != ["X", "Y", "Z"]:
            self.fail(f"rotation order {token!r} is not a permutation of XYZ", line)

    def _section_bonedata(self, args, body, lineno):
        current = None
        for line, tokens, _ in body:
            key = tokens[0].lower()
            if key == "begin":
                if current is not None:
                    self.fail("'begin' inside a bone (missing 'end')", line)
                current = {"line": line, "fields": {}, "limits": []}
                continue
            if current is None:
                self.fail(f"{tokens[0]!r} outside a begin ... end bone block", line)
            if key == "end":
                self.raw_bones.append(current)
                current = None
            elif key == "limits" or (key[0] in "-+.0123456789i" and "limits" in current["fields"]
                                     and len(tokens) == 2):
                pairs = tokens[1:] if key == "limits" else tokens
                current["fields"].setdefault("limits", line)
                if len(pairs) % 2:
                    self.fail("limits come in (min max) pairs", line)
                for k in range(0, len(pairs), 2):
                    lo = _number(pairs[k], self.source, line, "limit")
                    hi = _number(pairs[k + 1], self.source, line, "limit")
                    if lo > hi:
                        self.fail(f"limit ({pairs[k]} {pairs[k + 1]}) has min above max", line)
                    current["limits"].append((lo, hi, line))
            elif key in ("id", "name", "direction", "length", "axis", "dof", "bodymass", "cofmass"):
                if key in current["fields"]:
                    self.fail(f"bone field {key!r} given twice", line)
                current["fields"][key] = (line, tokens[1:])
            else:
                self.fail(f"unknown bone field {tokens[0]!r}", line)
        if current is not None:
            self.fail("bone block without 'end' (truncated file?)", current["line"])

    def _section_hierarchy(self, args, body, lineno):
        inside = False
        closed = False
        for line, tokens, _ in body:
            key = tokens[0].lower()
            if key == "begin" and not inside and not closed:
                inside = True
            elif key == "end" and inside:
                inside, closed = False, True
            elif inside:
                if len(tokens) < 2:
                    self.fail(f"hierarchy line names parent {tokens[0]!r} but no children", line)
                self.hierarchy.append((line, tokens[0], tokens[1:]))
            else:
                self.fail(f"unexpected {tokens[0]!r} in :hierarchy (expected begin ... end)", line)
        if inside or not closed:
            self.fail(":hierarchy has no 'end' (truncated file?)" if inside
                      else ":hierarchy needs begin ... end", lineno)

    # -- assembly -------------------------------------------------------------
    def angle_values(self, tokens, line: int, what: str) -> list:
        """Three angles in the file's unit, each within +-MAX_ANGLE (InputError at ``line``)."""
        values = _numbers(tokens, 3, self.source, line, what)
        for token, value in zip(tokens, values):
            if abs(value) > MAX_ANGLE:
                self.fail(f"{what}: angle {token} is beyond +-{MAX_ANGLE:g} (no bone is "
                          f"turned that far)", line)
        return values

    def angle(self, value: float) -> float:
        return math.radians(value) if self.angle_unit == "deg" else value

    def metres(self, value: float) -> float:
        return value / self.length_multiplier * self.local

    def bone(self, raw) -> Bone:
        fields, begin = raw["fields"], raw["line"]
        for key in ("name", "direction", "length"):
            if key not in fields:
                self.fail(f"bone has no {key!r}", begin)
        line, tokens = fields["name"]
        if len(tokens) != 1:
            self.fail("bone name must be one word", line)
        name = tokens[0]
        line, tokens = fields["direction"]
        direction = np.array(_numbers(tokens, 3, self.source, line, f"direction of {name!r}"))
        norm = math.hypot(*direction)  # exact where squaring would overflow (1e308)
        line, tokens = fields["length"]
        (length,) = _numbers(tokens, 1, self.source, line, f"length of {name!r}")
        if length < 0:
            self.fail(f"bone {name!r} has a negative length", line)
        if self.metres(length) > MAX_BONE_METRES:
            self.fail(f"bone {name!r}: length {tokens[0]} units of {self.metres(1.0):.6g} m "
                      f"is over {MAX_BONE_METRES:g} m, longer than any human bone", line)
        if norm < 1e-9 and length > 0:
            self.fail(f"bone {name!r} has a zero direction", fields["direction"][0])
        direction = direction / norm if norm >= 1e-9 else direction
        axis = np.eye(3)
        if "axis" in fields:
            line, tokens = fields["axis"]
            if len(tokens) != 4:
                self.fail(f"axis of {name!r} needs three angles and an order (e.g. XYZ)", line)
            self._check_order(tokens[3], line)
            angles = [self.angle(v) for v in self.angle_values(tokens[:3], line,
                                                               f"axis of {name!r}")]
            axis = euler_matrix(angles, tokens[3])
        dofs = ()
        if "dof" in fields:
            line, tokens = fields["dof"]
            dofs = tuple(t.lower() for t in tokens)
            bad = [t for t in dofs if t not in DOF_TOKENS]
            if bad or len(set(dofs)) != len(dofs):
                self.fail(f"dof of {name!r} must be distinct tokens of {' '.join(DOF_TOKENS)}, "
                          f"got {' '.join(tokens)!r}", line)
        limits = raw["limits"]
        if limits and len(limits) != len(dofs):
            self.fail(f"bone {name!r} has {len(dofs)} dofs but {len(limits)} limit pairs",
                      limits[-1][2])
        converted = []
        for dof, (lo, hi, _) in zip(dofs, limits):
            convert = self.angle if dof in ROTATION_DOFS else self.metres
            converted.append((convert(lo), convert(hi)))
        if not limits:
            converted = [(-math.inf, math.inf)] * len(dofs)
        return Bone(name, direction, self.metres(length), axis, dofs, tuple(converted), begin)

    def build(self) -> AsfSkeleton:
        bones = {}
        for raw in self.raw_bones:
            bone = self.bone(raw)
            if bone.name in bones or bone.name == "root":
                self.fail(f"bone {bone.name!r} is defined twice", bone.line)
            bones[bone.name] = bone
        parent = {}
        for line, par, kids in self.hierarchy:
            if par != "root" and par not in bones:
                self.fail(f"hierarchy names parent {par!r}, which is not a bone", line)
            for kid in kids:
                if kid not in bones:
                    self.fail(f"hierarchy names child {kid!r}, which is not a bone", line)
                if kid in parent:
                    self.fail(f"bone {kid!r} has two parents ({parent[kid]!r} and {par!r})", line)
                parent[kid] = par
        line = self.seen["hierarchy"]
        orphans = [b for b in bones if b not in parent]
        if orphans:
            self.fail(f"bones missing from :hierarchy: {', '.join(orphans)}", line)
        order = _topological(parent)
        if order is None:
            self.fail(":hierarchy contains a cycle", line)
        root = self.root
        root_axis = euler_matrix([self.angle(v) for v in root["orientation"]], root["axis"])
        return AsfSkeleton(
            name=self.name, source=str(self.source),
            metres_per_unit=self.local / self.length_multiplier, angle_unit=self.angle_unit,
            root_order=tuple(root["order"]),
            root_position=np.array([self.metres(v) for v in root["position"]]),
            root_axis=root_axis, bones=bones, parent=parent,
            documentation="\n".join(self.documentation), order=order)


def _topological(parent: dict):
    """Bones ordered parents first, or None when the hierarchy has a cycle."""
    order, placed = [], {"root"}
    pending = list(parent)
    while pending:
        ready = [b for b in pending if parent[b] in placed]
        if not ready:
            return None
        order.extend(ready)
        placed.update(ready)
        pending = [b for b in pending if b not in placed]
    return tuple(order)


def parse_asf_text(text: str, source="<asf>",
                   metres_per_local_unit: float = METRES_PER_LOCAL_UNIT) -> AsfSkeleton:
    """Parse ASF ``text``; ``source`` names it in error messages."""
    lines = tokenized_lines(text)
    if not lines:
        raise InputError("the file is empty (no ASF sections)", source=source)
    parser = _Parser(lines, source, metres_per_local_unit)
    parser.parse()
    return parser.build()


def parse_asf(path, metres_per_local_unit: float = METRES_PER_LOCAL_UNIT) -> AsfSkeleton:
    """Parse the ASF file at ``path`` (see :func:`parse_asf_text`)."""
    path = Path(path)
    return parse_asf_text(read_text(path), path, metres_per_local_unit)
