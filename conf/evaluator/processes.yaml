# Persistent local worker processes; workers: 0 uses every usable core.
backend: processes
workers: 0
