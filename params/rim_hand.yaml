# The RIM Hand as published: rim-hand-paper.txt (Lee, Han, Kim, Jeong, 2026).
# Every number names its source: a table or equation of the paper, or "design choice" with why.
# Hand frame: x distal, y palmar, z = x × y (toward the thumb on a right hand). Lengths in mm.
name: rim_hand
side: right

joints:
  # Rolling radii: Table 5 gives the middle finger's rolling links 18, 12, 8 mm = 2 r.
  # Rule for the other fingers: the same radii, because a joint's radius sets the Nitinol bend it
  # imposes and Tables 3-4 give one bend radius per joint type, not per finger.
  mcp:
    rolling_radius_mm: 9.0        # Table 5 link 4 / 2
    rom_deg: [0, 90]              # Table 6, RIM Hand
  pip:
    rolling_radius_mm: 6.0        # Table 5 link 6 / 2
    rom_deg: [0, 90]              # Table 6
    # Inner radius r_r of eq. (1), the coupling tendon's centreline. Both sides of a joint use the
    # same r_r (eq. 1 with r1 = r2). PIP:DIP = 2:3 makes theta_DIP = 2/3 theta_PIP (Table 5, the 3:2
    # coupling); 1.5 mm is a design choice that leaves a 1.2 mm wall above the DIP groove.
    coupling_radius_mm: 1.5
  dip:
    rolling_radius_mm: 4.0        # Table 5 link 8 / 2
    rom_deg: [0, 60]              # Table 6
    coupling_radius_mm: 2.25      # = 1.5 × 3/2, Table 5 coupling

fingers:
  # Lengths: Table 1 (PIP-MCP, DIP-PIP, TIP-DIP), contact point to contact point.
  # metacarpal_length_mm: Table 5 gives 64.5 for the middle finger; rule for the others: in
  #   proportion to the proximal phalanx (64.5 × PIP-MCP / 47.26), the paper's premise being that
  #   segment proportions are consistent [25].
  # carpal_offset_mm: Table 5 link 2, the same for every finger until the carpal arch is modelled.
  # base_mm, splay_deg: design choice, metacarpal heads about 20 mm apart (a hand breadth near
  #   80 mm with skin) fanning out slightly, the ring and little bases a little more distal and,
  #   with the arch, a little more palmar.
  # roll_deg: the carpal arch (section 2.1.2, Fig. 2(d)): each ray turned about its own axis so
  #   its palmar face looks toward the middle of the palm; the 5th metacarpal 10-15° (12.5 here),
  #   the others design choices that keep the arch smooth, the 2nd and 3rd its keystone.
  # cmc: Table 2, the 2nd and 3rd fixed to the carpals, the 4th and 5th rolling in flexion
  #   (RIM ROM 10° and 28-44°; 44 taken); radius 5 mm a design choice, the least that holds the
  #   10 mm base section (height ≤ 2 r).
  # width_mm / height_mm: design choice per station (metacarpal base, MCP, PIP, DIP, tip); heights
  #   hold the rolling arc over the full ROM and stay within 2 r (checked on load).
  index:
    proximal_length_mm: 45.44
    middle_length_mm: 24.43
    distal_length_mm: 19.92
    metacarpal_length_mm: 62.017
    carpal_offset_mm: 13.0
    base_mm: [0.0, 0.0, 18.0]
    splay_deg: 4.0
    roll_deg: -4.0
    cmc: {joint: fixed}
    width_mm: {base: 12.0, mcp: 14.0, pip: 12.0, dip: 10.0, tip: 9.0}
    height_mm: {base: 10.0, mcp: 16.0, pip: 11.0, dip: 8.0, tip: 6.0}
  middle:
    # Table 5's finer numbers, which Table 1 rounds: 9 + 32.261 + 6, 6 + 17.478 + 4, 4 + 16.261.
    proximal_length_mm: 47.261
    middle_length_mm: 27.478
    distal_length_mm: 20.261
    metacarpal_length_mm: 64.5    # Table 5 link 3
    carpal_offset_mm: 13.0        # Table 5 link 2
    base_mm: [0.0, 0.0, 0.0]
    splay_deg: 0.0
    roll_deg: 0.0
    cmc: {joint: fixed}
    width_mm: {base: 12.0, mcp: 14.0, pip: 12.0, dip: 10.0, tip: 9.0}
    height_mm: {base: 10.0, mcp: 16.0, pip: 11.0, dip: 8.0, tip: 6.0}
  ring:
    proximal_length_mm: 42.87
    middle_length_mm: 25.21
    distal_length_mm: 19.70
    metacarpal_length_mm: 58.509
    carpal_offset_mm: 13.0
    base_mm: [2.0, 1.5, -17.0]
    splay_deg: -4.0
    roll_deg: 6.0
    cmc: {joint: rolling, rolling_radius_mm: 5.0, rom_deg: [0, 10]}
    width_mm: {base: 12.0, mcp: 13.5, pip: 11.5, dip: 9.5, tip: 8.5}
    height_mm: {base: 10.0, mcp: 16.0, pip: 11.0, dip: 8.0, tip: 6.0}
  little:
    proximal_length_mm: 37.12
    middle_length_mm: 19.43
    distal_length_mm: 18.44
    metacarpal_length_mm: 50.661
    carpal_offset_mm: 13.0
    base_mm: [4.0, 4.0, -33.0]
    splay_deg: -8.0
    roll_deg: 12.5
    cmc: {joint: rolling, rolling_radius_mm: 5.0, rom_deg: [0, 44]}
    width_mm: {base: 12.0, mcp: 12.5, pip: 11.0, dip: 9.5, tip: 8.5}
    height_mm: {base: 10.0, mcp: 15.0, pip: 10.5, dip: 7.5, tip: 5.5}

