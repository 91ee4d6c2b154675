# NEAT-M's documented starting morphology: the bottom sensor plus one IR and one ultrasonic facing forward.
name: minimal
