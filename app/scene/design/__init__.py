"""The Design tab: sliders for the main design parameters, with refused values explained."""
