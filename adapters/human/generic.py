"""stx's built-in generic adult skeleton, written as ASF text.

The default of the ``human`` platform when no ``--asf`` is given, and the
skeleton used to read a CMU clip whose own ASF is not at hand. It is stx's own
definition, not a copy of a CMU file: a 1.75 m adult in a T-pose with
segment lengths from standard anthropometric proportions of stature H
(Winter, *Biomechanics and Motor Control of Human Movement*, segment-length
figure: upper arm 0.186 H, forearm 0.146 H, thigh 0.245 H, shank 0.246 H,
shoulder height 0.818 H), rounded, with clean rest directions.

It follows the CMU conventions exactly where the meaning of the AMC angles
depends on them: the same 31 nodes and bone names, the same dofs in the same
order, the same ``axis`` angles, y up, the subject's left +x, facing +z. So any
CMU clip can be read with it (with this body's proportions).

Limits are CMU's, except the right shoulder (rhumerus): CMU's (-90 60)
(-90 90) (-90 90) do not let a straight arm rise above horizontal in front,
which people do and CMU's own clips exceed (13_17 rz to -100, 13_29 rx to
-105 degrees), so the built-in arm allows rx -110..150, rz -120..90.

Lengths are given in metres: ``length 0.0254`` says the file's values are
0.0254 per local unit (inch), i.e. metres.
"""