thumb:
  # The paper gives no thumb dimensions (Table 1 lists the four fingers). Design choice: an
  # adult thumb in proportion to this hand; a per-user hand replaces them with measurements.
  metacarpal_length_mm: 44.0      # base face to the MCP rolling centre
  proximal_length_mm: 31.0        # MCP contact to IP contact
  distal_length_mm: 25.0          # IP contact to the tip
  joints:
    # Rolling joints as the fingers' (section 2.1.2); radii a design choice between the
    # fingers' MCP and PIP ones; ranges a design choice within the human thumb's.
    mcp: {rolling_radius_mm: 7.0, rom_deg: [0, 60]}
    ip: {rolling_radius_mm: 5.0, rom_deg: [0, 80]}
  cmc:
    # Section 2.1.2, Fig. 2(c): a spherical plain bearing and a linear shaft, 3 DOF.
    centre_mm: [4.0, 15.0, 35.0]  # design choice: at the radial wrist, merging into the carpal block
    splay_deg: 30.0               # design choice: the thumb's abduction in the palm plane
    flexion_deg: 30.0             # design choice: out of the palm plane, toward the palm
    roll_deg: -40.0               # section 2.1.2: the 1st metacarpal turned about 40° about its own
                                  #   axis, its palmar face toward the fingers (sign as the index's)
    rom_deg: 55.0                 # Table 2 / section 3: axial rotation within ±55°
    bearing_outer_diameter_mm: 12.0  # design choice: a stock GE4E-size bearing, 4 × 12 × 5 mm
    bearing_width_mm: 5.0
    bearing_bore_mm: 4.0
    bearing_tilt_deg: 16.0        # that bearing's tilt limit: the flexion and abduction stop
    shaft_diameter_mm: 4.0        # design choice: a 4 mm shaft through the bore, ...
    shaft_bore_mm: 3.0            # ... a stock 4 × 0.5 mm stainless tube: the CMC 1 wires run inside
    shaft_fit_clearance_mm: 0.05  # design choice: radial, a press fit in the print
    shaft_engagement_mm: 10.0     # design choice: depth of the shaft in the metacarpal
    base_gap_mm: 6.5              # design choice: the metacarpal's base clears the seat at full tilt
  width_mm: {base: 12.0, mcp: 14.0, ip: 12.0, tip: 11.0}
  height_mm: {base: 11.0, mcp: 13.0, ip: 9.5, tip: 7.0}

