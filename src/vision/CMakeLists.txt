# shoal_vision: filled in by its issue.
