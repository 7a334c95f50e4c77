"""What the car may do at each knowledge level, and how good perception must be."""
