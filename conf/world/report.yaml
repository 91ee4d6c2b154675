# @package _global_
# world=report (the default): the report's text; where it is silent, the original's intended values
# (not its bugs). Only SimConfig fields, as a nested diff per part (sim.PART.FIELD); each is documented in neatm/sim/config.py and listed in
# docs/worlds.md ("Two worlds") beside world=original. What is not set here is neatm's own value (SimConfig()).
world: report
sim:
  # --- physics: neatm's calibrated world (table 2's 1/2/3 rule holds sharply: 2 N/kg static and
  # kinetic against 5 N per robot); the original's damping and materials. Physics at 30 Hz with 5
  # solver iterations (three steps per 0.1 s control step), about half the cost of SimConfig's 60 Hz / 10:
  # the original took ONE 0.1 s step per control step, and the report's "60 and 30 per second" are its
  # iteration counts x 10 Hz (facts sheet (a), Time step), so the report fixes no rate; one 0.1 s step
  # breaks table 2's rule in this pymunk world (one robot short moves a resource 1.4-2 cm in 3 s, over
  # the suite's 1 cm bound); 30 Hz keeps it as sharply as 60 Hz (3-4 mm; 20 Hz: 9 mm, too near the bound).
  physics:
    physics_hz: 30.0
    solver_iterations: 5
    damping: 0.1
    robot_friction: 0.7
    resource_friction: 0.3
    wall_friction: 0.8
  # --- drive: the kinematic drive (0.5 m/s, table 3), every robot acts once per step
  # --- placement: the original's padded boxes, robots first, without its wall quirk
  placement:
    rule: boxes
    placement_gap: 0.03
  # --- pickup heuristic: a field in front with the report's "properly aligned" (20 degrees), the
  # original's pushingBots slots (1/2/3) on one sticky side; neatm's tow bar and steering
  pickup:
    small_slots: 1
    medium_slots: 2
    large_slots: 3
    sticky_side: true
    anchor_reach: 0.375
  # --- sensors (facts sheet (c)): the original's ranges, fields of view and response curves (IR 0.2 m /
  # 0.2 rad Gamma curve, ultrasonic 4 m / 1.22 rad flat inside 20 cm, the bottom sensor 0.1425 m ahead
  # reading the IR curve), but exact cones and every object's exact nearest point
  sensors:
    ir_range: 0.2
    ir_fov: 0.2
    ir_response: gamma
    ultrasonic_range: 4.0
    ultrasonic_fov: 1.22
    ultrasonic_blind: 0.2
    ultrasonic_response: span
    sensor_field: cone
    resource_sensing: exact
    robot_sensing: exact
    wall_sensing: exact
    stale_contacts: false
    jbox2d_rotation: false  # float64 (only the original's wall rule uses it)
    bottom_offset: 0.1425
    bottom_response: gamma
    bottom_radius: 0.05
    bottom_height: 0.0025
