"""The FAST tab: runs of both legs as background jobs, the results, the limit chart, the replay, added robots."""
