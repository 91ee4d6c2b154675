# @package sim
# The original simulator as it ran for the report (facts sheet sections (a)-(c)), bugs included.
# Sensors (facts sheet (c)): the original's ranges, fields of view and response curves; triangular fields;
# resources read by three rays, robots and walls by the original's own arithmetic; the bottom sensor
# 0.1425 m ahead of the centre, reading the IR curve.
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
bottom_offset: 0.1425
bottom_response: gamma
bottom_radius: 0.05
bottom_height: 0.0025
