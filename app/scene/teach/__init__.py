"""The Teach tab: the guided lesson (steps, clips, timeline, handout) and everything it draws."""
