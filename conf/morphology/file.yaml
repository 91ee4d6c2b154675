# A morphology JSON file, e.g. one `python -m analysis.select_morphology` wrote; the path is mandatory:
#   morphology=file morphology.name=morphologies/exp2-best.json
