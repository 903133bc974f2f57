"""The Compare tab: design A pinned as a ghost beside design B, and the table of both."""
