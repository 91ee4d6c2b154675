# The Khepera morphology the original code ran (facts sheet (c)): IR +-40, ultrasonic 0 and +-90, plus the
# bottom sensor, 6 inputs; the report's `khepera` adds an IR at 180 degrees that the original never enabled.
name: khepera-original
