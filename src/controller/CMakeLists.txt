# shoal_controller: filled in by its issue.
