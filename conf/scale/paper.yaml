# @package _global_
# The report's scale: the schema defaults are its values (population 100, table 6; 250 generations,
# 5 runs per genome, 10,000 steps, stop at fitness 110, table 12). Days of compute per run on 2 cores.
scale: paper
