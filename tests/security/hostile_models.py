"""Hostile URDF and MJCF files, built here (issue 21 items 1-3, 11, 12): each is a class of input, not one file."""

from __future__ import annotations

INERTIAL = '<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'


def urdf_chain(n: int, inertial: bool = False) -> str:
    """A URDF of ``n`` links chained by ``n - 1`` revolute joints (a few thousand crash urdfdom/Pinocchio)."""
    body = INERTIAL if inertial else ""
    links = "".join(f'<link name="l{i}">{body}</link>' for i in range(n))
    joints = "".join(f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
                     f'<axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>'
                     for i in range(n - 1))
    return f'<robot name="chain">{links}{joints}</robot>'


def mjcf_nested(n: int) -> str:
    """An MJCF of ``n`` bodies, each nested in the previous one."""
    opened = "".join(f'<body name="b{i}"><joint name="j{i}"/><geom size="0.1" mass="1"/>' for i in range(n))
    return f'<mujoco model="nest"><worldbody>{opened}{"</body>" * n}</worldbody></mujoco>'


def mjcf_replicated(levels: int = 6, count: int = 40) -> str:
    """Nested ``<replicate>``: ``count ** levels`` bodies from about a kilobyte (6 x 40: 4e9)."""
    inner = '<body name="b"><joint name="j"/><geom size="0.01" mass="0.1"/></body>'
    for k in range(levels):
        inner = f'<replicate count="{count}" offset="0.01 0 0" sep="r{k}">{inner}</replicate>'
    return f'<mujoco model="rep"><worldbody>{inner}</worldbody></mujoco>'


def mjcf_self_attach(filename: str) -> str:
    """An MJCF whose model asset is the file itself, attached in its own body (MuJoCo recurses forever)."""
    return (f'<mujoco model="self"><asset><model name="me" file="{filename}"/></asset>'
            f'<worldbody><body name="a"><attach model="me" prefix="p"/></body></worldbody></mujoco>')


def mjcf_generator(tag: str) -> str:
    """An MJCF with one element of a generator kind (composite, flexcomp, ...) in its world body."""
    inner = {
        "composite": '<composite type="particle" count="100 100 100" spacing="0.01"><geom size="0.001"/></composite>',
        "flexcomp": '<flexcomp name="f" type="grid" count="1000 1000 1" spacing="0.01 0.01 0.01" dim="2"/>',
        "frame": "",
    }[tag]
    return f'<mujoco model="gen"><worldbody><body name="a"><joint name="j"/><geom size="0.1"/>{inner}</body>' \
           f'</worldbody></mujoco>'


def mjcf_hfield(n: int = 30_000) -> str:
    """An MJCF with an ``n`` x ``n`` height field and no data: MuJoCo allocates n**2 samples while parsing."""
    return (f'<mujoco model="hf"><asset><hfield name="h" nrow="{n}" ncol="{n}" size="1 1 1 1"/></asset>'
            f'<worldbody/></mujoco>')


#: Each kind of MJCF file reference: (label, element text with {path}).
FILE_REFERENCES = {
    "model asset": '<asset><model name="m" file="{path}"/></asset>',
    "mesh": '<asset><mesh name="m" file="{path}"/></asset>',
    "texture": '<asset><texture name="t" type="2d" file="{path}"/></asset>',
    "cube texture": '<asset><texture name="t" type="cube" fileright="{path}"/></asset>',
    "hfield": '<asset><hfield name="h" file="{path}"/></asset>',
    "skin": '<deformable><skin name="s" file="{path}"/></deformable>',
    "meshdir": '<compiler meshdir="{path}"/>',
    "texturedir": '<compiler texturedir="{path}"/>',
    "assetdir": '<compiler assetdir="{path}"/>',
    "include": '<include file="{path}"/>',
}


def mjcf_with(fragment: str) -> str:
    """A two-link MJCF leg (hinges ``hip_pitch`` and ``knee``, foot body ``foot``) with ``fragment`` before it."""
    return (f'<mujoco model="leg"><compiler angle="radian"/>{fragment}<worldbody>'
            f'<body name="thigh" pos="0 0 1"><joint name="hip_pitch" axis="0 1 0" range="-1 1"/>'
            f'<inertial pos="0 0 -0.2" mass="2" diaginertia="0.02 0.02 0.002"/>'
            f'<body name="shin" pos="0 0 -0.4"><joint name="knee" axis="0 1 0" range="-2 0"/>'
            f'<inertial pos="0 0 -0.2" mass="1" diaginertia="0.01 0.01 0.001"/>'
            f'<body name="foot" pos="0 0 -0.4"><inertial pos="0 0 0" mass="0.2" diaginertia="1e-4 1e-4 1e-4"/>'
            f'</body></body></body></worldbody>'
            f'<actuator><motor name="m_hip" joint="hip_pitch" gear="10" ctrlrange="-5 5"/>'
            f'<motor name="m_knee" joint="knee" gear="10" ctrlrange="-5 5"/></actuator></mujoco>')