GENERIC_ASF = """\
# stx generic adult skeleton (1.75 m), ASF 1.10, CMU bone names and conventions
:version 1.10
:name stx-generic-adult
:units
  mass 1.0
  length 0.0254
  angle deg
:documentation
  Generic adult right-handed skeleton written for stx (not measured).
  Lengths in metres; T-pose, y up, facing +z, subject's left +x.
:root
  order TX TY TZ RX RY RZ
  axis XYZ
  position 0 0 0
  orientation 0 0 0
:bonedata
  begin
    id 1
    name lhipjoint
    direction 0.6 -0.75 0.28
    length 0.13
    axis 0 0 0 XYZ
  end
  begin
    id 2
    name lfemur
    direction 0.34202 -0.939693 0
    length 0.43
    axis 0 0 20 XYZ
    dof rx ry rz
    limits (-160 20) (-70 70) (-60 70)
  end
  begin
    id 3
    name ltibia
    direction 0.34202 -0.939693 0
    length 0.43
    axis 0 0 20 XYZ
    dof rx
    limits (-10 170)
  end
  begin
    id 4
    name lfoot
    direction 0.1 -0.25 0.96
    length 0.14
    axis -90 0 20 XYZ
    dof rx rz
    limits (-45 90) (-70 20)
  end
  begin
    id 5
    name ltoes
    direction 0 0 1
    length 0.06
    axis -90 0 20 XYZ
    dof rx
    limits (-90 20)
  end
  begin
    id 6
    name rhipjoint
    direction -0.6 -0.75 0.28
    length 0.13
    axis 0 0 0 XYZ
  end
  begin
    id 7
    name rfemur
    direction -0.34202 -0.939693 0
    length 0.43
    axis 0 0 -20 XYZ
    dof rx ry rz
    limits (-160 20) (-70 70) (-70 60)
  end
  begin
    id 8
    name rtibia
    direction -0.34202 -0.939693 0
    length 0.43
    axis 0 0 -20 XYZ
    dof rx
    limits (-10 170)
  end
  begin
    id 9
    name rfoot
    direction -0.1 -0.25 0.96
    length 0.14
    axis -90 0 -20 XYZ
    dof rx rz
    limits (-45 90) (-20 70)
  end
  begin
    id 10
    name rtoes
    direction 0 0 1
    length 0.06
    axis -90 0 -20 XYZ
    dof rx
    limits (-90 20)
  end
  begin
    id 11
    name lowerback
    direction 0 1 0
    length 0.13
    axis 0 0 0 XYZ
    dof rx ry rz
    limits (-20 45) (-30 30) (-30 30)
  end
  begin
    id 12
    name upperback
    direction 0 1 0
    length 0.13
    axis 0 0 0 XYZ
    dof rx ry rz
    limits (-20 45) (-30 30) (-30 30)
  end
  begin
    id 13
    name thorax
    direction 0 1 0
    length 0.13
    axis 0 0 0 XYZ
    dof rx ry rz
    limits (-20 45) (-30 30) (-30 30)
  end
  begin
    id 14
    name lowerneck
    direction 0 1 0
    length 0.09
    axis 0 0 0 XYZ
    dof rx ry rz
    limits (-20 45) (-30 30) (-30 30)
  end
  begin
    id 15
    name upperneck
    direction 0 1 0
    length 0.09
    axis 0 0 0 XYZ
    dof rx ry rz
    limits (-20 45) (-30 30) (-30 30)
  end
  begin
    id 16
    name head
    direction 0 1 0
    length 0.11
    axis 0 0 0 XYZ
    dof rx ry rz
    limits (-20 45) (-30 30) (-30 30)
  end
  begin
    id 17
    name lclavicle
    direction 0.93 0.35 -0.1
    length 0.19
    axis 0 0 0 XYZ
    dof ry rz
    limits (-20 10) (0 20)
  end
  begin
    id 18
    name lhumerus
    direction 1 0 0
    length 0.32
    axis 180 -30 -90 XYZ
    dof rx ry rz
    limits (-60 90) (-90 90) (-90 90)
  end
  begin
    id 19
    name lradius
    direction 1 0 0
    length 0.17
    axis 180 -30 -90 XYZ
    dof rx
    limits (-10 170)
  end
  begin
    id 20
    name lwrist
    direction 1 0 0
    length 0.085
    axis 0 90 90 XYZ
    dof ry
    limits (-180 0)
  end
  begin
    id 21
    name lhand
    direction 1 0 0
    length 0.07
    axis 0 90 90 XYZ
    dof rx rz
    limits (-90 90) (-45 45)
  end
  begin
    id 22
    name lfingers
    direction 1 0 0
    length 0.10
    axis 0 90 90 XYZ
    dof rx
    limits (0 90)
  end
  begin
    id 23
    name lthumb
    direction 0.707107 0 0.707107
    length 0.06
    axis -90 45 0 XYZ
    dof rx rz
    limits (-45 45) (-45 45)
  end
  begin
    id 24
    name rclavicle
    direction -0.93 0.35 -0.1
    length 0.19
    axis 0 0 0 XYZ
    dof ry rz
    limits (-10 20) (-20 0)
  end
  begin
    id 25
    name rhumerus
    direction -1 0 0
    length 0.32
    axis 180 30 90 XYZ
    dof rx ry rz
    limits (-110 150) (-90 90) (-120 90)
  end
  begin
    id 26
    name rradius
    direction -1 0 0
    length 0.17
    axis 180 30 90 XYZ
    dof rx
    limits (-10 170)
  end
  begin
    id 27
    name rwrist
    direction -1 0 0
    length 0.085
    axis 0 -90 -90 XYZ
    dof ry
    limits (-180 0)
  end
  begin
    id 28
    name rhand
    direction -1 0 0
    length 0.07
    axis 0 -90 -90 XYZ
    dof rx rz
    limits (-90 90) (-45 45)
  end
  begin
    id 29
    name rfingers
    direction -1 0 0
    length 0.10
    axis 0 -90 -90 XYZ
    dof rx
    limits (0 90)
  end
  begin
    id 30
    name rthumb
    direction -0.707107 0 0.707107
    length 0.06
    axis -90 -45 0 XYZ
    dof rx rz
    limits (-45 45) (-45 45)
  end
:hierarchy
  begin
    root lhipjoint rhipjoint lowerback
    lhipjoint lfemur
    lfemur ltibia
    ltibia lfoot
    lfoot ltoes
    rhipjoint rfemur
    rfemur rtibia
    rtibia rfoot
    rfoot rtoes
    lowerback upperback
    upperback thorax
    thorax lowerneck lclavicle rclavicle
    lowerneck upperneck
    upperneck head
    lclavicle lhumerus
    lhumerus lradius
    lradius lwrist
    lwrist lhand lthumb
    lhand lfingers
    rclavicle rhumerus
    rhumerus rradius
    rradius rwrist
    rwrist rhand rthumb
    rhand rfingers
  end
"""

GENERIC_SOURCE = "built-in generic adult"


def generic_skeleton():
    """The built-in skeleton, parsed (an :class:`~stx.adapters.human.asf.AsfSkeleton`)."""
    from .asf import parse_asf_text

    return parse_asf_text(GENERIC_ASF, GENERIC_SOURCE)
