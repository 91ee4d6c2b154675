"""neatm.morph."""
