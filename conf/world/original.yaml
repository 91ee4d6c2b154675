# @package _global_
# world=original: the report's own simulator as it ran (hons-simulator java7 @ 8d3385f with the JBox2D
# topdown fork), bugs included. Only SimConfig fields, as a nested diff per part (sim.PART.FIELD); each is documented in neatm/sim/config.py and
# listed in docs/worlds.md ("Two worlds") beside world=report. Facts-sheet sections in brackets.
world: original
sim:
  # --- physics [(a)]: JBox2D, one 0.1 s step per control step, 6 velocity iterations
  physics:
    physics_hz: 10.0
    solver_iterations: 6
    damping: 0.1
    max_rotation: 1.5707963267948966  # JBox2D's pi/2 per step
    resource_friction_static: 5.886  # 0.6 g
    resource_friction_kinetic: 0.981  # 0.1 g
    resource_spin_friction_static: 0.4905  # 0.05 g
    resource_spin_friction_kinetic: 0.0981  # 0.01 g
    robot_friction_static: 2.943  # 0.3 g
    robot_friction_kinetic: 1.962  # 0.2 g
    robot_spin_friction_static: 0.3924  # 0.04 g
    robot_spin_friction_kinetic: 0.5886  # 0.06 g
    static_speed: 0.1
    static_spin: 0.1
    static_friction_scale: 0.3333333333333333  # pymunk's static limit (measured: the original's hardly matters)
    robot_friction: 0.7
    resource_friction: 0.3
    wall_friction: 0.8
    robot_restitution: 1.0
    resource_restitution: 0.4
    wall_restitution: 1.0
  # --- drive [(a)]: force per wheel, torque ramp 0.2 -> 0.5 m/s on the world-x velocity, wheels at
  # +-0.1125 m, the misdirected "lateral friction" impulse, MASON's shuffled order
  arena:
    axle_length: 0.225
  drive:
    model: force
    ramp_start: 0.2
    ramp_world_x: true
    forward_damping: 0.8
    forward_damping_cap: 1.0
    spin_cut: 0.08
    shuffled_order: true
  # --- placement [(a)]: robots first, then resources small to large, padded boxes, the wall quirk
  placement:
    rule: boxes
    placement_gap: 0.03
    placement_wall_quirk: true
  # --- pickup heuristic [(b)]: the field inside the body, no alignment, pushingBots slots on one
  # sticky side, a weld, the quadrant rule toward compass -pi/2
  pickup:
    pickup_in_front: false
    pickup_skin: 0.005  # measured: the original binds later than its 2 cm of polygon skins suggest (docs/worlds.md)
    pickup_alignment: 0.7853981633974483  # pi/4: any heading
    small_slots: 1
    medium_slots: 2
    large_slots: 3
    sticky_side: true
    anchor_reach: 0.375
    joint: weld
    weld_bounce: true  # JBox2D leaves a welded pair separating (contacts solved after joints)
    pickup_max_force: null
    steering: quadrant
  # --- sensors [(c)]: the original's ranges, fields of view and response curves; triangular fields;
  # resources read by three rays, robots and walls by the original's own arithmetic; the bottom sensor
  # 0.1425 m ahead of the centre, reading the IR curve; what is in a field decided before the step
  sensors:
    ir_range: 0.2
    ir_fov: 0.2
    ir_response: gamma
    ultrasonic_range: 4.0
    ultrasonic_fov: 1.22
    ultrasonic_blind: 0.2
    ultrasonic_response: span
    sensor_field: triangle
    resource_sensing: original
    robot_sensing: original
    wall_sensing: original
    stale_contacts: true
    jbox2d_rotation: true  # walls read in float32 through JBox2D's sine table (measured: UltrasonicWalls)
    bottom_offset: 0.1425
    bottom_response: gamma
    bottom_radius: 0.05
    bottom_height: 0.0025
