"""neatm: NEAT-M, evolving the controllers and sensor morphologies of cooperative foraging robots."""

__version__ = "0.1.0"
