"""The Export tab: downloads of the design's URDF, MJCF and design file."""
