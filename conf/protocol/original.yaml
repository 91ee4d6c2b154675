# @package _global_
# As the report's runs did it (its Java code, quirks included; the facts sheet's sections in
# brackets). What differs between its NEAT and NEAT-M genomes is in conf/protocol_method/.
protocol: original
neat:
  initial_innovations: per_genome  # (e) Encog 3.3 numbers initial links per genome
  distance_n: one  # (e) raw excess and disjoint counts
  sigmoid_slope: 4.9  # (e) ActivationSteepenedSigmoid
morph:
  random_start_positions: true  # (f) each genome's IR and ultrasonic at a random place
  remove_orphaned_sensors: true  # (e) remove link takes a sensor left without links along
  wrap_bearing_difference: false  # (f) equation 4
  count_bottom_sensor: true  # (f) equation 4
  swap_small_sigmas: true  # (f) table 11's small sigmas as coded
  link_weight_proportion: 0.004  # (e) the NEAT-M typo in table 8's 4th sub-operator
evaluator:
  layouts: fixed  # (a) "Same start every run?": one layout for the whole evolutionary run
