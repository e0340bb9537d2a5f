"""The validated, frozen description of one hand: every dimension in mm, every angle in degrees.

Everything downstream (skeleton, CAD, MJCF) reads a :class:`HandSpec`; nothing reads the YAML.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass

FINGERS = ("index", "middle", "ring", "little")
FINGER_JOINTS = ("mcp", "pip", "dip")
# Stations along a ray where a section (width, height) is given: the metacarpal base, the three
# joints (both parts meeting there share the section, so their rolling surfaces match) and the tip.
STATIONS = ("base", "mcp", "pip", "dip", "tip")
THUMB_JOINTS = ("mcp", "ip")
THUMB_STATIONS = ("base", "mcp", "ip", "tip")
SIDES = ("right", "left")  # a left hand is the right one mirrored (rimcad.skeleton.mirror)


@dataclass(frozen=True)
class JointSpec:
    name: str
    rolling_radius_mm: float
    rom_deg: tuple[float, float]
    coupling_radius_mm: float | None  # tendon centreline radius of the PIP-DIP coupling groove


@dataclass(frozen=True)
class CmcSpec:
    """The carpometacarpal joint of a ray (Table 2): fixed to the carpals, or rolling in flexion."""

    joint: str  # "fixed" or "rolling"
    rolling_radius_mm: float | None = None
    rom_deg: tuple[float, float] | None = None


@dataclass(frozen=True)
class FingerSpec:
    name: str
    proximal_length_mm: float  # Table 1 PIP-MCP, contact point to contact point
    middle_length_mm: float  # Table 1 DIP-PIP
    distal_length_mm: float  # Table 1 TIP-DIP
    metacarpal_length_mm: float  # base face to the MCP rolling centre
    carpal_offset_mm: float  # DH frame 0 to the metacarpal base (Table 5 link 2)
    base_mm: tuple[float, float, float]  # DH frame 0 in the hand frame
    splay_deg: float  # turn of the ray about the hand's palmar axis, toward the thumb positive
    roll_deg: float  # carpal arch: turn of the ray about its own axis, palmar face toward +z positive
    cmc: CmcSpec
    width_mm: dict[str, float]
    height_mm: dict[str, float]


@dataclass(frozen=True)
class BallJointSpec:
    """The 1st CMC (section 2.1.2, Fig. 2(c)): a spherical plain bearing in the carpal block and
    a linear shaft from its inner ring into the thumb metacarpal; 3 DOF."""

    centre_mm: tuple[float, float, float]  # the bearing's centre in the hand frame
    splay_deg: float  # neutral orientation of the thumb: turn in the palm plane (about y)
    roll_deg: float  # ... then about its own axis (section 2.1.2: the 1st metacarpal about 40°)
    flexion_deg: float  # ... toward the palm, out of the palm plane (about z), before the roll
    rom_deg: float  # axial rotation within ± this (section 3: ±55°); bearing_tilt_deg limits the other two
    bearing_outer_diameter_mm: float
    bearing_width_mm: float
    bearing_bore_mm: float
    bearing_tilt_deg: float  # the bearing's own tilt limit: the geometry's flexion/abduction stop
    shaft_diameter_mm: float
    shaft_bore_mm: float  # the shaft is a tube: its inner diameter, where the CMC 1 wires run
    shaft_fit_clearance_mm: float  # radial, in the metacarpal's bore
    shaft_engagement_mm: float  # depth of the shaft in the metacarpal
    base_gap_mm: float  # bearing centre to the metacarpal's base face


@dataclass(frozen=True)
class ThumbSpec:
    name: str
    metacarpal_length_mm: float  # base face to the MCP rolling centre
    proximal_length_mm: float  # MCP contact to IP contact
    distal_length_mm: float  # IP contact to tip
    joints: dict[str, JointSpec]  # mcp, ip
    cmc: BallJointSpec
    width_mm: dict[str, float]  # stations base, mcp, ip, tip
    height_mm: dict[str, float]


@dataclass(frozen=True)
class NitinolSpec:
    diameter_mm: float
    bore_clearance_mm: float  # radial
    youngs_modulus_gpa: float
    crimp_sleeve_diameter_mm: float
    crimp_sleeve_length_mm: float
    crimp_clearance_mm: float  # radial, around the sleeve in its pocket
    mcp_pair_spacing_mm: float  # centre to centre of the two MCP wires
    free_end_length_mm: float  # sliding bore beyond the joint at the free end

    @property
    def bore_diameter_mm(self) -> float:
        return self.diameter_mm + 2 * self.bore_clearance_mm


@dataclass(frozen=True)
class TendonSpec:
    diameter_mm: float
    channel_clearance_mm: float  # radial
    exit_setback_mm: float  # palmar exit behind the rolling centre, so the tendon clears the contact
    lumbrical_lateral_mm: float
    coupling_lateral_mm: float
    anchor_length_mm: float  # straight run into the anchoring part before the tendon turns to its knot
    knot_pocket_diameter_mm: float

    @property
    def channel_diameter_mm(self) -> float:
        return self.diameter_mm + 2 * self.channel_clearance_mm


@dataclass(frozen=True)
class ActuatorSpec:
    """The servo that pulls each tendon through a spool."""

    stall_torque_nm: float
    spool_radius_mm: float
    routing_length_mm: float  # each tendon's run from its exit at the wrist to its spool

    @property
    def max_tendon_force_n(self) -> float:
        return self.stall_torque_nm / (self.spool_radius_mm / 1000.0)


@dataclass(frozen=True)
class AlignmentSpec:
    tongue_width_mm: float
    tongue_height_mm: float
    clearance_mm: float


@dataclass(frozen=True)
class PalmSpec:
    """The carpal block: one seat per ray, merged into one arched part."""

    carpal_depth_mm: float  # seat length behind each ray's DH frame 0, toward the wrist
    carpal_width_mm: float  # seat width at the wrist face (seats taper to the metacarpal base)
    carpal_height_mm: float  # seat height at the wrist face
    mount_screw_diameter_mm: float  # clearance hole of the screws holding a fixed metacarpal
    mount_pilot_diameter_mm: float  # pilot hole the screw cuts its thread in, in the metacarpal
    mount_screw_depth_mm: float  # pilot depth into the metacarpal
    wrist_flat_mm: float  # the block's wrist end cut flat up to this far distal of its most proximal corner


@dataclass(frozen=True)
class MaterialSpec:
    name: str
    density_g_cm3: float


@dataclass(frozen=True)
class SkinMaterialSpec(MaterialSpec):
    """The skins' silicone: its modulus makes the skins' contact stiffness in the simulation."""

    modulus_kpa: float


@dataclass(frozen=True)
class SleeveSpec:
    """A finger's or the thumb's skin: one sleeve over its phalanges, open at the MCP."""

    fit_mm: float  # radial, cavity to skeleton: positive a clearance, negative an interference
    wall_mm: float  # silicone over the phalanges' bodies
    joint_wall_mm: float  # thinner over the PIP and DIP (IP), so they bend easily
    tip_wall_mm: float  # beyond the fingertip
    pad_mm: float  # extra palmar thickness over the distal phalanx: the fingertip pad
    start_mm: float  # where the sleeve begins, past the proximal phalanx's MCP rolling centre


@dataclass(frozen=True)
class AirPocketSpec:
    """The palm skin's air pocket: a blind slot from the wrist edge, cast round a core that is
    pulled out through its mouth, which is then sealed with silicone."""

    length_mm: float  # from the wrist edge toward the fingers
    width_mm: float  # across the palm
    thickness_mm: float  # palmar-dorsal
    wall_mm: float  # least silicone round it
    seal_mm: float  # depth of the silicone plug that seals the mouth
    centre_z_mm: float  # across the palm, hand frame (0: on the middle finger's ray)


@dataclass(frozen=True)
class PalmSkinSpec:
    """The palm skin: a pad on the palmar side of the palm and the thenar."""

    fit_mm: float  # clearance over the skeleton's palmar face
    thickness_mm: float  # pad thickness in the middle of the palm
    edge_mm: float  # thickness at the pad's rim
    rim_mm: float  # width of the band over which the pad thins to its rim
    margin_mm: float  # the pad reaches this far beyond the skeleton's outline, sideways
    distal_gap_mm: float  # the pad stops this far short of the metacarpal heads' rolling centres
    grid_mm: float  # sampling step of the pad's surfaces
    pocket: AirPocketSpec


@dataclass(frozen=True)
class MoldSpec:
    """What the printed molds need (the print material and its minimum wall are ``print``'s)."""

    wall_mm: float  # least mold material round the cavity
    draft_deg: float  # on every face a shell pulls off silicone
    core_draft_deg: float  # the least taper of a sleeve's core, pulled out along the finger
    key_diameter_mm: float  # registration cone's base
    key_height_mm: float
    key_clearance_mm: float  # radial, socket over key
    bolt_diameter_mm: float  # clearance hole of the clamp bolts
    sprue_diameter_mm: float
    vent_diameter_mm: float
    collar_mm: float  # length of the core's collar held between the shells


@dataclass(frozen=True)
class SkinSpec:
    sleeve: SleeveSpec
    palm: PalmSkinSpec
    mold: MoldSpec


@dataclass(frozen=True)
class MeshSpec:
    tolerance_mm: float
    angular_tolerance_rad: float


@dataclass(frozen=True)
class HandSpec:
    name: str
    side: str
    joints: dict[str, JointSpec]
    fingers: dict[str, FingerSpec]
    thumb: ThumbSpec
    nitinol: NitinolSpec
    tendon: TendonSpec
    actuator: ActuatorSpec
    palm: PalmSpec
    alignment: AlignmentSpec
    print_material: MaterialSpec
    min_wall_mm: float
    bed_mm: tuple[float, float]  # the printer's bed (x, y) the print plates are laid out on
    infill_percent: dict[str, float]  # the slicer's sparse infill, per plate group ("skeleton", "molds")
    skin_material: SkinMaterialSpec
    mesh: MeshSpec
    skin: SkinSpec
    source: str = dataclasses.field(default="", compare=False)

    def to_dict(self) -> dict:
        data = dataclasses.asdict(self)
        data.pop("source")
        return data

    def sha256(self) -> str:
        """Hash of the resolved parameters (not of the file's text or comments)."""
        return hashlib.sha256(canonical_json(self.to_dict()).encode()).hexdigest()


def canonical_json(data: object) -> str:
    return json.dumps(data, sort_keys=True, separators=(",", ":"), default=list)