palm:
  # Design choice: the carpal block is one seat per ray, merged into one arched part; each seat
  # runs this far behind the ray's DH frame 0 and tapers from the wrist face to the metacarpal
  # base, wide enough at the wrist to merge with its neighbours.
  carpal_depth_mm: 12.0
  carpal_width_mm: 22.0
  carpal_height_mm: 12.0
  mount_screw_diameter_mm: 2.2    # design choice: clearance for an M2 screw
  mount_pilot_diameter_mm: 1.6    # design choice: an M2 thread-forming pilot in the print
  mount_screw_depth_mm: 8.0       # design choice: thread engagement in the metacarpal base
  # Design choice: the seats' wrist faces are staggered and tilted by the arch, so the block has
  # no face to print on (it stood on a corner). Its wrist end is cut flat, normal to the hand's
  # long axis, this far distal of the seats' most proximal wrist-face corner, or less where a
  # seat's closed feature would keep less than print.min_wall_mm (here the thumb seat's crimp
  # pockets hold it to 2.68 mm); the channels and screw holes that leave the wrist faces leave
  # the flat instead. On it the first layer covers about a quarter of the block's shadow
  # (rimcad.plates' rule asks a fifth).
  wrist_flat_mm: 3.0

nitinol:
  diameter_mm: 0.584              # paper section 2.2.2
  bore_clearance_mm: 0.035        # design choice: radial sliding fit, a 0.654 mm bore
  youngs_modulus_gpa: 75.0        # design choice: superelastic NiTi austenite, suppliers quote 70-80 GPa
  crimp_sleeve_diameter_mm: 1.5   # design choice: a stock sleeve for 0.5-0.6 mm wire
  crimp_sleeve_length_mm: 4.0     # design choice: the same stock sleeve
  crimp_clearance_mm: 0.15        # design choice: radial, the sleeve drops into its pocket
  mcp_pair_spacing_mm: 3.6        # design choice: the two MCP wires (section 2.2.2) 3.6 mm apart,
                                  #   clear of the lumbrical channel by more than the minimum wall
  free_end_length_mm: 12.0        # design choice: sliding bore at the free end, several times the
                                  #   wire's excursion at full flexion

tendon:
  diameter_mm: 0.6                # design choice: braided UHMWPE line
  channel_clearance_mm: 0.2       # design choice: radial, a 1.0 mm channel
  exit_setback_mm: 1.5            # design choice: palmar exits this far behind the rolling centre,
                                  #   so the tendon passes palmar of the contact over the whole ROM
  lumbrical_lateral_mm: 4.0       # design choice: lumbrical beside the flexion tendon
  coupling_lateral_mm: 2.8        # design choice: the PIP-DIP coupling pair, one each side
  anchor_length_mm: 3.0           # design choice: straight run before an anchored tendon turns
  knot_pocket_diameter_mm: 2.2    # design choice: room for a stopper knot, flush with the surface

actuator:
  # Design choice: the paper drives each tendon with a current-limited servo (section 4.4) but
  # names none. A small serial-bus servo stalls near 0.5 N·m; on a 10 mm spool that is 50 N of
  # tendon force, the force limit of each tendon actuator in simulation.
  stall_torque_nm: 0.5
  spool_radius_mm: 10.0
  routing_length_mm: 150.0        # design choice: servos in a forearm pack, 150 mm from the wrist face
  # Design choice: a small serial-bus servo of this stall torque stalls near 1.5 A. The grips and
  # the palm experiments drive it at the paper's 200 mA: 0.2/1.5 of the stall force, 6.67 N.
  stall_current_a: 1.5

alignment:
  # Design choice: a tongue on the proximal rolling surface of each joint runs in a groove of the
  # distal one and keeps the joint aligned sideways (the paper notes misalignment under torsion).
  tongue_width_mm: 2.0
  tongue_height_mm: 0.8
  clearance_mm: 0.25

print:
  material: PLA
  density_g_cm3: 1.24             # PLA, suppliers' data sheets
  min_wall_mm: 1.2                # design choice: three 0.4 mm extrusion widths
  bed_mm: [220, 220]              # design choice: the print plates' bed (x, y), a common 220 × 220 mm
                                  #   bed (Ender-3 class); the largest part, the palm's mold shell, is
                                  #   149 × 122 mm as printed (README, "Print plates")
  infill_percent:                 # the slicer's sparse infill inside three perimeters (1.2 mm)
    skeleton: 40                  # design choice: the rolling contacts and the M2 screws' threads
                                  #   bear on the walls, which a denser infill backs
    molds: 20                     # README "Printing": a mold only holds its shape while the
                                  #   silicone cures

