"""The Study tab: FAST over one or two design keys in the background, with a clickable map in the scene."""
