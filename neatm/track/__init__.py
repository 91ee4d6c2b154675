"""neatm.track."""