skin:
  # Paper section 2.1.3, Fig. 3: finger and palm skins cast separately in Ecoflex 00-30; the palm
  # skin holds an internal air pocket (cast round a core, the core pulled, the opening sealed).
  # The paper gives no skin dimensions: the sizes below are design choices, each with its reason.
  material: Ecoflex 00-30         # paper section 2.1.3
  density_g_cm3: 1.07             # Smooth-On's Ecoflex 00-30 data sheet (specific gravity 1.07 g/cc);
                                  #   the paper gives no density
  modulus_kpa: 68.9               # Smooth-On's Ecoflex series bulletin: Ecoflex 00-30's 100 % modulus,
                                  #   10 psi; taken as the skins' Young's modulus in the simulation's
                                  #   contact (rimcad.sim.skin), the data sheet giving no small-strain one
  sleeve:
    # One sleeve per finger and the thumb over the phalanges, open at the MCP (whose rolling
    # surfaces stay bare) and closed at the tip.
    fit_mm: 0.1                   # design choice: a slip fit, the sleeve bonded on with silicone
                                  #   adhesive; negative values give an interference (stretch) fit
    wall_mm: 2.0                  # design choice: a finger about 4 mm thicker than its skeleton
    joint_wall_mm: 1.2            # design choice: over PIP and DIP; bending stiffness goes as the
                                  #   wall cubed, so (1.2/2)^3 = 0.22 of the body's per unit width
    tip_wall_mm: 2.0              # design choice: as the body
    pad_mm: 2.0                   # design choice: the fingertip pad, palmar over the distal phalanx
    start_mm: 1.0                 # design choice: past the MCP rolling centre, clear of its surface
  palm:
    # A pad on the palmar side of the palm and the thenar (over the thumb's metacarpal).
    fit_mm: 0.2                   # design choice: clearance over the skeleton's palmar faces
    thickness_mm: 10.0            # design choice: room for the air pocket and 3 mm walls
    edge_mm: 1.5                  # design choice: a rim that does not tear when demolded
    rim_mm: 8.0                   # design choice: the pad thins to its rim over this band
    margin_mm: 2.0                # design choice: beyond the rays' sides
    distal_gap_mm: 9.0            # design choice: one MCP radius short of the metacarpal heads'
                                  #   rolling centres, so the MCP joints stay bare
    grid_mm: 3.0                  # design choice: sampling of the pad's surfaces, well below its
                                  #   smallest feature (the 8 mm rim)
    pocket:
      length_mm: 40.0             # design choice: under the middle of the palm, from the wrist edge
      width_mm: 18.0              # design choice: across the middle of the palm, from the middle
                                  #   ray to near the ring's, clear of the thenar guide under the thumb
      thickness_mm: 4.0           # design choice: 40 % of the pad; softens it without collapsing
      wall_mm: 2.5                # design choice: least silicone round the pocket
      seal_mm: 5.0                # design choice: the plug of silicone that seals the mouth
      centre_z_mm: -4.0           # design choice: under the palm's centre, between the middle and
                                  #   ring rays, where the palm is flattest across
  mold:
    # Printed (print.material) two-part molds with a core; see README, "Skins and molds".
    wall_mm: 4.0                  # design choice: ten extrusion widths, stiff under clamping
    draft_deg: 2.0                # design choice: on every face a shell pulls off silicone
    core_draft_deg: 0.5           # design choice: a sleeve's cavity narrows at least this much
                                  #   toward the tip, so its core slides out; more would loosen the
                                  #   fit at the MCP end (the phalanges taper by about 2°)
    key_diameter_mm: 6.0          # design choice: conical registration keys on the parting face
    key_height_mm: 3.0
    key_clearance_mm: 0.15        # design choice: radial, a print's tolerance
    bolt_diameter_mm: 3.4         # design choice: clearance for M3 clamp bolts
    sprue_diameter_mm: 6.0        # design choice: Ecoflex 00-30 pours at 3000 cps (data sheet)
    vent_diameter_mm: 2.0         # design choice: lets air out, holds back little silicone
    collar_mm: 6.0                # design choice: the core's collar, held between the shells

mesh:
  tolerance_mm: 0.05              # chordal deviation of exported STL
  angular_tolerance_rad: 0.2
