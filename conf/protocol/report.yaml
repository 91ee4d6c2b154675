# @package _global_
# The report's reading (the default): the report's text, and neatm's documented choices where it is
# silent. Innovation numbers shared run-wide, fresh common-random-number layouts every generation,
# equation 3 with the N the report writes (the genes of the larger genome). Every other protocol field
# keeps its schema default (neatm's behaviour): see neatm/neat/config.py, neatm/morph/config.py,
# neatm/evaluate/config.py and the facts sheet, sections (a), (d)-(g).
protocol: report
neat:
  distance_n: larger
