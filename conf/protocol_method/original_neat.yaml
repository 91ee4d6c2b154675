# @package _global_
# protocol=original with method=neat: Encog 3.3's initial genome always has bias -> output 0 and no
# input-link guarantee (the facts sheet, section (e), "Initial genome, NEAT control"). The original
# NEAT-M genome (MMNEATGenome) guarantees an input link as neatm does, so original_neatm needs no file.
neat:
  first_link_always: true
  guarantee_input_link: false
