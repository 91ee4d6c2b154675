# @package _global_
# Standard NEAT (tables 6-8) evolving controllers on the fixed `morphology` (Khepera III by default).
method: neat
