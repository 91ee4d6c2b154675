# @package sim
# The report's text, with the original's intended values where the text is silent and the original is not
# a bug (issue 11). Sensors (facts sheet (c)): the original's ranges, fields of view and response curves
# (IR 0.2 m / 0.2 rad Gamma curve, ultrasonic 4 m / 1.22 rad flat inside 20 cm, the bottom sensor 0.1425 m
# ahead reading the IR curve), but exact cones and every object's exact nearest point.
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
bottom_offset: 0.1425
bottom_response: gamma
bottom_radius: 0.05
bottom_height: 0.0025
