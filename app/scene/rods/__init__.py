"""The Rods tab: the ankle rods drawn on the leg, with their margins."""
