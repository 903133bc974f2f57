"""The Pose tab: foot-target sliders, joint sliders and the named-pose buttons."""
