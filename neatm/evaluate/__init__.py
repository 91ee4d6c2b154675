"""neatm.evaluate."""
