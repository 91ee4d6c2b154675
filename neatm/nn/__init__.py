"""neatm.nn."""
