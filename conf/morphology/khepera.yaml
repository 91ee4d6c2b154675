# The report's Khepera III control morphology (section 4.2.4, figure 14c).
name: khepera
